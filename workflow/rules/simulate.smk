# One run: the run file, beside it the XDMF files through which ParaView opens it (jcfpm.api.simulate writes them
# after the run file, in the same job), and with config vtk_every > 0 the ParaView frames written during the run
# (results/vtk/..., a declared output so that `snakemake --delete-all-output` removes it; the output list is built
# from the config when the workflow is parsed).
VTK_FRAMES = {"vtk": directory(vtk_dir("vtk"))} if config.get("vtk_every", 0) else {}


rule simulate:
    input:
        packing=packing_of_run,
    output:
        run="results/runs/{study}/{variant}/seed~{seed}.h5",
        xdmf="results/runs/{study}/{variant}/seed~{seed}.xdmf",
        cracks_xdmf="results/runs/{study}/{variant}/seed~{seed}.cracks.xdmf",
        **VTK_FRAMES,
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/simulate/{study}/{variant}/seed~{seed}.log",
    benchmark:
        "benchmarks/simulate/{study}/{variant}/seed~{seed}.tsv"
    params:
        sim=run_params,
        specimen=run_specimen,
        vtk_every=config.get("vtk_every", 0),
    threads: simulate_threads
    priority: simulate_priority
    group: simulate_group  # short runs bundled into one cluster job (profiles/slurm group-components)
    resources:
        runtime=simulate_runtime,
        mem_mb=simulate_mem_mb,
        cpus_per_task=cpus_per_task,
    retries: RETRIES  # a job killed by the scheduler (time limit, pre-emption) runs again and resumes from its checkpoint
    script:
        "../scripts/simulate.py"
