rule pack:
    output:
        "results/packings/method~{method}/radius~{radius}/fuzz~{fuzz}/seed~{seed}.h5",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/pack/method~{method}/radius~{radius}/fuzz~{fuzz}/seed~{seed}.log",
    benchmark:
        "benchmarks/pack/method~{method}/radius~{radius}/fuzz~{fuzz}/seed~{seed}.tsv"
    params:
        specimen=specimen(),
    priority: pack_priority
    group: pack_group  # short ones bundled into one cluster job (profiles/slurm group-components)
    resources:
        runtime=pack_runtime,
        mem_mb=pack_mem_mb,
    retries: RETRIES
    script:
        "../scripts/pack.py"


rule pack_clump:
    output:
        "results/packings/method~{method}/radius~{radius}/fuzz~{fuzz}/clump~{clump}/seed~{seed}.h5",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/pack/method~{method}/radius~{radius}/fuzz~{fuzz}/clump~{clump}/seed~{seed}.log",
    benchmark:
        "benchmarks/pack/method~{method}/radius~{radius}/fuzz~{fuzz}/clump~{clump}/seed~{seed}.tsv"
    params:
        specimen=specimen(),
        options=pack_options,
    priority: pack_priority
    group: pack_group  # short ones bundled into one cluster job (profiles/slurm group-components)
    resources:
        runtime=pack_runtime,
        mem_mb=pack_mem_mb,
    retries: RETRIES
    script:
        "../scripts/pack.py"


rule pack_graded:
    output:
        "results/packings/method~{method}/grading~{grading}/seed~{seed}.h5",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/pack/method~{method}/grading~{grading}/seed~{seed}.log",
    benchmark:
        "benchmarks/pack/method~{method}/grading~{grading}/seed~{seed}.tsv"
    params:
        specimen=specimen(),
        options=pack_options,
    priority: pack_priority
    group: pack_group  # short ones bundled into one cluster job (profiles/slurm group-components)
    resources:
        runtime=pack_runtime,
        mem_mb=pack_mem_mb,
    retries: RETRIES
    script:
        "../scripts/pack.py"


rule pack_graded_clump:
    output:
        "results/packings/method~{method}/grading~{grading}/clump~{clump}/seed~{seed}.h5",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/pack/method~{method}/grading~{grading}/clump~{clump}/seed~{seed}.log",
    benchmark:
        "benchmarks/pack/method~{method}/grading~{grading}/clump~{clump}/seed~{seed}.tsv"
    params:
        specimen=specimen(),
        options=pack_options,
    priority: pack_priority
    group: pack_group  # short ones bundled into one cluster job (profiles/slurm group-components)
    resources:
        runtime=pack_runtime,
        mem_mb=pack_mem_mb,
    retries: RETRIES
    script:
        "../scripts/pack.py"


rule packing_slice:
    input:
        "results/packings/method~{method}/radius~{radius}/fuzz~{fuzz}/seed~{seed}.h5",
    output:
        "results/figures/slices/method~{method}/radius~{radius}/fuzz~{fuzz}/seed~{seed}.png",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/packing_slice/method~{method}/radius~{radius}/fuzz~{fuzz}/seed~{seed}.log",
    script:
        "../scripts/packing_slice.py"
