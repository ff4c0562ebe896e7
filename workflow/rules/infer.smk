# Bayesian calibration (jcfpm.studies.infer, docs/calibration.md "Inference (posterior)"): `snakemake -j2 infer`, the
# config's `infer` section. Iteration by iteration: the checkpoint infer_propose writes the iteration's samples (the
# prior's Sobol points, then draws of the weighted posterior of the iterations before), infer_run makes one run of a
# sample (its test and packing seed; the packings are the pack rule's), infer_collect the iteration's outputs, and
# infer_report the posterior of all samples. A stopped inference resumes: finished files are kept, and a proposal is
# deterministic given the sampler seed and the outputs before it.
from jcfpm.studies import infer

INFER_RUNTIME, INFER_MEM_MB = infer.run_resources(config, CLUSTER["max_runtime_min"])


checkpoint infer_propose:
    input:
        unpack(infer.propose_inputs(config)),
    output:
        samples="results/inference/iter~{iteration}/samples.csv",
        samples_csvw="results/inference/iter~{iteration}/samples.csv-metadata.json",
        proposal="results/inference/iter~{iteration}/proposal.json",
    wildcard_constraints:
        iteration="[0-9]+",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/infer_propose/iter~{iteration}.log",
    params:
        settings=infer.propose_settings(config),
    threads: 1
    resources:
        **infer.LIGHT_REQUEST,
    script:
        "../scripts/infer_propose.py"


rule infer_run:
    input:
        samples="results/inference/iter~{iteration}/samples.csv",
        packing=infer.run_packing(config),
    output:
        run="results/inference/iter~{iteration}/sample~{sample}/{test}/seed~{seed}.h5",
        xdmf="results/inference/iter~{iteration}/sample~{sample}/{test}/seed~{seed}.xdmf",
        cracks_xdmf="results/inference/iter~{iteration}/sample~{sample}/{test}/seed~{seed}.cracks.xdmf",
    wildcard_constraints:
        iteration="[0-9]+",
        sample="[0-9]+",
        test=infer.test_pattern(config),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/infer_run/iter~{iteration}/sample~{sample}/{test}/seed~{seed}.log",
    benchmark:
        "benchmarks/infer_run/iter~{iteration}/sample~{sample}/{test}/seed~{seed}.tsv"
    params:
        settings=infer.run_settings(config),
    threads: 1
    resources:
        runtime=INFER_RUNTIME,
        mem_mb=INFER_MEM_MB,
        cpus_per_task=cpus_per_task,
    retries: RETRIES  # a job killed by the scheduler runs again and resumes from its checkpoint
    script:
        "../scripts/infer_run.py"


rule infer_collect:
    input:
        samples="results/inference/iter~{iteration}/samples.csv",
        runs=infer.collected_runs(config, checkpoints),
        curve=infer.curve_inputs(config),
    output:
        outputs="results/inference/iter~{iteration}/outputs.csv",
        outputs_csvw="results/inference/iter~{iteration}/outputs.csv-metadata.json",
    wildcard_constraints:
        iteration="[0-9]+",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/infer_collect/iter~{iteration}.log",
    params:
        settings=infer.collect_settings(config),
    threads: 1
    resources:
        **infer.LIGHT_REQUEST,
    script:
        "../scripts/infer_collect.py"


rule infer_report:
    input:
        **infer.inputs(config),
    output:
        **reported(infer.outputs(config)),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/infer_report/report.log",
    params:
        **infer.params(config),
    threads: 1
    resources:
        **infer.LIGHT_REQUEST,
    script:
        "../scripts/infer_report.py"


rule infer:
    input:
        study_files(config, "infer"),
