"""Snakemake: the samples of one inference iteration (jcfpm.studies.infer.propose_iteration)."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.studies.infer import propose_iteration  # noqa: E402

o = snakemake.output  # noqa: F821
root = Path(o.samples).parents[1]  # results/inference
print(propose_iteration(snakemake.params.settings, root, int(snakemake.wildcards.iteration), o.samples,  # noqa: F821
                        o.proposal))
