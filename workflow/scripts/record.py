"""Snakemake: collect the results of record into results/record (jcfpm.reporting.record)."""
import sys
from pathlib import Path

sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)  # line-buffered: the log shows progress live  # noqa: F821
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))  # this repository's jcfpm, in cluster jobs too  # noqa: F821

from jcfpm.reporting.record import collect_record, stamp_line  # noqa: E402

root = Path(snakemake.scriptdir).parents[1]  # noqa: F821
stamp = collect_record("results", snakemake.params.outputs, snakemake.output[0], dict(snakemake.config),  # noqa: F821
                       benchmark_dir="benchmarks", root=root)
print(stamp_line(stamp))
print(f"{len(stamp['pages'])} pages: {', '.join(sorted(stamp['pages']))}")
