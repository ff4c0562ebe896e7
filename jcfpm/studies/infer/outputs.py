"""The files of an inference and the outputs of its runs.

Layout (under the inference folder, ``results/inference`` in the workflow)::

    iter~T/samples.csv                      the samples of iteration T: sample, the free parameters, z_<name>
    iter~T/proposal.json                    the proposal they were drawn from (smc.proposal_log_pdf)
    iter~T/sample~K/TEST/seed~S.h5          one run (jcfpm.api.simulate): TEST uniaxial, tension, brazilian, confined~P
    iter~T/outputs.csv                      per sample: every target's output, seed mean, std and valid seeds

A sample's output of a target is the mean over its seeds, each seed's value from its run file:
the scene's attribute (:data:`.config.TARGETS`; ``ucs``, ``strain_at_peak``, ``uts`` and ``f_sp`` only
from a run that passed its peak, status ``ok``), ``k`` the least-squares slope of σ1 at the peak
against σ3 over the confined tests of that seed (:func:`jcfpm.studies.confinement.mohr_coulomb`), the
curve's misfit that of the seed-mean uniaxial curve (:func:`jcfpm.studies.calibrate.curves.misfit_details`;
its seed std from the seeds' own misfits).  A seed without a value leaves the sample without the output.
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from ...io import FINISHED, InputError, atomic_path, read_file_attrs, read_run
from ...reporting.tables import read_table, write_table
from ..calibrate.curves import misfit_details, read_curve_csv
from ..confinement import mohr_coulomb
from . import smc
from .config import TARGETS


def iteration_dir(root, t):
    return Path(root) / f"iter~{int(t)}"


def samples_path(root, t):
    return iteration_dir(root, t) / "samples.csv"


def proposal_path(root, t):
    return iteration_dir(root, t) / "proposal.json"


def outputs_path(root, t):
    return iteration_dir(root, t) / "outputs.csv"


def run_path(root, t, k, test, seed):
    return iteration_dir(root, t) / f"sample~{int(k)}" / test / f"seed~{int(seed)}.h5"


def run_paths(root, t, samples, tests, seeds):
    """Every run file of iteration ``t``'s ``samples`` (sample numbers), in order."""
    return [run_path(root, t, k, test, s) for k in samples for test in tests for s in range(1, seeds + 1)]


def units_of(s):
    """The units of the samples' and posterior's columns (jcfpm.reporting.tables.write_table)."""
    out = {"iteration": ("1", "iteration (0: the prior's Sobol points)"), "sample": ("1", "sample of its iteration"),
           "weight": ("1", "posterior weight (multiple importance sampling, normalised over all samples)"),
           "log_likelihood": ("1", "natural log of the likelihood (-inf: an output missing)"),
           "log_q_mix": ("1", "natural log of the mixture of the proposals at the sample (unit-cube density)"),
           "runs": ("1", "runs of the sample"), "wall_time_s": ("s", "wall time of the sample's runs"),
           "diverged_runs": ("1", "runs of the sample that diverged (numerical: the time step is too large at its "
                                  "parameters; they give no output)")}
    for name in s["free"]:
        out[f"z_{name}"] = ("1", f"{name} in the unit cube of the prior box (scale {s['free'][name]['scale']})")
    for name, (_, _, _, unit, label) in TARGETS.items():
        out[name] = (unit, f"{label}, mean over the seeds")
        out[f"{name}_std"] = (unit, f"{label}, sample std over the seeds")
        out[f"{name}_seeds"] = ("1", f"seeds that gave the {label}")
    return out


def write_samples(path, s, iteration, z, box):
    """``samples.csv``: the sample number, the parameters [their unit] and their cube coordinates."""
    x = box.to_params(z)
    cols = {"iteration": np.full(len(z), int(iteration)), "sample": np.arange(len(z))}
    cols.update({name: x[:, j] for j, name in enumerate(box.names)})
    cols.update({f"z_{name}": z[:, j] for j, name in enumerate(box.names)})
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    write_table(pd.DataFrame(cols), path, title=f"inference samples, iteration {iteration}", units=units_of(s))
    return Path(path)


def read_samples(path):
    """``samples.csv`` as a DataFrame."""
    return read_table(path)


def sample_values(samples, k, free):
    """The free parameters of sample ``k`` (a row of ``samples.csv``): ``{name: value}``."""
    row = samples[samples["sample"] == int(k)]
    if len(row) != 1:
        raise KeyError(f"sample {k}: not in the samples ({len(samples)} rows)")
    return {name: float(row[name].iloc[0]) for name in free}


def write_json(path, obj):
    with atomic_path(Path(path)) as tmp:
        Path(tmp).write_text(json.dumps(obj, indent=1) + "\n")
    return Path(path)


def _seed_values(s, files, curve):
    """``{target: value or NaN}`` of one seed's runs (``files``: test -> run file); with the curve target
    also ``"_curve"``: its (strain, stress) or None."""
    out = {}
    attrs = {test: read_file_attrs(f) for test, f in files.items()}
    wall = float(sum(float(a.get("wall_time_s", 0.0)) for a in attrs.values()))
    out["_diverged"] = sum(str(a.get("status", "")).startswith("diverged") for a in attrs.values())
    for name in s["targets"]:
        test, attr, needs_peak, _, _ = TARGETS[name]
        if name == "k":
            rows = [dict(sigma3=float(s["tests"][t]["confining_pressure"]), sigma1=float(a.get("peak_stress", math.nan)),
                         status=str(a.get("status", ""))) for t, a in attrs.items() if t.startswith("confined~")]
            try:
                out[name] = float(mohr_coulomb(pd.DataFrame(rows))["k"])
            except ValueError:  # fewer than two pressures passed their peak
                out[name] = math.nan
        elif name == "curve":
            a = attrs["uniaxial"]
            if str(a.get("status", "")) in FINISHED:
                h = read_run(files["uniaxial"])["history"]
                out["_curve"] = (np.asarray(h["strain"], float), np.asarray(h["stress"], float))
                out[name] = misfit_details([out["_curve"]], curve, s["targets"]["curve"]["post_peak"])["value"]
            else:
                out["_curve"], out[name] = None, math.nan
        else:
            a = attrs[test]
            status = str(a.get("status", ""))
            ok = status == "ok" if needs_peak else status in FINISHED
            v = float(a.get(attr, math.nan)) if ok else math.nan
            out[name] = v if math.isfinite(v) else math.nan
    return out, wall


def sample_outputs(s, root, t, k, curve=None):
    """One sample's outputs: ``{name: mean, name_std: sample std, name_seeds: valid seeds}`` over its
    seeds, ``runs`` and ``wall_time_s`` (module docstring); ``curve``: the lab curve (strain, stress [Pa])."""
    per_seed, wall = [], 0.0
    for seed in range(1, s["seeds"] + 1):
        vals, w = _seed_values(s, {test: run_path(root, t, k, test, seed) for test in s["tests"]}, curve)
        per_seed.append(vals)
        wall += w
    row = {"runs": len(s["tests"]) * s["seeds"], "wall_time_s": wall,
           "diverged_runs": int(sum(p["_diverged"] for p in per_seed))}
    for name in s["targets"]:
        v = np.array([p[name] for p in per_seed], float)
        n = int(np.isfinite(v).sum())
        mean = float(np.mean(v)) if n == len(v) else math.nan
        if name == "curve" and n == len(v):  # the misfit of the seed-mean curve (the seeds' own: their scatter)
            mean = misfit_details([p["_curve"] for p in per_seed], curve, s["targets"]["curve"]["post_peak"])["value"]
        row[name] = mean
        row[f"{name}_std"] = float(np.std(v[np.isfinite(v)], ddof=1)) if n >= 2 else math.nan
        row[f"{name}_seeds"] = n
    return row


def collect_iteration(s, root, t, out=None):
    """``outputs.csv`` of iteration ``t`` (one row per sample of its ``samples.csv``, :func:`sample_outputs`),
    written to ``out`` (default: :func:`outputs_path`); returns the DataFrame."""
    samples = read_samples(samples_path(root, t))
    curve = read_curve_csv(s["targets"]["curve"]["file"]) if "curve" in s["targets"] else None
    rows = [dict(iteration=int(t), sample=int(k), **sample_outputs(s, root, t, k, curve)) for k in samples["sample"]]
    df = pd.DataFrame(rows, columns=["iteration", "sample"] + [c for name in s["targets"] for c in
                                                             (name, f"{name}_std", f"{name}_seeds")]
                      + ["runs", "wall_time_s", "diverged_runs"])
    out = Path(out) if out is not None else outputs_path(root, t)
    write_table(df, out, title=f"inference outputs, iteration {t}", units=units_of(s))
    if df["diverged_runs"].sum():
        warnings.warn(f"infer iteration {t}: {int(df['diverged_runs'].sum())} runs of "
                      f"{int((df['diverged_runs'] > 0).sum())} samples diverged (the time step is too large at their "
                      "parameters): they give no output, so those samples get likelihood 0; lower params.dt_safety "
                      "or narrow the prior box", stacklevel=2)
    return read_table(out)


def read_history(s, root, iterations):
    """Samples and outputs of ``iterations`` (a list) joined: one DataFrame, one row per sample, and the
    proposals (dicts) and sample counts of those iterations."""
    frames, proposals, counts = [], [], []
    for t in iterations:
        smp = read_samples(samples_path(root, t))
        out = read_table(outputs_path(root, t))
        frames.append(smp.merge(out, on=["iteration", "sample"], how="left", validate="one_to_one"))
        proposals.append(json.loads(proposal_path(root, t).read_text()))
        counts.append(len(smp))
    return pd.concat(frames, ignore_index=True), proposals, counts


def history_arrays(s, df):
    """``(mean, std, n_valid, z)`` of the samples of a history DataFrame (:func:`.outputs.read_history`)."""
    names = list(s["targets"])
    mean = {n: df[n].to_numpy(float) for n in names}
    std = {n: df[f"{n}_std"].to_numpy(float) for n in names}
    n_valid = {n: df[f"{n}_seeds"].to_numpy(float) for n in names}
    z = df[[f"z_{n}" for n in s["free"]]].to_numpy(float)
    return mean, std, n_valid, z


def posterior_of(s, root, iterations):
    """The posterior over the samples of ``iterations`` (:func:`jcfpm.studies.infer.smc.weigh`), with the
    history DataFrame, the proposals and the counts: ``(df, proposals, counts, post)``."""
    df, proposals, counts = read_history(s, root, iterations)
    mean, std, n_valid, z = history_arrays(s, df)
    try:
        post = smc.weigh(s["targets"], s["seeds"], mean, std, n_valid, z, proposals, counts)
    except ValueError as e:
        raise InputError(f"infer (iterations {iterations[0]}-{iterations[-1]} of {root}): {e}") from None
    return df, proposals, counts, post
