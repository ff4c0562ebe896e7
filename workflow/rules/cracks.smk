# Crack figures of the calibration case (jcfpm.cracks.crack_figures): crack map at the peak and at
# the end, broken bonds on the stress-strain curve, mid-plane displacement slice. Helpers in common.smk.
rule crack_figures:
    input:
        run=crack_run,
    output:
        report_files(crack_figure_files(), "Cracks of the calibration case"),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/crack_figures/calibration.log",
    params:
        prefix="cracks_calibration",
    script:
        "../scripts/cracks.py"
