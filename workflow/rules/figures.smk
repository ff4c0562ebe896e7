rule figures:
    input:
        summary="results/summary.h5",
        packings=packing_files(),
    output:
        report_files(figure_files(), "Thesis figures"),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/figures/figures.log",
    script:
        "../scripts/figures.py"


rule report:
    input:
        summary="results/summary.h5",
        packings=packing_files(),
        figures=figure_files(),
    output:
        "results/report.md",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/report/report.log",
    params:
        sim=config.get("params", {}),
    script:
        "../scripts/report.py"
