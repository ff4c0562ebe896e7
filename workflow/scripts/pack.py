"""Snakemake: generate one packing (jcfpm.api.pack)."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.api import pack  # noqa: E402

w = snakemake.wildcards  # noqa: F821
pack(snakemake.output[0], w.method, float(w.radius), fuzz=float(w.fuzz), seed=int(w.seed),  # noqa: F821
     **snakemake.params.specimen)  # noqa: F821
