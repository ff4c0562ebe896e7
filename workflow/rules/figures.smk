# The chapter-5 figures and results/report.md (jcfpm.reporting.study_report; its files: jcfpm.studies.design,
# the study `thesis`).
from jcfpm.studies import design


rule figures:
    input:
        **design.figure_inputs(config),
    output:
        **reported(design.figure_outputs(config)),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/figures/figures.log",
    script:
        "../scripts/figures.py"


rule report:
    input:
        **design.report_inputs(config),
    output:
        **with_sidecars(design.report_outputs(config)),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/report/report.log",
    params:
        **design.report_params(config),
    script:
        "../scripts/report.py"
