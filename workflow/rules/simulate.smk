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
    threads: lambda wildcards: simulate_request(wildcards)["threads"]
    priority: lambda wildcards: simulate_request(wildcards)["priority"]
    resources:
        runtime=lambda wildcards, attempt, threads: simulate_request(wildcards, attempt, threads)["runtime"],
        mem_mb=lambda wildcards, attempt: simulate_request(wildcards, attempt)["mem_mb"],
        cpus_per_task=lambda wildcards, threads: threads,
    retries: 2  # a job killed by the scheduler (time limit, pre-emption) runs again and resumes from its checkpoint
    script:
        "../scripts/simulate.py"
