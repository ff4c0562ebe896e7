# Validation and the helpers that map the config to files. All logic lives in jcfpm.study.
from snakemake.utils import validate

from jcfpm.study import expand_studies, packing_path, packing_requests, specimen_arguments
from jcfpm.report import STUDY_FIGURES


validate(config, "../schemas/config.schema.yaml")
RUNS = expand_studies(config)  # raises with the bad key named before any job starts
OWNED = {r["path"]: r for r in RUNS if r["owner"]}
PACKINGS = packing_requests(config, RUNS)


wildcard_constraints:
    study="[^/]+",
    variant=".+",
    seed="[0-9]+",
    method="[a-z]+",
    radius="[0-9.e+-]+",
    fuzz="[0-9.e+-]+",


def run_files():
    return sorted(OWNED)


def packing_files():
    return [packing_path(*p) for p in PACKINGS]


def _run(wildcards):
    return OWNED[f"results/runs/{wildcards.study}/{wildcards.variant}/seed~{wildcards.seed}.h5"]


def packing_of_run(wildcards):
    r = _run(wildcards)
    return packing_path(r["packing"]["method"], r["packing"]["radius"], r["packing"]["fuzz"], r["seed"])


def run_params(wildcards):
    return _run(wildcards)["params"]


def vtk_dir(wildcards):
    """Where the ParaView files of a run go (config vtk_every > 0)."""
    return f"results/vtk/{wildcards.study}/{wildcards.variant}/seed~{wildcards.seed}"


def specimen():
    return specimen_arguments(config)


def run_index():
    """Every (study, variant, seed) with the file that holds it (shared runs appear once per study)."""
    return [{k: r[k] for k in ("study", "variant", "seed", "packing", "params", "path")} for r in RUNS]


def table_files():
    names = ["table_4_2", "table_4_5", "table_5_1", "table_5_2"]
    names += [f"study_{s}" for s in dict.fromkeys(r["study"] for r in RUNS)]
    return [f"results/tables/{n}.csv" for n in names] + ["results/tables/summary.md"]


def figure_files():
    studies = {r["study"] for r in RUNS}
    names = [STUDY_FIGURES[s][0] for s in STUDY_FIGURES if s in studies]
    if "size" in studies:
        names += ["fig_5_5", "fig_5_6", "fig_5_7"]
    methods = {p[0] for p in PACKINGS if p[2] == 0.0 and p[3] == 1}
    if "random" in methods:
        names.append("fig_4_1")
    if {"random", "hexagonal"} <= methods:
        names.append("fig_5_19")
    return [f"results/figures/{n}.{ext}" for n in names for ext in ("png", "pdf")]


def slice_files():
    if not config.get("packing_table", {}).get("slices", True):
        return []
    return [p.replace("results/packings/", "results/figures/slices/").replace(".h5", ".png")
            for p in packing_files()]


CRACK_FIGURES = ["map", "curve", "slice"]


def crack_run(wildcards):
    """The file that holds calibration/base/seed~1 (its own, or the study's that computes it)."""
    for r in RUNS:
        if (r["study"], r["variant"], r["seed"]) == ("calibration", "base", 1):
            return r["path"]
    raise ValueError("crack figures: the config has no calibration study with a base variant and seed 1")


def crack_figure_files():
    return [f"results/figures/cracks_calibration_{n}.{ext}" for n in CRACK_FIGURES for ext in ("png", "pdf")]


def all_outputs():
    cracks = crack_figure_files() if any(r["study"] == "calibration" for r in RUNS) else []
    return ["results/summary.h5", "results/report.md"] + table_files() + figure_files() + slice_files() + cracks
