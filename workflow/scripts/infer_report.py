"""Snakemake: the posterior of the inference (jcfpm.studies.infer.infer_report): posterior.csv, summary.json,
report.md, the corner plot and the outputs against the targets."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.studies.infer import infer_report  # noqa: E402

s, o = snakemake.params.settings, snakemake.output  # noqa: F821
summary = infer_report(s, Path(o.summary).parent, s["iterations"], o.posterior, o.summary, o.report, o.corner,
                       o.outputs_plot)
print(f"ESS {summary['ess']:.1f} of {summary['samples']} samples; MAP {summary['map']}")
