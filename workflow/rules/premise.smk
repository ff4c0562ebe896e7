# The thesis' premise (jcfpm.premise): UCS and UTS against gamma from the `premise` study's runs
# (config studies.premise: vary scene x gamma). Left out when the config has no such study.
PREMISE_STUDY = "premise"


def premise_index():
    """The premise study's runs: (path, seed, params) of each (a shared run appears under the file that holds it)."""
    return [{k: r[k] for k in ("path", "seed", "params")} for r in RUNS if r["study"] == PREMISE_STUDY]


def premise_run_files():
    return sorted({r["path"] for r in premise_index()})


def premise_files():
    """The premise outputs (none without a premise study)."""
    if not premise_index():
        return []
    return ["results/tables/premise.csv", "results/premise/report.md", "results/premise/summary.json"] + [
        f"results/figures/premise_{n}.{ext}" for n in ("strength", "ratio") for ext in ("png", "pdf")]


rule premise:
    input:
        runs=premise_run_files(),
    output:
        table="results/tables/premise.csv",
        report="results/premise/report.md",
        summary="results/premise/summary.json",
        strength="results/figures/premise_strength.png",
        ratio="results/figures/premise_ratio.png",
        pdfs=["results/figures/premise_strength.pdf", "results/figures/premise_ratio.pdf"],
    conda:
        "../envs/jcfpm.yaml"
    log:
        "logs/premise/premise.log",
    params:
        index=premise_index(),
    script:
        "../scripts/premise.py"
