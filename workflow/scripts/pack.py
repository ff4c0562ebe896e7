"""Snakemake: generate one packing (jcfpm.api.pack)."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.api import pack  # noqa: E402

w = snakemake.wildcards  # noqa: F821
opts = dict(getattr(snakemake.params, "options", None) or {})  # noqa: F821  (a clump or graded packing)
radius = opts.pop("radius", float(w.radius) if "radius" in w.keys() else None)
pack(snakemake.output[0], w.method, radius, fuzz=float(w.fuzz) if "fuzz" in w.keys() else 0.0,  # noqa: F821
     seed=int(w.seed), **snakemake.params.specimen, **opts)  # noqa: F821
