# The results of record (jcfpm.reporting.record): every registered study's outputs, then results/record/ (the
# compact part, its pages and stamp); `snakemake -j2 record`, then `python -m jcfpm.reporting.record publish
# results/record docs/record --readme README.md` (docs/record.md).
from jcfpm.studies import record_outputs


rule record:
    input:
        record_outputs(config),
    output:
        directory("results/record"),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/record/record.log",
    params:
        outputs=record_outputs(config),
    script:
        "../scripts/record.py"
