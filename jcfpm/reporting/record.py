"""The results of record: every study of a config run once, its compact part, and the pages made from it.

``snakemake -j2 record`` builds every registered study's outputs (:data:`jcfpm.studies.STUDIES`, those in
``all`` and the ones with targets of their own: calibration, sensitivity, inference, slopes) and then runs
:func:`collect_record`, which writes ``results/record/``:

``data/``
    the compact part: ``summary.h5``, every table (CSV, its CSVW sidecar, Markdown), every study's
    ``summary.json`` and other small CSVs; no run files.
``figures/``
    every PNG figure of the outputs.
``*.md``
    the pages: each a report or table page of the outputs (``results/report.md`` as ``study_report.md``,
    ``results/confinement/report.md`` as ``confinement_report.md``, ``results/tables/summary.md`` as
    ``study_tables.md``, ...), its figure links pointing at ``figures/``, under a stamp line; and
    ``README.md``, the index: the stamp, the headline numbers (:func:`headline`, computed from the data)
    and the list of pages.
``stamp.json``
    commit (and whether the tree had uncommitted changes), the commits recorded in the run files (one
    commit for a clean record) and, for each run commit other than the record's, the files of the code
    a run executes (:func:`run_code`) that differ between the two (:func:`code_changes`: empty where a
    record's runs made at several commits ran the same code), machine (CPU model, cores, Python, numba),
    wall time and job seconds (from the jobs' ``benchmark:`` files), the date and the config's hash.
``data/run_costs.csv``
    what each run cost (:func:`run_costs`): spheres, threads, steps, the solver's wall time summed over
    every sitting of a resumed run, and the job's peak memory.

``python -m jcfpm.reporting.record publish results/record docs/record --readme README.md`` copies the
record into the repository's docs and writes README's results block between the markers
``<!-- record:begin -->`` and ``<!-- record:end -->``; :func:`render` makes every page from ``data/`` and
``stamp.json`` alone, so a test regenerates the shipped pages from the shipped data and compares them.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import sys
from pathlib import Path

from ..io import atomic_path
from .tables import read_table, row_keys, sidecar_path, write_table

BEGIN, END = "<!-- record:begin -->", "<!-- record:end -->"
#: results files that are pages: path under results/ -> page name (every other ``*.md`` output: :func:`page_name`)
PAGE_NAMES = {"report.md": "study_report.md", "tables/summary.md": "study_tables.md"}
#: record pages that publish also writes under their own name in docs/ (beside the record folder), the
#: pages docs/ and its readers link to: record page -> docs page
DOCS_PAGES = {"study_report.md": "study_report.md", "study_tables.md": "study_tables.md",
              "stability_report.md": "stability_report.md", "failure_cases_report.md": "failure_cases_report.md",
              "calibration_table.md": "calibration_table.md", "premise_report.md": "premise_report.md"}


def machine():
    """What a record or a timing ran on: CPU model, the CPU LLVM compiles for, cores, L2 per core and L3 [KiB],
    the operating system, Python and numba versions (read from /proc and /sys where there is one; None where
    not)."""
    import platform

    def cache_kib(index):
        try:
            size = Path(f"/sys/devices/system/cpu/cpu0/cache/index{index}/size").read_text().strip()
            return int(size[:-1]) * (1024 if size.endswith("M") else 1) if size[-1] in "KM" else int(size)
        except (OSError, ValueError, IndexError):
            return None

    model = None
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import llvmlite.binding as llvm
        import numba
        llvm_cpu, numba_version = llvm.get_host_cpu_name(), numba.__version__
    except ImportError:
        llvm_cpu = numba_version = None
    return dict(cpu_model=model or platform.processor() or platform.machine(), llvm_cpu=llvm_cpu,
                cores=os.cpu_count(), l2_kib_per_core=cache_kib(2), l3_kib=cache_kib(3),
                platform=platform.platform(), python=platform.python_version(), numba=numba_version)


def git_state(root):
    """``(commit, dirty)`` of the git work tree at ``root`` (``("unknown", None)`` outside one)."""
    import subprocess

    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                                timeout=10).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                                capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown", None
    if not re.fullmatch(r"[0-9a-f]{40}", commit):  # not a repository, or one without a commit
        return "unknown", None
    return commit, bool(status.strip())


#: what a run's jobs execute: the scripts of the pack and simulate rules, and the modules they import
RUN_SCRIPTS = ("workflow/scripts/pack.py", "workflow/scripts/simulate.py")
#: where run files are under ``results/``, the scripts that write them and the rule of their benchmark files
RUN_KINDS = {"runs": (RUN_SCRIPTS, "simulate"),
             "inference": (("workflow/scripts/pack.py", "workflow/scripts/infer_run.py"), "infer_run")}


def _imports(path, module):
    """The absolute names of every module ``path`` imports (at its top and inside functions alike);
    ``module``: its dotted name (``jcfpm.api``; a script: ``""``), for its relative imports."""
    import ast
    from importlib.util import resolve_name

    package = module if Path(path).name == "__init__.py" else module.rpartition(".")[0]

    def absolute(name):
        try:
            return resolve_name(name, package)
        except (ImportError, ValueError):  # relative beyond the top package: Python would not import it
            return None

    out = set()
    for node in ast.walk(ast.parse(Path(path).read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = absolute("." * node.level + (node.module or ""))
            if base:
                out.add(base)
                out.update(f"{base}.{a.name}" for a in node.names)  # ``from . import x``: x may be a module
        elif (isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            out.add(absolute(node.args[0].value))  # a registry's import_module(".jcfpm", __name__)
    out.discard(None)
    return out


def run_code(root, scripts=RUN_SCRIPTS):
    """The repository files (paths relative to ``root``) a run's jobs may execute: ``scripts`` and
    every module of ``root``'s ``jcfpm`` package they import, directly or through other modules, at the
    top of a module or inside a function, or by ``import_module`` with a literal name (a registry), read
    from the source, so an import made only on some path counts too; with the ``__init__.py`` of each
    package on the way."""
    root = Path(root)

    def source(name):
        base = root.joinpath(*name.split("."))
        for f in (base.with_suffix(".py"), base / "__init__.py"):
            if f.exists():
                return f
        return None

    files = set(scripts)
    todo = [(root / s, "") for s in scripts]
    seen = set()
    while todo:
        path, module = todo.pop()
        for name in _imports(path, module):
            parts = name.split(".")
            if parts[0] != "jcfpm":
                continue
            for k in range(1, len(parts) + 1):  # jcfpm, jcfpm.scenes, jcfpm.scenes.base: each runs its file
                sub = ".".join(parts[:k])
                f = source(sub)
                if f is not None and sub not in seen:
                    seen.add(sub)
                    files.add(f.relative_to(root).as_posix())
                    todo.append((f, sub))
    return sorted(files)


def code_changes(root, commit, run_commits, files):
    """``{run commit: [files]}``: for each commit of ``run_commits`` other than ``commit``, those of ``files``
    that differ between it and ``commit`` (``None`` where git cannot compare the two: an unknown commit, a
    commit not in this repository)."""
    import subprocess

    out = {}
    for c in sorted(run_commits):
        if c == commit:
            continue
        try:
            got = subprocess.run(["git", "diff", "--name-only", c, commit, "--", *files], cwd=root,
                                 capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            got = None
        out[c] = sorted(got.stdout.splitlines()) if got is not None and got.returncode == 0 else None
    return out


def run_costs(runs, benchmark_dir, rule="simulate", prefix=""):
    """One row per run file under ``runs`` (``results/runs``): run (its path there, no suffix), study, spheres,
    threads, steps, the solver's wall time [s] (the run file's, summed over every sitting of a resumed run),
    its core-hours (wall time x threads) and the job's peak resident memory [MiB] (``max_rss`` of the job's
    ``benchmark:`` file, the last sitting's; NaN without one), costliest first."""
    import numpy as np
    import pandas as pd

    from ..io import read_file_attrs

    rows = []
    for f in sorted(Path(runs).rglob("*.h5")):
        name = f.relative_to(runs).with_suffix("").as_posix()
        run = prefix + name
        try:
            a = read_file_attrs(f)
        except OSError:
            a = {}  # unreadable: listed with unknown costs, not dropped
        rss = (benchmark_row(Path(benchmark_dir) / rule / f"{name}.tsv") or {}).get("max_rss", np.nan)
        rss = rss if isinstance(rss, float) else np.nan
        rows.append(dict(run=run, study=run.split("/", 1)[0], n_particles=float(a.get("n_particles", np.nan)),
                         threads=float(a.get("threads", np.nan)), steps=float(a.get("steps", np.nan)),
                         wall_time_s=float(a.get("wall_time_s", np.nan)), max_rss_mib=rss))
    t = pd.DataFrame(rows, columns=["run", "study", "n_particles", "threads", "steps", "wall_time_s", "max_rss_mib"])
    t.insert(6, "core_hours", t.wall_time_s * t.threads / 3600.0)
    return t.sort_values(["core_hours", "run"], ascending=[False, True]).reset_index(drop=True)


RUN_COST_UNITS = dict(units={"threads": "1", "steps": "1", "wall_time_s": "s",
                             "core_hours": ("h", "solver wall time times threads"),
                             "max_rss_mib": ("MiB", "peak resident memory of the job (its last sitting)")})


def benchmark_row(path):
    """``{column: value}`` of the last row of a Snakemake ``benchmark:`` file (``s``, ``max_rss`` [MiB], ...;
    numbers as floats), None where it cannot be read."""
    try:
        lines = Path(path).read_text().splitlines()
        row = dict(zip(lines[0].split("\t"), lines[-1].split("\t"))) if len(lines) >= 2 else None
    except OSError:
        return None
    if row is None:
        return None
    out = {}
    for k, v in row.items():
        try:
            out[k] = float(v)
        except ValueError:
            out[k] = v
    return out


def job_times(benchmark_dir):
    """``(span_s, busy_s, job_s, jobs)`` of the jobs whose Snakemake ``benchmark:`` files are under
    ``benchmark_dir``: the span from the first job's start (its file's time less its seconds) to the last
    file, the time in which at least one job ran (the union of the jobs' intervals: a record made in
    several sittings leaves its pauses out), the sum of the jobs' seconds and their number (``(nan, nan, 0,
    0)`` without any).  A job resumed from its checkpoint counts its last sitting only."""
    spans, total = [], 0.0
    for f in Path(benchmark_dir).rglob("*.tsv"):
        row = benchmark_row(f)
        s = None if row is None else row.get("s")
        if not isinstance(s, float):
            continue
        end = f.stat().st_mtime
        spans.append((end - s, end))
        total += s
    if not spans:
        return float("nan"), float("nan"), 0.0, 0
    spans.sort()
    busy, (lo, hi) = 0.0, spans[0]
    for a, b in spans[1:]:
        if a > hi:
            busy += hi - lo
            lo, hi = a, b
        else:
            hi = max(hi, b)
    busy += hi - lo
    return max(b for _, b in spans) - spans[0][0], busy, total, len(spans)


def run_commits(run_files):
    """``{commit: runs}`` of the ``git_commit`` attribute of run files (``unknown`` where absent)."""
    import h5py

    out = {}
    for f in run_files:
        try:
            with h5py.File(f, "r") as h:
                c = h.attrs.get("git_commit", "unknown")
        except OSError:
            c = "unreadable"
        c = c.decode() if isinstance(c, bytes) else str(c)
        out[c] = out.get(c, 0) + 1
    return out


def page_name(rel):
    """The page name of a Markdown output (``rel``: its path under ``results/``): :data:`PAGE_NAMES`, else
    ``tables/X.md`` as ``X_table.md``, ``D/report.md`` as ``D_report.md``, ``D/X.md`` as ``X_report.md``."""
    if rel in PAGE_NAMES:
        return PAGE_NAMES[rel]
    parts = Path(rel).with_suffix("").parts
    if len(parts) == 2:
        folder, stem = parts
        if folder == "tables":
            return f"{stem}_table.md"
        return f"{folder}_report.md" if stem == "report" else f"{stem}_report.md"
    return "_".join(parts) + ".md"


#: a Markdown link or image: its text part, then its target
LINK = re.compile(r"(!?\[[^\]]*\])\(([^)\s]+)\)")


def _relink(text, new_target):
    """``text`` with each link's target ``t`` replaced by ``new_target(t)`` (kept where that is None)."""
    def sub(m):
        t = new_target(m.group(2))
        return m.group(0) if t is None else f"{m.group(1)}({t})"

    return LINK.sub(sub, text)


def _rewrite_links(text, source_dir, results):
    """Point the figure links of a page that lived in ``source_dir`` (under ``results``) at ``figures/``."""
    def target(t):
        try:
            rel = (Path(source_dir) / t).resolve().relative_to(Path(results).resolve() / "figures")
        except ValueError:
            return None
        return f"figures/{rel.as_posix()}"

    return _relink(text, target)


def collect_record(results, outputs, out, config, benchmark_dir="benchmarks", root="."):
    """Write the record ``out`` (module doc) from the workflow outputs ``outputs`` (paths under ``results``, as
    the rules name them: ``results/tables/...``); ``config``: the workflow config (its hash is stamped).
    Returns the stamp."""
    from datetime import datetime, timezone

    results, out = Path(results), Path(out)
    tmp = out.with_name(out.name + ".part")
    if tmp.exists():
        shutil.rmtree(tmp)
    try:
        (tmp / "data").mkdir(parents=True)
        (tmp / "figures").mkdir()
        pages = {}
        for f in sorted(set(outputs)):
            src = Path(f)
            rel = src.relative_to(results).as_posix()
            if not src.exists():
                raise FileNotFoundError(f"record: {src} (an output of the workflow) is missing")
            if src.suffix == ".png":
                shutil.copy2(src, tmp / "figures" / src.name)
            elif src.suffix == ".md":
                pages[page_name(rel)] = rel
                dest = tmp / "data" / rel
                dest.parent.mkdir(parents=True, exist_ok=True)
                dest.write_text(_rewrite_links(src.read_text(), src.parent, results))
            elif src.suffix in (".csv", ".json", ".h5", ".yaml"):
                dest = tmp / "data" / rel
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dest)
                side = sidecar_path(src)  # a CSV's units travel in its sidecar, which no rule declares
                if src.suffix == ".csv" and side.exists():
                    shutil.copy2(side, sidecar_path(dest))
        wall, busy, job_s, jobs = job_times(benchmark_dir)
        commit, dirty = git_state(root)
        runs, commits, changes, costs = [], {}, {}, []
        for kind, (scripts, rule) in RUN_KINDS.items():  # the studies' runs, the Bayesian calibration's
            files = sorted(str(p) for p in (results / kind).rglob("*.h5")) if (results / kind).exists() else []
            if not files:
                continue
            runs += files
            these = run_commits(files)
            for c, n in these.items():
                commits[c] = commits.get(c, 0) + n
            if commit != "unknown":
                for c, f in code_changes(root, commit, these, run_code(root, scripts)).items():
                    seen = changes.get(c, [])  # a commit with runs of both kinds: the union; unknown wins
                    changes[c] = None if f is None or seen is None else sorted(set(seen) | set(f))
            costs.append(run_costs(results / kind, benchmark_dir, rule, "" if kind == "runs" else f"{kind}/"))
        if costs:
            import pandas as pd

            every = pd.concat(costs, ignore_index=True).sort_values(["core_hours", "run"], ascending=[False, True])
            write_table(every.reset_index(drop=True), tmp / "data" / "run_costs.csv", "What each run cost",
                        **RUN_COST_UNITS)
        config_hash = hashlib.sha256(json.dumps(config, sort_keys=True, default=repr).encode()).hexdigest()
        stamp = dict(commit=commit, dirty=dirty, run_commits=commits, run_code_changes=changes, runs=len(runs),
                     machine=machine(),
                     wall_time_s=wall, busy_time_s=busy, job_seconds=job_s, jobs=jobs,
                     date=datetime.now(timezone.utc).strftime("%Y-%m-%d"), config_sha256=config_hash, pages=pages)
        (tmp / "stamp.json").write_text(json.dumps(stamp, indent=1, sort_keys=True) + "\n")
        for name, text in render(tmp).items():
            (tmp / name).write_text(text)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)  # a killed job leaves out.part, never a record that looks finished
    return stamp


# ----------------------------------------------------------------------------- pages from the data
def _hms(s):
    if s != s:  # NaN: no benchmark files
        return "unknown"
    h, rem = divmod(int(round(s)), 3600)
    return f"{h} h {rem // 60:02d} min" if h else f"{rem // 60} min {rem % 60:02d} s"


def stamp_line(stamp):
    """The line every page starts with: commit, machine, wall time."""
    m = stamp["machine"]
    commits = stamp.get("run_commits") or {}
    one = (f"every one of its {stamp['runs']} run files made at this commit" if set(commits) == {stamp["commit"]}
           else f"run files from commits {', '.join(f'{c[:10]} ({n})' for c, n in sorted(commits.items()))}"
           + _code_clause(stamp.get("run_code_changes")))
    dirty = " with uncommitted changes" if stamp.get("dirty") else ""
    return (f"> Record of commit `{stamp['commit'][:10]}`{dirty} ({one}), made {stamp['date']} on "
            f"{m['cpu_model']} ({m['cores']} cores, Python {m['python']}, numba {m['numba']}): "
            f"{stamp['jobs']} jobs, {_hms(stamp['wall_time_s'])} from the first one's start to the last one's end"
            + (f" ({_hms(stamp['busy_time_s'])} of it with jobs running)"
               if stamp.get("busy_time_s", stamp["wall_time_s"]) < stamp["wall_time_s"] - 1 else "")
            + f", {stamp['job_seconds']:.0f} s of job time. "
            "Generated from the record's data (jcfpm.reporting.record); do not edit by hand.\n")


def _code_clause(changes):
    """What the stamp says of the code between the run commits and the record's (:func:`code_changes`)."""
    if not changes:
        return ""
    unknown = sorted(c[:10] for c, f in changes.items() if f is None)
    changed = {c: f for c, f in changes.items() if f}
    if not unknown and not changed:
        return "; the code a run executes is the same at all of them as at this commit"
    parts = [f"{c[:10]}: {', '.join(f)}" for c, f in sorted(changed.items())]
    parts += [f"{c}: not comparable" for c in unknown]
    return "; the code a run executes differs from this commit's (" + "; ".join(parts) + ")"


def headline(data):
    """The headline numbers of a record's ``data/`` folder: a list of ``(quantity, value, source)`` rows,
    each computed from a table or summary there (a quantity whose source is missing is left out)."""
    import pandas as pd

    data = Path(data)
    rows = []
    t51 = data / "tables" / "table_5_1.csv"
    if t51.exists():
        rows += _table_5_1_rows(read_table(t51))
    prem = data / "premise" / "summary.json"
    if prem.exists():
        s = json.loads(prem.read_text())
        ratio = dict(zip(s["gamma"], s["ratio"]))
        rows.append(("UCS/UTS over γ " + ", ".join(f"{g:g}" for g in s["gamma"]),
                     ", ".join(f"{ratio[g]:.2f}" for g in s["gamma"]), "premise/summary.json"))
    conf = data / "confinement" / "summary.json"
    if conf.exists():
        fit = json.loads(conf.read_text())["fit"]
        rows.append(("confinement slope k (Mohr-Coulomb fit, σ3 ≤ "
                     f"{fit['sigma3_max_mpa']:g} MPa; Richart 4.1)", f"{fit['k']:.2f} ± {fit['k_se']:.2f}",
                     "confinement/summary.json"))
    cal = data / "calibration" / "summary.json"
    if cal.exists():
        for name, c in json.loads(cal.read_text())["cases"].items():
            par = c["parameters"]
            fit = ", ".join(f"{k} {_si(k, v)}" for k, v in par.items())
            rows.append((f"calibration case {name}" + ("" if c["converged"] else " (not converged)"),
                         f"{fit}: UCS {c['ucs_mean'] / 1e6:.2f} MPa at strain {c['strain_at_peak_mean']:.5f}",
                         "calibration/summary.json"))
    poi = data / "poisson" / "summary.json"
    if poi.exists():
        m = json.loads(poi.read_text())["mapping"]["calibration"]
        rows.append(("specimen Poisson's ratio, calibration case",
                     f"{m['specimen_nu']:.3f} ± {m['specimen_nu_std']:.3f} (ks/kn {m['particle_nu']:g}); volume "
                     f"reverses at {m['dilatancy_fraction']:.2f} of the peak", "poisson/summary.json"))
    spl = data / "splitting" / "summary.json"
    if spl.exists():
        a = json.loads(spl.read_text())
        rows.append(("splitting strength f_sp; f_sp / UTS", f"{a['f_sp_mpa']:.2f} ± {a['f_sp_std_mpa']:.2f} MPa; "
                     f"{a['f_sp_over_uts']:.2f} ± {a['f_sp_over_uts_std']:.2f} (EC2 {a['ec2_f_sp_over_uts']:.2f})",
                     "splitting/summary.json"))
    conv = data / "tables" / "size_convergence.csv"
    if conv.exists():
        from .convergence import convergence, read_size_table

        rows.append(("size study: does the UCS level off? (thesis 5.2)", convergence(read_size_table(conv))["text"],
                     "tables/size_convergence.csv"))
    sens = data / "sensitivity" / "summary.json"
    if sens.exists():
        a = json.loads(sens.read_text())
        lead = "; ".join(f"{out}: {', '.join(par)}" for out, par in a["leaders"].items())
        rows.append((f"what sets each output (Morris screening, {a['runs']} runs; the parameters within half of "
                     "the largest μ*)", lead,
                     "sensitivity/summary.json"))
    inf = data / "inference" / "summary.json"
    if inf.exists():
        a = json.loads(inf.read_text())
        fit = ", ".join(f"{k} {_si(k, v)}" for k, v in a["map"]["parameters"].items())
        err = ", ".join(f"{k} {100 * t['error_map']:+.1f} %" for k, t in a["targets"].items())
        rows.append((f"Bayesian calibration ({a['runs']} runs, ESS {a['ess']:.1f} of {a['samples']} samples)",
                     f"MAP {fit}; its error against each target: {err}", "inference/summary.json"))
    for key, name, label in (("clump", "shape", "clump"), ("grading", "grading", "grading"),
                             ("young", "young", "contact modulus"), ("friction_deg", "friction", "friction angle")):
        f = data / "tables" / f"study_{name}.csv"
        if f.exists():
            t = read_table(f)
            if "scene" in t:  # a study of more than one scene (shape: uniaxial and tension): the compression rows
                t = t[t.scene.fillna("uniaxial") == "uniaxial"]
            t = t[t.ucs.notna()]
            rows.append((f"{name} study: UCS, E per {label} (uniaxial compression, seed mean)", "; ".join(
                f"{_si(key, r[key])} {r['ucs'] / 1e6:.2f} MPa, {r['young_modulus'] / 1e9:.1f} GPa" for _, r in t.iterrows()),
                f"tables/study_{name}.csv"))
    costs = data / "run_costs.csv"
    if costs.exists():
        rows += _cost_rows(read_table(costs))
    for f in sorted((data / "tables").glob("*_k.csv")):
        t = read_table(f)
        key = t.columns[0]
        rows.append((f"confinement slope per {key} ({f.stem[:-2]})",
                     ", ".join(f"{r[key]} {r['k']:.2f}" for _, r in t.iterrows() if pd.notna(r["k"])),
                     f"tables/{f.name}"))
    return rows


def _threads(n):
    return "unknown threads" if n != n else f"{n:.0f} thread" + ("" if n == 1 else "s")


def _count(v):
    return "unknown" if v != v else f"{v:,.0f}"


def _gib(mib):
    return "unknown" if mib != mib else f"{mib / 1024:.1f} GiB"


def _cost_rows(c):
    """Headline rows of :func:`run_costs`' table: every run together, the costliest, and each radius of the
    size study (its longest run)."""
    rows = [("solver time of every run (results/runs, results/inference)", f"{len(c)} runs, {_hms(3600.0 * c.core_hours.sum())} of core time "
             f"({_hms(c.wall_time_s.sum())} of wall time)", "run_costs.csv")]
    top = c.iloc[0]
    rows.append(("costliest run", f"{top.run}: {_count(top.n_particles)} spheres, {_count(top.steps)} steps, "
                 f"{_hms(top.wall_time_s)} on {_threads(top.threads)}, peak memory {_gib(top.max_rss_mib)}",
                 "run_costs.csv"))
    size = c[c.study == "size"].copy()
    if len(size):
        from .tables import variant_values

        size["radius"] = [variant_values(r.split("/", 1)[1].rsplit("/", 1)[0]).get("radius") for r in size.run]
        parts = []
        for r, g in sorted(size.groupby("radius"), key=lambda kv: kv[0]):
            x = g.sort_values("wall_time_s").iloc[-1]
            parts.append(f"{1e3 * r:g} mm {_hms(x.wall_time_s)} ({_threads(x.threads)}, {_gib(x.max_rss_mib)})")
        rows.append(("size study: longest run per radius (wall time, peak memory)", "; ".join(parts),
                     "run_costs.csv"))
    return rows


def _si(name, v):
    """A calibrated parameter in the unit a reader expects (MPa, GPa; as it is otherwise)."""
    if isinstance(v, str):
        return v
    if name == "young":
        return f"{v / 1e9:.3g} GPa"
    if name in ("cohesion", "tensile_strength"):
        return f"{v / 1e6:.3g} MPa"
    if name == "friction_deg":
        return f"{v:.3g}°"
    return f"{v:.4g}"


def _table_5_1_rows(t):
    """Table 5.1's UCS and strain at peak (its CSV: quantity ``ucs`` [Pa] / ``strain_at_peak`` [1], jcfpm mean
    and spread over the seeds, the experiment) as headline rows."""
    out = []
    for _, r in t.iterrows():
        if r["quantity"] == "ucs":
            out.append(("UCS, calibration case (Table 5.1)", f"{r['jcfpm_mean'] / 1e6:.2f} ± "
                        f"{r['jcfpm_spread'] / 1e6:.2f} MPa (experiment {r['experiment'] / 1e6:.2f} MPa)",
                        "tables/table_5_1.csv"))
        elif r["quantity"] == "strain_at_peak":
            out.append(("strain at peak, calibration case (Table 5.1)", f"{r['jcfpm_mean']:.5f} ± "
                        f"{r['jcfpm_spread']:.5f} (experiment {r['experiment']:.5f})", "tables/table_5_1.csv"))
    return out


def render(record):
    """Every page of a record folder (``data/``, ``figures/``, ``stamp.json``): ``{file name: text}``."""
    record = Path(record)
    stamp = json.loads((record / "stamp.json").read_text())
    head = stamp_line(stamp)
    out = {}
    for name, rel in sorted(stamp["pages"].items()):
        out[name] = head + "\n" + (record / "data" / rel).read_text()
    rows = headline(record / "data")
    lines = ["# The results of record", "", head, "## Headline numbers", "",
             "| quantity | value | from |", "|---|---|---|"]
    lines += [f"| {q} | {v} | `{s}` |" for q, v, s in rows]
    lines += ["", "## Pages", ""] + [f"- [{n}]({n})" for n in sorted(stamp["pages"])]
    lines += ["", f"Figures: {len(list((record / 'figures').glob('*.png')))} in [figures/](figures/); data "
              "(summary.h5, every table as CSV with its units, each study's summary.json) in [data/](data/).", ""]
    out["README.md"] = "\n".join(lines)
    return out


def readme_block(record, link="docs/record"):
    """README's results block (between :data:`BEGIN` and :data:`END`) of a record folder: its stamp in short
    and the headline numbers as a table, each linked to the data it comes from (``link``: where README
    finds the published record)."""
    stamp = json.loads(Path(record, "stamp.json").read_text())
    rows = headline(Path(record) / "data")
    lines = [BEGIN, f"From the results of record ([{link}/]({link}/README.md)): commit `{stamp['commit'][:10]}`, "
             f"{stamp['machine']['cpu_model']}, {stamp['machine']['cores']} cores, "
             f"{_hms(stamp.get('busy_time_s', stamp['wall_time_s']))} with jobs running.", "", "| quantity | value | from |", "|---|---|---|"]
    lines += [f"| {q} | {v} | [{s}]({link}/data/{s}) |" for q, v, s in rows]
    return "\n".join(lines + [END])


def replace_block(text, block):
    """``text`` with the part between the markers (included) replaced by ``block``; ValueError without them."""
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < i:
        raise ValueError(f"README: no {BEGIN} ... {END} block to write the record's numbers into")
    return text[:i] + block + text[j + len(END):]


def docs_page(text, record_dir, docs_dir, link_dir=None):
    """A record page's text as a page of ``docs_dir``: its relative links to the record's files (figures,
    data, other pages; those that exist in ``record_dir``) pointing at ``link_dir`` (by default
    ``record_dir``: where the record will be read)."""
    rel = Path(os.path.relpath(record_dir if link_dir is None else link_dir, docs_dir)).as_posix()

    def target(t):
        if re.match(r"[a-z]+:|#|/", t) or not (Path(record_dir) / t.split("#")[0]).exists():
            return None
        return f"{rel}/{t}"

    return _relink(text, target)


def docs_pages(docs, source=None):
    """``{docs page: text}`` of :data:`DOCS_PAGES` for a published record folder ``docs`` (docs/record),
    read from ``source`` (by default ``docs`` itself)."""
    docs = Path(docs)
    src = docs if source is None else Path(source)
    return {docs.parent / name: docs_page((src / page).read_text(), src, docs.parent, docs)
            for page, name in DOCS_PAGES.items() if (src / page).exists()}


def publish(record, docs, readme=None, pages=None):
    """Copy the record folder into ``docs`` (replacing it), write the pages of :data:`DOCS_PAGES` beside it
    (:func:`docs_pages`), README's block, and fill the record's numbers into the prose pages
    (:mod:`jcfpm.reporting.citations`: README and ``pages``, by default every ``*.md`` beside ``docs``, that
    hold markers); returns the record's pages.  Everything is made from a copy (``docs.part``) first, so a
    marker that cannot be filled, or a README without its block, leaves the docs as they were."""
    from .citations import fill, has_markers

    record, docs = Path(record), Path(docs)
    part = docs.with_name(docs.name + ".part")
    if part.exists():
        shutil.rmtree(part)
    shutil.copytree(record, part)
    try:
        copies = docs_pages(docs, part)
        texts = {}
        if readme:
            link = Path(os.path.relpath(docs.resolve(), Path(readme).resolve().parent)).as_posix()
            texts[Path(readme)] = replace_block(Path(readme).read_text(), readme_block(part, link))
        for f in (sorted(docs.parent.glob("*.md")) if pages is None else [Path(x) for x in pages]):
            if f not in copies:
                texts.setdefault(f, f.read_text())
        new = {f: fill(t, f, part, docs) for f, t in texts.items() if has_markers(t) or f == Path(readme or "")}
    except BaseException:
        shutil.rmtree(part, ignore_errors=True)
        raise
    if docs.exists():
        shutil.rmtree(docs)
    os.replace(part, docs)
    for f, t in {**copies, **new}.items():
        if not f.exists() or t != f.read_text():
            with atomic_path(f) as tmp:
                Path(tmp).write_text(t)
    return sorted(p.name for p in docs.glob("*.md"))


# ----------------------------------------------------------------------------- your results against the record
#: columns a comparison leaves out: what a run cost, which depends on the machine and its load, not the model
COST_COLUMNS = ("wall_time_s", "setup_time_s", "jit_load_time_s", "particle_steps_per_s")


def compare_tables(ours, record):
    """Rows ``(column, rows, max_rel_diff, worst_at)`` for every column of the record's table but the run
    costs of :data:`COST_COLUMNS` (``ours``, ``record``: :func:`read_table` frames), over the rows whose
    keys (:func:`jcfpm.reporting.tables.row_keys` of the record's table; rows of the same key matched in
    their order) match:

    - a numeric column: the largest ``|ours / record - 1|`` and the key where it is (``inf`` where one
      side has a value and the other none, or where the record's value is 0 and yours is not);
    - a text column that is a value (``tables.TEXT_VALUES``): ``inf`` where any row differs, else 0;
    - ``(column, 0, inf, "column only in the record")`` for a column your table lacks, and
      ``(None, n, nan, "...")`` rows for keys that only one side has."""
    import numpy as np
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    keys = row_keys(record)
    missing = [k for k in keys if k not in ours.columns]
    if missing:
        return [(None, 0, float("nan"), f"no key columns {missing} in your table")]
    if record.duplicated(keys).any() or ours.duplicated(keys).any():  # rows of one key: matched in their order
        ours, record = (t.assign(row=t.groupby(keys, dropna=False).cumcount()) for t in (ours, record))
        keys = keys + ["row"]
    m = ours.merge(record, on=keys, how="outer", suffixes=("", " (record)"), indicator=True)
    out = []
    for side, label in (("left_only", "rows only in yours"), ("right_only", "rows only in the record")):
        n = int((m["_merge"] == side).sum())
        if n:
            out.append((None, n, float("nan"), label))
    m = m[m["_merge"] == "both"]

    def at(k):
        return ", ".join(f"{key}={m[key].iloc[k]}" for key in keys)

    for c in record.columns:
        if c in keys or c in COST_COLUMNS:
            continue
        if c not in ours.columns:
            out.append((c, 0, float("inf"), "column only in the record"))
            continue
        if not len(m):
            continue
        if not is_numeric_dtype(record[c]) or is_bool_dtype(record[c]):
            a, b = m[c].astype(str).to_numpy(), m[f"{c} (record)"].astype(str).to_numpy()
            bad = np.flatnonzero(a != b)
            out.append((c, len(m), float("inf") if len(bad) else 0.0, at(bad[0]) if len(bad) else at(0)))
            continue
        a, b = m[c].to_numpy(dtype=float), m[f"{c} (record)"].to_numpy(dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(a / b - 1.0)
        rel[(a == b) | (np.isnan(a) & np.isnan(b))] = 0.0  # equal, both infinite or both empty
        rel[np.isnan(rel)] = np.inf  # a value on one side only, or against an infinite one
        k = int(np.argmax(rel))
        out.append((c, len(rel), float(rel[k]), at(k)))
    return out


def compare(results, record):
    """Every table of a record (``record``: a record folder, its ``data/``) that ``results`` (a results
    folder) has too, compared by :func:`compare_tables`: a DataFrame of table, column, rows, max_rel_diff
    (1: a relative difference of 100 %; inf: a value on one side only), worst_at (the key of the largest)."""
    import pandas as pd

    rows = []
    data = Path(record) / "data"
    for f in sorted(data.rglob("*.csv")):
        rel = f.relative_to(data)
        mine = Path(results) / rel
        if not mine.exists() or not sidecar_path(f).exists():
            continue
        try:
            got = compare_tables(read_table(mine), read_table(f))
        except ValueError as e:
            got = [(None, 0, float("nan"), str(e))]
        rows += [(rel.as_posix(), *r) for r in got]
    return pd.DataFrame(rows, columns=["table", "column", "rows", "max_rel_diff", "worst_at"])


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(prog="python -m jcfpm.reporting.record",
                                 description="publish a record folder (snakemake -j2 record) into the docs, "
                                             "or compare your results with it")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("publish", help="copy RECORD into DOCS and write README's results block")
    p.add_argument("record", help="the record folder (results/record)")
    p.add_argument("docs", help="where it goes (docs/record; replaced)")
    p.add_argument("--readme", help="README with a record block to write (README.md)")
    d = sub.add_parser("diff", help="compare the tables of RESULTS with the record's (exit 1 above --tolerance, "
                                    "2 with no table in common)")
    d.add_argument("results", help="your results folder (results)")
    d.add_argument("record", help="the record folder (docs/record or results/record)")
    d.add_argument("--tolerance", type=float, default=0.0,
                   help="relative difference [1] above which a column is listed (default 0: every difference)")
    a = ap.parse_args(argv)
    if a.cmd == "diff":
        if a.tolerance < 0:
            ap.error(f"--tolerance = {a.tolerance}: must be >= 0 (a relative difference, 0.05 = 5 %)")
        for f in (Path(a.results), Path(a.record) / "data"):
            if not f.is_dir():
                ap.error(f"{f}: no such folder")
        import pandas as pd

        t = compare(a.results, a.record)
        theirs = sum(1 for f in (Path(a.record) / "data").rglob("*.csv") if sidecar_path(f).exists())
        if t.empty:
            print(f"{a.results} and {a.record}: no table in common (the record has {theirs}; is {a.results} "
                  "a results folder?)", file=sys.stderr)
            return 2
        if theirs > t.table.nunique():
            print(f"{theirs - t.table.nunique()} of the record's {theirs} tables are not in {a.results}")
        bad = t[(t.max_rel_diff > a.tolerance) | t.column.isna()]
        print(f"{t.table.nunique()} tables, {t.column.notna().sum()} columns compared (not the run costs "
              f"{', '.join(COST_COLUMNS)}); " + (f"{len(bad)} above a relative difference of {a.tolerance:g}:"
                                                if len(bad) else f"none above a relative difference of {a.tolerance:g}"))
        for _, r in bad.sort_values("max_rel_diff", ascending=False).iterrows():
            if pd.isna(r.column):
                what = f"{r.worst_at} ({r.rows})"
            elif r.worst_at == "column only in the record":
                what = f"{r.column}: only in the record"
            elif r.max_rel_diff == float("inf"):
                what = f"{r.column}: a value on one side only, another text, or yours against a record 0, at {r.worst_at}"
            else:
                what = f"{r.column}: {100 * r.max_rel_diff:.3g} % at {r.worst_at} ({r.rows} rows)"
            print(f"  {r.table}: {what}")
        return 1 if len(bad) else 0
    pages = publish(a.record, a.docs, a.readme)
    print(f"{a.docs}: {len(pages)} pages ({', '.join(pages)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
