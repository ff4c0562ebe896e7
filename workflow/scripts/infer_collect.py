"""Snakemake: the outputs of one inference iteration's samples (jcfpm.studies.infer.collect_iteration)."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.studies.infer import collect_iteration  # noqa: E402

out = Path(snakemake.output.outputs)  # noqa: F821
df = collect_iteration(snakemake.params.settings, out.parents[1], int(snakemake.wildcards.iteration), out)  # noqa: F821
print(df.to_string())
