# Automatic calibration (jcfpm.studies.calibrate, thesis sections 5.1 and 5.3): `snakemake -j2 calibrate`.
# One job per case (main case to the experiment, alternatives from other starts, the finer model to the
# main case's curve); each job is self-contained: its packings in, its folder out. A killed job leaves
# results/calibration/{case}/evaluations.jsonl, which the re-run replays instead of recomputing.
from jcfpm.studies import calibrate


rule calibrate_case:
    wildcard_constraints:
        case=calibrate.case_pattern(config),
    input:
        unpack(calibrate.case_inputs(config)),
    output:
        summary="results/calibration/{case}/summary.json",
        curve="results/calibration/{case}/curves.csv",
        curve_csvw="results/calibration/{case}/curves.csv-metadata.json",
        params="results/calibration/{case}/params.yaml",
        figure="results/calibration/{case}/calibration.png",
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/calibrate_case/{case}.log",
    benchmark:
        "benchmarks/calibrate_case/{case}.tsv"
    params:
        spec=calibrate.case_spec(config),
    threads: 1
    script:
        "../scripts/calibrate.py"


rule calibration_report:
    input:
        **calibrate.inputs(config),
    output:
        **reported(calibrate.outputs(config)),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/calibration_report/report.log",
    params:
        **calibrate.params(config),
    script:
        "../scripts/calibration_report.py"


rule calibrate:
    input:
        study_files(config, "calibrate"),
