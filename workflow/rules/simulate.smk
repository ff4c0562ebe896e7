rule simulate:
    input:
        packing=packing_of_run,
    output:
        "results/runs/{study}/{variant}/seed~{seed}.h5",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/simulate/{study}/{variant}/seed~{seed}.log",
    benchmark:
        "benchmarks/simulate/{study}/{variant}/seed~{seed}.tsv"
    params:
        sim=run_params,
        vtk_every=config.get("vtk_every", 0),
        vtk_dir=vtk_dir,
    threads: 1
    script:
        "../scripts/simulate.py"
