# jcfpm parameter study of the thesis (chapter 5): `snakemake -j2` (config/config.yaml),
# `snakemake -j2 --configfile config/quick.yaml` (or --profile profiles/quick) for the quick study, `snakemake -j2 NAME`
# for the runs of the study NAME of the config's `studies` (workflow/rules/studies.smk), `snakemake -j2 calibrate` for the
# automatic calibration (jcfpm.studies.calibrate), `snakemake -j2 stability` for the speed/accuracy and stability study,
# `snakemake -j2 premise` for UCS/UTS against gamma (jcfpm.studies.premise), `snakemake -j2 sensitivity` for the Morris
# screening of the micro parameters (jcfpm.studies.sensitivity), `snakemake -j2 confinement` for sigma_1 against sigma_3
# (jcfpm.studies.confinement), `snakemake -j2 poisson` for the specimen's nu and dilatancy onset (jcfpm.studies.poisson),
# `snakemake -j2 splitting` for the Brazilian splitting strength against direct tension (jcfpm.studies.splitting),
# `snakemake -j2 slopes` for the confinement slope k of the shape and grading studies (jcfpm.studies.slopes).
import os
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

sys.path.insert(0, workflow.basedir)  # jcfpm from this repository, also inside cluster jobs

min_version("8.0")


report: "workflow/report/workflow.rst"  # snakemake --report report.html: tables and figures with captions


# The configuration (docs/studies.md): config/config.yaml, with the command line's --configfile files and --config
# values merged over it, recursively (Snakemake reads a configfile directive first, the command line's config over it).
# A config file with the top-level key `base: none` is the whole configuration instead (config/quick.yaml: merged over
# the default it would keep the full study's other studies); `base: FILE` layers it on FILE. Here `config` holds only
# the command line's config so far.
BASE = config.get("base", "config/config.yaml")
if BASE not in (None, "", "none"):
    if not os.path.exists(BASE):
        raise WorkflowError(f"config base: {BASE}: no such config file (`base: none`: the config file stands alone)")

    configfile: BASE


include: "workflow/rules/common.smk"
include: "workflow/rules/packing.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/cracks.smk"
include: "workflow/rules/vtk.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/failure_cases.smk"
include: "workflow/rules/calibrate.smk"
include: "workflow/rules/premise.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/confinement.smk"
include: "workflow/rules/slopes.smk"
include: "workflow/rules/poisson.smk"
include: "workflow/rules/splitting.smk"
include: "workflow/rules/infer.smk"
include: "workflow/rules/record.smk"
include: "workflow/rules/studies.smk"  # last: a target per study of `studies` whose name is no rule above


# Every study of jcfpm.studies.STUDIES whose in_all(config) is true (the sensitivity study only with
# sensitivity.in_all; the calibration and the failure cases have their own targets).
rule all:
    input:
        all_outputs(config),
