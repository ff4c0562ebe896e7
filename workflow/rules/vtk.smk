# ParaView files of the final state of runs, from their run files (jcfpm.api.export_vtk, `jcfpm export-vtk`):
# `snakemake -j2 vtk` exports every run of the config's `studies` section into
# results/vtk_final/{study}/{variant}/seed~S/ (run_{particles,cracks,discs}_NNNNNN.vtu, run_*.pvd); any other run by
# its folder (`snakemake -j1 results/vtk_final/premise/gamma~1.3/scene~tension/seed~1`). Not part of `all`: ParaView
# opens every run file as it is through the XDMF files beside it (rule simulate). The frames during a run:
# config vtk_every (results/vtk/, rule simulate). `snakemake --delete-all-output vtk` removes the exports.
import math

from jcfpm.studies import resources
from jcfpm.studies.design import study_runs


rule export_vtk:
    input:
        run="results/runs/{study}/{variant}/seed~{seed}.h5",
    output:
        directory(vtk_dir("vtk_final")),
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/export_vtk/{study}/{variant}/seed~{seed}.log",
    params:
        prefix="run",
    resources:
        runtime=resources.RUNTIME_MIN,  # seconds: 4.7 s for 53 577 spheres and 210 039 cracks
        # 553 MB peak RSS for those (a 30 x 30 x 60 mm box at r 0.5 mm run to failure, docs/visualisation.md):
        # 8 kB a sphere above the interpreter, cracks and discs included; MARGIN and MEM_MIN as every job's
        # (jcfpm.studies.resources), twice that on a retry
        mem_mb=lambda wildcards, attempt: max(
            resources.MEM_MIN,
            100
            * math.ceil(
                resources.MARGIN
                * attempt
                * (resources.MEM_BASE + 8.0e-3 * simulate_request(wildcards)["spheres"])
                / 100
            ),
        ),
    script:
        "../scripts/export_vtk.py"


rule vtk:
    input:
        # a run shared by several studies once: its owner's folder (the owner computes the file)
        [vtk_dir("vtk_final").format(**r) for r in study_runs(config) if r["owner"]],
