"""Snakemake: the final state of one run as ParaView files (jcfpm.api.export_vtk, `jcfpm export-vtk`) into the
output folder."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.api import export_vtk  # noqa: E402

for kind, files in export_vtk(snakemake.input.run, snakemake.output[0], prefix=snakemake.params.prefix).items():  # noqa: F821
    print(kind, *files)
