"""Snakemake: one run of a test scene (jcfpm.api.simulate): the run file and its XDMF files, with vtk_every > 0 the
ParaView frames."""
import os
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.api import simulate  # noqa: E402
from jcfpm.params import validate_params  # noqa: E402
from jcfpm.reporting.progress import ProgressPrinter, setup_logging  # noqa: E402

setup_logging(sys.stderr)  # the log: timestamped lines, the compile step, one progress line a minute

params = dict(snakemake.params.sim, threads=snakemake.threads)  # noqa: F821
on_sample = None
if snakemake.params.vtk_every:  # the rule's output `vtk` (config vtk_every > 0): frames during the run  # noqa: F821
    from jcfpm.reporting.vtk import VtkWriter

    on_sample = VtkWriter(snakemake.output.vtk, prefix="run", every=snakemake.params.vtk_every)  # noqa: F821
# a job killed before finishing (or by the scheduler, then retried) left a checkpoint: continue from it;
# checkpoints every JCFPM_CHECKPOINT_EVERY_S seconds of wall time (default 300)
limits = validate_params(params)
progress = ProgressPrinter(sys.stderr, max_strain=limits["max_strain"], max_steps=limits["max_steps"],
                           log_every_s=float(os.environ.get("JCFPM_LOG_EVERY_S", 60)))
# the run file, then beside it the XDMF files of the outputs `xdmf` and `cracks_xdmf` (jcfpm.reporting.vtk.xdmf_paths)
at = simulate(snakemake.input.packing, params, snakemake.output.run, resume=True, on_sample=on_sample,  # noqa: F821
              checkpoint_every_s=float(os.environ.get("JCFPM_CHECKPOINT_EVERY_S", 300)), progress=progress,
              specimen=dict(snakemake.params.specimen) or None)  # a study's own packing: its shape and size  # noqa: F821
print({k: at[k] for k in ("scene", "status", "peak_stress", "strain_at_peak", "young_modulus", "steps", "wall_time_s")})
