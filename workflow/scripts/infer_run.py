"""Snakemake: one run of an inference sample (jcfpm.api.simulate with jcfpm.studies.infer.run_parameters: the
sample's values read from the iteration's samples.csv now)."""
import os
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.api import simulate  # noqa: E402
from jcfpm.reporting.progress import setup_logging  # noqa: E402
from jcfpm.studies.infer import run_parameters  # noqa: E402

setup_logging(sys.stderr)
w = snakemake.wildcards  # noqa: F821
params = run_parameters(snakemake.params.settings, snakemake.input.samples, int(w.sample), w.test,  # noqa: F821
                        snakemake.threads)  # noqa: F821
print({k: params[k] for k in snakemake.params.settings["free"]})  # noqa: F821
at = simulate(snakemake.input.packing, params, snakemake.output.run, resume=True,  # noqa: F821
              checkpoint_every_s=float(os.environ.get("JCFPM_CHECKPOINT_EVERY_S", 300)))
print({k: at.get(k) for k in ("scene", "status", "peak_stress", "strain_at_peak", "young_modulus", "steps", "wall_time_s")})
