"""Parameter studies: from the workflow config to the list of packings and runs.

Pure Python, no files (but a study's own packing files, read to check them): the Snakemake rules (through the study modules' workflow interface,
:mod:`jcfpm.studies`) call these.  The `studies` section's own study, the chapter-5 report
(registered as ``thesis``), has its workflow interface here too (the end of this module).

A study has a base packing (``method``, ``radius`` [m], ``fuzz`` [-]; or its own packing files,
``file`` or ``folder`` with ``shape`` and its size: :func:`own_packings`), optional
parameter overrides, a ``vary`` mapping ``key -> list of values`` (a packing key or any
:data:`jcfpm.params.PARAMS` name; several keys give their Cartesian product) and a seed
count.  A variant's path is its varied ``key~value`` pairs joined by ``/`` (``base``
when nothing varies).  Two variants of different studies that resolve to the same
packing and parameters are the same computation: the run belongs to the first study
(config order) and the others reuse its file.
"""
from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np

from ..io import InputError
from ..params import PARAMS, load_params_file, suggest, validate_params
from ..reporting import study_report

PACKING_KEYS = ("method", "radius", "fuzz", "clump", "grading")
#: a generated packing where the study is silent: the thesis' 1.25 mm random packing of spheres
PACKING_DEFAULTS = {"method": "random", "radius": 1.25e-3, "fuzz": 0.0, "clump": "none", "grading": "none"}
#: what a clump packing of the workflow integrates its clumps' mass on (jcfpm pack --clump-discretization)
CLUMP_DISCRETIZATION = 15
#: the keys of a study's own packings (``packing: {file: ...}`` or ``{folder: ...}``, with their specimen)
OWN_PACKING_KEYS = ("file", "folder", "shape", "diameter", "height", "box")
#: the packing files of a ``packing.folder``: jcfpm HDF5 or Yade text files, by their ending
PACKING_SUFFIXES = (".txt", ".h5", ".hdf5")


def fmt(v):
    """Value as it appears in paths: ``0.00125``, ``9e+06``, ``1.45``, ``random``."""
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def packing_path(method, radius, fuzz, seed, clump="none", grading="none"):
    """The packing file of the ``pack`` rules: ``method~M/radius~R/fuzz~F/seed~S.h5`` for spheres of one
    radius (or fuzzed), ``.../clump~T/seed~S.h5`` for their clumps, ``method~M/grading~G/[clump~T/]seed~S.h5``
    for a graded packing (its radii from the config's ``gradings.G``)."""
    base = (f"results/packings/method~{method}/grading~{grading}" if grading != "none" else
            f"results/packings/method~{method}/radius~{fmt(float(radius))}/fuzz~{fmt(float(fuzz))}")
    return f"{base}/clump~{clump}/seed~{seed}.h5" if clump != "none" else f"{base}/seed~{seed}.h5"


def packing_key(packing, seed):
    """The packing request of a run's ``packing`` entry: ``(method, radius, fuzz, seed)`` for spheres,
    with ``(clump, grading)`` after it for a clump or graded packing (:func:`packing_path` takes either)."""
    key = (packing["method"], float(packing["radius"]), float(packing["fuzz"]), int(seed))
    extra = (packing.get("clump", "none"), packing.get("grading", "none"))
    return key if extra == ("none", "none") else key + extra


def grading_curve(config, name):
    """``(sizes [m], passing [-])`` of the config's grading ``name`` (``gradings.NAME``: ``{fuller: Q, d_min: m,
    d_max: m}`` or ``{file: PATH}``, a sieve CSV: :mod:`jcfpm.specimen.grading`); InputError naming the key."""
    from ..specimen.grading import fuller, read_grading

    spec = (config.get("gradings") or {}).get(name)
    if spec is None:
        known = ", ".join(config.get("gradings") or {}) or "none defined"
        raise InputError(f"grading = {name!r}: not a grading of the config's gradings section ({known})")
    try:
        if "file" in spec:
            return read_grading(spec["file"])
        unknown = sorted(set(spec) - {"fuller", "d_min", "d_max"})
        if unknown or not {"fuller", "d_min", "d_max"} <= set(spec):
            raise InputError("give {fuller: Q, d_min: m, d_max: m} or {file: sieve.csv}")
        return fuller(float(spec["fuller"]), float(spec["d_max"]), float(spec["d_min"]))
    except InputError as e:
        raise InputError(f"gradings.{name}: {e}") from None


def specimen_arguments(config):
    """The specimen keyword arguments of :func:`jcfpm.specimen.packing.make_packing` from the config."""
    spec = config.get("specimen") or {}
    shape = spec.get("shape", "cylinder")
    return dict(shape=shape, diameter=spec.get("diameter", 0.05), height=spec.get("height", 0.1),
                box=spec.get("box") if shape == "box" else None)


def run_identity(packing, seed, params):
    """What makes two runs the same computation: packing (method, radius, fuzz; a study's own packing: its
    file and specimen), seed and parameters."""
    if "file" in packing:
        return ("file", packing["file"], json.dumps(packing.get("specimen", {}), sort_keys=True), int(seed),
                tuple(sorted(params.items())))
    return packing_key(packing, seed) + (tuple(sorted(params.items())),)


def config_section(config, name, keys):
    """The config section ``name`` (None when absent or ``enabled: false``), its keys checked
    against ``keys``: an unknown key raises :class:`InputError` naming it and the allowed ones."""
    s = config.get(name)
    if not s or not s.get("enabled", True):
        return None
    unknown = sorted(set(s) - set(keys))
    if unknown:
        raise InputError(f"{name}.{unknown[0]}: unknown key; allowed: {', '.join(keys)}")
    return s


def packing_sizes(config, packing):
    """What a job's request needs of a clump or graded packing (:func:`jcfpm.studies.resources.run_request`):
    ``clump_members`` and ``clump_scale`` (member radius over the sphere's) of its template, ``r_mean``,
    ``r3_mean`` [m, m^3] and ``r_min`` [m] of its grading's radii; ``{}`` for spheres of one radius."""
    out = {}
    if packing.get("grading", "none") != "none":
        from ..specimen.grading import grading_radii

        r = grading_radii(*grading_curve(config, packing["grading"]), 2000)
        out.update(r_mean=float(r.mean()), r3_mean=float(np.mean(r ** 3)), r_min=float(r.min()))
    if packing.get("clump", "none") != "none":
        import math

        from ..specimen.clumps import read_template, template_volume

        rel_pos, rel_rad, _ = read_template(packing["clump"])
        vol, _ = template_volume(rel_pos, rel_rad)
        out.update(clump_members=int(len(rel_rad)),
                   clump_scale=float(rel_rad.min() * (4.0 / 3.0 * math.pi / vol) ** (1.0 / 3.0)))
    return out


def check_packing_entry(where, packing, seed, config):
    from ..specimen import METHODS, check_arguments
    from ..specimen.clumps import TEMPLATES

    try:
        clump, grading = str(packing.get("clump", "none")), str(packing.get("grading", "none"))
        if clump != "none" and clump not in TEMPLATES:
            raise InputError(f"clump = {clump!r}: a template of the workflow: none, {', '.join(TEMPLATES)} (a template "
                             "file: make the packings with jcfpm pack --clump FILE and give them as packing.folder)")
        if grading != "none":
            sizes, _ = grading_curve(config, grading)
            method = METHODS.get(packing["method"])
            if method is None or not method.graded:
                raise InputError(f"method = {packing['method']!r}: takes no grading (methods that do: "
                                 f"{', '.join(k for k, m in METHODS.items() if m.graded)})")
            if float(packing["fuzz"]) != 0.0:
                raise InputError(f"fuzz = {packing['fuzz']!r}: must be 0 with a grading")
            check_arguments(packing["method"], float(sizes[-1]) / 2, 0.0, seed, **specimen_arguments(config))
        else:
            check_arguments(packing["method"], packing["radius"], packing["fuzz"], seed, **specimen_arguments(config))
    except InputError as e:
        raise InputError(f"{where}: {e}") from None


def own_packings(name, study):
    """The packings of a study that brings its own (``packing: {file: PATH}`` or ``{folder: PATH}``, paths
    relative to the working folder): one per seed, a folder's packing files (:data:`PACKING_SUFFIXES`)
    sorted by name, seed k the k-th (1-based; the study's ``seeds`` is not used); ``None`` for a study
    whose packings the workflow makes.  Each is a run's ``packing`` entry: ``file``, ``specimen`` (the
    study's ``shape``, ``diameter``, ``height``, ``box``: :func:`jcfpm.api.simulate`'s ``specimen``),
    ``method`` ``"file"``, ``radius`` (mid-range radius [m]) and ``fuzz`` (half-range over it, so
    ``radius (1 - fuzz)`` is the smallest radius), ``n_spheres`` and ``height`` (the z extent [m]) for
    the job's request (:func:`jcfpm.studies.resources.run_request`).  Every file is read and checked here,
    before any job starts: a missing file or folder, a folder without packing files, a packing without a
    shape (a Yade text file) and no ``shape`` given, or a specimen that contradicts the packing raise
    :class:`InputError` naming the key."""
    from ..io import read_clumps, read_packing
    from ..specimen import check_packing, specimen_attrs

    pk = dict(study.get("packing") or {})
    where = f"studies.{name}.packing"
    if "file" not in pk and "folder" not in pk:
        return None
    if "file" in pk and "folder" in pk:
        raise InputError(f"{where}: give file or folder, not both")
    for k in pk:
        if k not in OWN_PACKING_KEYS:
            raise InputError(f"{where}.{k}: not a key of a study's own packings (the file's spheres are given); "
                             f"allowed: {', '.join(OWN_PACKING_KEYS)}")
    for k in study.get("vary") or {}:
        if k in PACKING_KEYS:
            raise InputError(f"studies.{name}.vary.{k}: a study of its own packings ({where}.file or .folder) "
                             "cannot vary the packing generator's keys")
    if "file" in pk:
        files = [Path(str(pk["file"]))]
        if not files[0].is_file():
            raise InputError(f"{where}.file = {str(pk['file'])!r}: file not found")
    else:
        folder = Path(str(pk["folder"]))
        if not folder.is_dir():
            raise InputError(f"{where}.folder = {str(pk['folder'])!r}: folder not found")
        files = sorted(f for f in folder.iterdir() if f.is_file() and not f.name.startswith(".")
                       and f.suffix.lower() in PACKING_SUFFIXES)
        if not files:
            raise InputError(f"{where}.folder = {str(pk['folder'])!r}: no packing files (*"
                             f"{', *'.join(PACKING_SUFFIXES)}) in it")
    spec = {k: (tuple(pk[k]) if k == "box" else pk[k]) for k in ("shape", "diameter", "height", "box") if k in pk}
    out = []
    for f in files:
        pos, rad, attrs = read_packing(f)
        if "shape" not in spec and not attrs.get("shape"):
            raise InputError(f"{where}.shape: not given, and {f} carries no specimen shape (a Yade text packing "
                             "never does): give shape: cylinder (diameter, height [m]) or shape: box (box: [lx, ly, "
                             "lz] [m]); a size not given is taken from the sphere extent")
        try:
            check_packing(pos, rad, attrs, f, read_clumps(f))  # a clump's members may overlap each other
        except InputError as e:
            raise InputError(f"{where}: {e}") from None
        specimen_attrs(pos, rad, attrs, source=f, prefix=f"{where}.", **spec)  # its errors name the key
        lo, hi = float(rad.min()), float(rad.max())
        out.append(dict(method="file", radius=0.5 * (lo + hi), fuzz=(hi - lo) / (hi + lo), file=str(f),
                        specimen={k: (list(v) if k == "box" else v) for k, v in spec.items()},
                        n_spheres=int(len(rad)), height=float(np.max(pos[:, 2] + rad) - np.min(pos[:, 2] - rad))))
    return out


def _variants(study_name, study):
    vary = study.get("vary") or {}
    for k in vary:
        if k not in PACKING_KEYS and k not in PARAMS:
            raise InputError(f"studies.{study_name}.vary.{k}: unknown key{suggest(k, PACKING_KEYS + tuple(PARAMS))}; allowed: "
                             f"{', '.join(PACKING_KEYS + tuple(PARAMS))}")
        if not isinstance(vary[k], list) or not vary[k]:
            raise InputError(f"studies.{study_name}.vary.{k} = {vary[k]!r}: must be a non-empty list")
    keys = list(vary)
    for combo in itertools.product(*[vary[k] for k in keys]):
        yield dict(zip(keys, combo))


def _seeds_of(name, study):
    """``{(key, fmt(value)): seeds}`` of a study's ``seeds_of`` (``KEY: {VALUE: seeds}``): InputError naming the
    entry when KEY is not varied or VALUE is not one of its values."""
    vary = study.get("vary") or {}
    out = {}
    for key, by_value in (study.get("seeds_of") or {}).items():
        if key not in vary:
            raise InputError(f"studies.{name}.seeds_of.{key}: not a key of the study's vary ({', '.join(vary) or 'none'})")
        values = {fmt(v) for v in vary[key]}
        for value, n in (by_value or {}).items():
            if isinstance(value, str):  # a number YAML read as text ("0.25e-3")
                try:
                    value = float(value)
                except ValueError:
                    pass
            if fmt(value) not in values:
                raise InputError(f"studies.{name}.seeds_of.{key}.{value}: not one of vary.{key} "
                                 f"({', '.join(sorted(values))})")
            if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 100:
                raise InputError(f"studies.{name}.seeds_of.{key}.{value} = {n!r}: seeds must be an integer 1-100")
            out[(key, fmt(value))] = n
    return out


def study_params_file(name, study):
    """The parameters of the parameter file ``params_file`` of the study ``name`` (a path relative to the
    working folder; :func:`jcfpm.params.load_params_file`), ``{}`` without one; raises
    :class:`InputError` naming the study, the file and the key."""
    path = study.get("params_file")
    if not path:
        return {}
    try:
        return load_params_file(path)
    except InputError as e:
        raise InputError(f"studies.{name}.params_file: {e}") from None


def expand_studies(config):
    """All runs of all studies.

    Returns a list of dicts with ``study``, ``variant`` (path), ``seed``, ``values``
    (the varied values), ``packing`` (method, radius, fuzz; a study's own packing file:
    :func:`own_packings`' entry), ``params`` (validated),
    ``path`` (where the run file is) and ``owner`` (True for the study that computes it).
    A run's parameters: the top-level ``params``, then the study's ``params_file``
    (:func:`study_params_file`), its ``params``, its ``vary`` values (a later one wins).
    Raises :class:`InputError` naming the bad key before any work starts.
    """
    base_params = dict(config.get("params") or {})
    default_seeds = int(config.get("seeds", 1))
    runs, owners = [], {}
    for name, study in (config.get("studies") or {}).items():
        if not study.get("enabled", True):
            continue
        pk = dict(study.get("packing") or {})
        own = own_packings(name, study)  # the study's own packing files, one per seed (None: generated ones)
        for k in pk:
            if k in OWN_PACKING_KEYS and not own:
                raise InputError(f"studies.{name}.packing.{k}: a key of a study's own packings; give packing.file "
                                 "or packing.folder with it")
            if k not in PACKING_KEYS and not own:
                hint = suggest(k, PACKING_KEYS + OWN_PACKING_KEYS)
                raise InputError(f"studies.{name}.packing.{k}: unknown key{hint}; "
                                 f"allowed: {', '.join(PACKING_KEYS)}, or file or folder with "
                                 f"{', '.join(OWN_PACKING_KEYS[2:])}")
        n_study = len(own) if own else int(study.get("seeds", default_seeds))
        seeds_of = _seeds_of(name, study) if not own else {}
        file_params = study_params_file(name, study)
        for values in _variants(name, study):
            n_seeds = next((n for (k, v), n in seeds_of.items() if fmt(values[k]) == v), n_study)
            packing = {**PACKING_DEFAULTS, **pk}
            params = {**base_params, **file_params, **(study.get("params") or {})}
            for k, v in values.items():
                (packing if k in PACKING_KEYS else params)[k] = v
            try:
                params = validate_params(params)
            except InputError as e:
                raise InputError(f"studies.{name} ({values or 'base'}): {e}") from None
            params.pop("threads")  # set by the rule, not by the study
            if not own:
                check_packing_entry(f"studies.{name} ({values or 'base'})", packing, 1, config)
                packing.update(packing_sizes(config, packing))
            variant = "/".join(f"{k}~{fmt(v)}" for k, v in values.items()) or "base"
            for seed in range(1, n_seeds + 1):
                if own:
                    packing = own[seed - 1]
                ident = run_identity(packing, seed, params)
                path = f"results/runs/{name}/{variant}/seed~{seed}.h5"
                owner = ident not in owners
                if owner:
                    owners[ident] = path
                runs.append(dict(study=name, variant=variant, seed=seed, values=values,
                                 packing=dict(packing), params=params, owner=owner, path=owners[ident]))
    if not runs:
        raise InputError("studies: no enabled study")
    return runs


def packing_requests(config, runs):
    """Unique packings needed by the runs and by the packing tables: list of (method, radius, fuzz, seed)
    (a study's own packing files are not made: none of them)."""
    need = {packing_key(r["packing"], r["seed"]) for r in runs if "file" not in r["packing"]}
    tab = config.get("packing_table") or {}
    seeds = int(tab.get("seeds", 1))
    for method in tab.get("methods", ["random"]):
        for radius in tab.get("radii", []):
            check_packing_entry("packing_table", {"method": method, "radius": radius, "fuzz": 0.0}, 1, config)
            # a lattice does not depend on the seed: one packing of it
            for seed in range(1, (1 if method == "hexagonal" else seeds) + 1):
                need.add((method, float(radius), 0.0, seed))
    return sorted(need)



# ----------------------------------------------------------------------------- the workflow's lookups
_CACHE = {}


def config_key(config):
    """The config's content as one string: the key of :func:`once`."""
    return json.dumps(config, sort_keys=True, default=repr)


def once(config, name, compute):
    """``compute(config)``, computed once per config content and ``name`` (the Snakefile asks every study
    module for its files, and each asks for the same expanded runs): the same object at every call, to
    read, not to change."""
    key = (name, config_key(config))
    if key not in _CACHE:
        _CACHE[key] = compute(config)
    return _CACHE[key]


def study_runs(config):
    """:func:`expand_studies` of ``config`` (:func:`once`)."""
    return once(config, "studies", expand_studies)


def runs_of(runs, *studies):
    """The runs of ``studies`` (a shared run names the file of the study that computes it)."""
    return [r for r in runs if r["study"] in studies]


def run_files(runs):
    """The run files of ``runs``, sorted, each once."""
    return sorted({r["path"] for r in runs})


def run_index(runs, keys=("study", "path", "seed", "params")):
    """``keys`` of every run, as plain values (what a report rule passes its script as ``params``)."""
    return [{k: r[k] for k in keys} for r in runs]


def no_run_requests(config, prior=()):
    """``run_requests`` of a study that reads runs of the ``studies`` section only: it adds none."""
    return []


def in_every_all(config):
    """``in_all`` of a study that ``snakemake all`` builds whenever the config has it (its ``outputs``
    are ``{}`` otherwise)."""
    return True


def index_rule(index):
    """``(inputs, params)`` of a report rule that reads the runs ``index(config)`` lists (dicts with a
    ``path``: :func:`run_index`): ``inputs(config) = {"runs": their files}``, ``params(config) =
    {"index": index(config)}``."""
    def inputs(config):
        return {"runs": run_files(index(config))}

    def params(config):
        return {"index": index(config)}

    return inputs, params


def captions_of(outputs, names, category):
    """path -> (caption, category) of the outputs named in ``names`` (output name -> caption), for
    a study's ``captions``."""
    return {outputs[k]: (caption, category) for k, caption in names.items() if k in outputs}


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
# The `studies` section's own study, registered as ``thesis``: the chapter-5 report (jcfpm.reporting.study_report)
# of every study there, its crack figures and the packing slices (workflow/rules/aggregate.smk, figures.smk,
# cracks.smk; packing.smk's packing_slice). Several rules: one function per rule, ``outputs`` is all of them.
SECTIONS = ("studies", "packing_table")  # the config entries it is built from (`studies` is required)
SUMMARY = "results/summary.h5"
REPORT = "results/report.md"
CRACK_LABELS = {
    "calibration": "calibration case",
    "hexagonal": "hexagonal packing at the calibration case's radius (packing study; its random partner is the calibration case)",
}


def run_requests(config, prior=()):
    """Runs beyond the `studies` section's: none (that section's runs come first, :func:`study_runs`)."""
    return []


def packing_files(config):
    """The packing files the `studies` section's runs and the packing tables need."""
    return [packing_path(*p) for p in packing_requests(config, study_runs(config))]


def table_files(config):
    return study_report.table_files(r["study"] for r in study_runs(config))


def figure_files(config):
    return study_report.figure_files((r["study"] for r in study_runs(config)),
                                     packing_requests(config, study_runs(config)))


def slice_files(config):
    """A mid-plane slice of every packing (none with ``packing_table.slices: false``)."""
    if not config.get("packing_table", {}).get("slices", True):
        return []
    return [packing_path(*p).replace("results/packings/", "results/figures/slices/").replace(".h5", ".png")
            for p in packing_requests(config, study_runs(config)) if len(p) == 4]  # spheres of one radius or fuzzed


def crack_cases(config):
    """The runs whose cracks the workflow draws, case -> run file: ``calibration`` (calibration/base,
    seed 1; also the random member of the packing study's pair at its radius) and ``hexagonal`` (the
    packing study's hexagonal run at the calibration case's radius, seed 1: the thesis' odd second
    peak, Fig. 5.20), each where the config has it."""
    runs = study_runs(config)
    calib = next((r for r in runs if (r["study"], r["variant"], r["seed"]) == ("calibration", "base", 1)), None)
    if calib is None:
        return {}
    cases = {"calibration": calib["path"]}
    for r in runs:
        if (r["study"] == "packing" and r["seed"] == 1 and r["packing"]["method"] == "hexagonal"
                and r["packing"]["radius"] == calib["packing"]["radius"]):
            cases["hexagonal"] = r["path"]
    return cases


def crack_inputs(config):
    """``crack_figures``' input function: wildcards -> ``{"run": the case's run file}``."""
    cases = crack_cases(config)

    def run_of(wildcards):
        return {"run": cases[wildcards.crack]}

    return run_of


def crack_label(wildcards):
    """How the captions name a crack case (``crack_figures``' ``params.label``)."""
    return CRACK_LABELS[wildcards.crack]


def crack_outputs(case):
    """``crack_figures``' files of one case (``"{crack}"``: the rule's wildcard)."""
    return {"figures": study_report.crack_figure_files(case)}


def inputs(config):
    """What ``aggregate`` reads: every run of the `studies` section, the packings."""
    return {"runs": run_files(study_runs(config)), "packings": packing_files(config)}


def params(config):
    """``aggregate``'s params: every (study, variant, seed) with its file (a shared run once per study), the
    simulation parameters."""
    return {"index": run_index(study_runs(config), ("study", "variant", "seed", "packing", "params", "path")),
            "sim": config.get("params", {})}


def aggregate_outputs(config):
    return {"summary": SUMMARY, "tables": table_files(config)}


def figure_inputs(config):
    return {"summary": SUMMARY, "packings": packing_files(config)}


def figure_outputs(config):
    return {"figures": figure_files(config)}


def report_inputs(config):
    return {"summary": SUMMARY, "packings": packing_files(config), "figures": figure_files(config)}


def report_params(config):
    return {"sim": config.get("params", {})}


def report_outputs(config):
    return {"report": REPORT}


def outputs(config):
    """Every file of the chapter-5 report: summary and tables, figures, report.md, crack figures, slices."""
    return {**aggregate_outputs(config), **figure_outputs(config), **report_outputs(config),
            "cracks": [f for case in crack_cases(config) for f in crack_outputs(case)["figures"]],
            "slices": slice_files(config)}


def in_all(config):
    return True


def captions(config):
    """Every PNG and CSV of the report with its caption (:func:`jcfpm.reporting.study_report.caption_name`;
    the crack figures' for the rule's ``{crack}`` paths: its ``params.label`` names the case)."""
    caption_name = study_report.caption_name
    out = {f: (caption_name(f), "Thesis tables") for f in table_files(config) if f.endswith(".csv")}
    out.update({f: (caption_name(f), "Thesis figures") for f in figure_files(config) if f.endswith(".png")})
    out.update({f: (caption_name(f), "Cracks") for f in crack_outputs("{crack}")["figures"] if f.endswith(".png")})
    return out
