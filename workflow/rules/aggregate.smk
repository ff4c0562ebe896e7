rule aggregate:
    input:
        runs=run_files(),
        packings=packing_files(),
    output:
        summary="results/summary.h5",
        tables=report_files(table_files(), "Thesis tables"),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/aggregate/aggregate.log",
    params:
        index=run_index(),
        sim=config.get("params", {}),
    script:
        "../scripts/aggregate.py"
