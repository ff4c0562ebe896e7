# The confinement slope k of every study besides `confinement` that runs the confined scene over several
# pressures and varies something else (jcfpm.studies.slopes: the shape and grading studies' k);
# `snakemake -j2 slopes`. No files without such a study.
from jcfpm.studies import slopes


rule slopes_report:
    input:
        **slopes.inputs(config),
    output:
        **reported(slopes.outputs(config)),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/slopes/slopes.log",
    params:
        **slopes.params(config),
    script:
        "../scripts/slopes.py"


rule slopes:
    input:
        study_files(config, "slopes"),
