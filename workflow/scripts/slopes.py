"""Snakemake: the confinement slope k per group of every slope study (jcfpm.studies.slopes)."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.studies.slopes import slopes_report  # noqa: E402

for name, keys in snakemake.params["groups"].items():  # noqa: F821
    index = [r for r in snakemake.params["index"] if r["study"] == name]  # noqa: F821
    table = slopes_report(name, index, keys)
    print(name)
    print(table.to_string())
