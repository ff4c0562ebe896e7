"""The calibration itself: :class:`Calibration` (the search) and its entry points :func:`calibrate`
(packing files in, a folder of results out) and :func:`run_case` (one workflow case).

The thesis tuned cohesion c, tensile strength t and Young's modulus E by hand until the
1.25 mm model met the laboratory test (UCS 13.72 MPa at strain 0.00197, Table 5.1), and
then re-tuned the 1.0 mm model to follow the 1.25 mm curve (Fig. 5.8).  Here that is a
search over few, cheap runs:

1. **baseline**: the start parameters, one run per packing (seed); targets are met on the
   seed mean, so the answer does not chase one packing's noise.  The same packings are
   used for every evaluation (common random numbers), which makes the objective a
   deterministic function of the parameters.
2. **scaling** (what the physics gives for free): the JCFPM bond strengths are stresses
   times the bond area, so at fixed E the peak stress scales with the strengths,
   ``UCS ~ s`` (c and t move together by one factor ``s``, keeping their ratio); the
   elastic slope scales with E (``slope ~ e``), and the strain at the peak with
   ``UCS / E`` (``eps ~ s / e``).  With as many targets as factors these laws are
   solved for the step: ``s <- s UCS_target / UCS``, ``e <- e s_step eps / eps_target``
   (or ``e <- e slope_target / slope``).
3. **secant steps**: ``scipy.optimize.root`` (Broyden's method) continues from the scaling
   step, starting from the scaling laws' Jacobian and correcting it with every measured
   step (``secant_steps`` at most).
   A free gamma enters the same way, with the sensitivities measured by the gamma study
   (``d ln UCS / d gamma = 3.0``, strain at peak 0.83, slope 3.0).
4. **search**: if the targets are still not met (or cannot be solved for: more targets than
   free factors, or fewer), a bounded Nelder-Mead simplex (scipy.optimize.minimize)
   over the log factors (and gamma), minimising the sum of squared relative errors over
   their tolerances.

Every phase stops as soon as every target is within its tolerance, or after
``max_evaluations`` evaluations (the best one is kept and marked not converged).

A lab curve (``curve``) is a target of its own: its misfit (:mod:`.curves`: the RMS stress
difference between the seed-mean model curve and the lab curve on a uniform strain grid to the lab
peak, or past it with ``curve_post_peak``, over the lab peak) must be within ``tolerance["curve"]``
(default 0.05) besides the point targets it sets (``curve_keys``), and ``(misfit / tolerance)^2``
joins the search's objective.  The scaling and secant steps solve for the point targets (when they
are fewer than the variables, for the curve's own peak, slope and strain at peak too, in that order,
to steer only) and stop once those are met; the misfit is then left to the Nelder-Mead search, which
trades it against the point targets' errors.

Free parameters are ``cohesion``, ``tensile_strength`` [Pa] (tied into one strength factor
by default), ``young`` [Pa] and optionally ``gamma`` [-].  Targets: ``ucs`` [Pa],
``strain_at_peak`` [-], ``young_modulus`` [Pa] (the initial, secant 10-50 % slope), or a
whole curve (strain, stress [Pa]) whose peak and slope give the point targets and whose
misfit is a target too; and from the direct tension test (``scene: tension``) ``uts`` [Pa].

Targets from several scenes: with a ``uts`` target every evaluation runs both the uniaxial
compression and the direct tension test on each packing (:data:`TARGET_SCENE`), and the two
strengths move separately (a tied factor scales UCS and UTS together, so it could not meet
both): UTS ~ t, UCS mostly ~ t with a share of c (:attr:`Calibration.PHYSICS`).

Every evaluation is cached (``cache``, one JSON line per evaluation): a killed calibration
re-run with the same inputs replays the finished evaluations instead of recomputing them.
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from pathlib import Path

import numpy as np

from ... import io
from ...io import FINISHED as OK
from ...io import InputError, fingerprint
from ...params import validate_params
from ...scenes import run_test
from ...specimen import check_packing
from ...scenes.analysis import curve_summary
from .config import (DEFAULT_TOLERANCE, STRENGTHS, TARGET_KEYS, check_budget, check_free, check_start, check_targets,
                     curve_targets, read_curve_csv)
from .curves import misfit_details, misfit_grid
from .report import write_outputs


class _Done(Exception):
    """Raised inside the objective once every target is met (stops the simplex)."""


class Calibration:
    """Calibrate ``free`` parameters so that the seed-mean response meets ``targets``.

    packings : list of ``(positions (n,3) [m], radii (n,) [m], attrs[, clump_id (n,)])``, one per seed (clump_id:
        :func:`jcfpm.io.read_clumps` of a clump packing; left out or None for spheres)
    base : parameter dict (start values of the free parameters included)
    free : ``{name: (lo, hi)}`` (see :data:`FREE_DEFAULTS`)
    targets : ``{ucs, strain_at_peak, young_modulus}`` and/or ``curve = (strain, stress)``
    tie_strengths : move cohesion and tensile strength by one factor (keeps their ratio)
    cache : JSON-lines file of finished evaluations (replayed on a re-run), or None
    curve_keys : the point targets the curve sets (its peak, strain at peak, slope)
    curve_post_peak : the misfit's grid runs past the lab peak to where its stress has fallen to this
        fraction of the peak (None: to the peak); see :mod:`.curves`
    """

    def __init__(self, packings, base, free, targets, tolerance=None, max_evaluations=12, secant_steps=4,
                 tie_strengths=True, cache=None, log=print, curve_keys=("ucs", "strain_at_peak"), curve_post_peak=None):
        # (positions, radii, attrs[, clump ids]): a packing of spheres may leave its clump ids out
        self.packings = [tuple(p) + (None,) * (4 - len(p)) for p in packings]
        self.base = validate_params(base)
        self.free = check_free(free)
        targets, tol = check_targets(targets, tolerance)
        self.curve = targets.get("curve")
        self.curve_post_peak = None if curve_post_peak is None else float(curve_post_peak)
        if self.curve is not None:
            check_post_peak(self.curve, self.curve_post_peak, self.base)  # refused before any run
        elif self.curve_post_peak is not None:
            raise InputError("curve_post_peak: needs a target curve (--curve)")
        self.targets = curve_targets(self.curve, targets, curve_keys) if self.curve is not None else targets
        self.tol = {k: v for k, v in tol.items() if k in self.targets or (k == "curve" and self.curve is not None)}
        check_budget(max_evaluations, secant_steps)
        check_start(self.base, self.free)
        self.max_evaluations = max_evaluations
        self.secant_steps = secant_steps
        # optimisation variables: groups of parameters moved by one log factor, or gamma itself
        strengths = [k for k in STRENGTHS if k in self.free]
        self.groups = []
        self.scenes = ["uniaxial"] + (["tension"] if "uts" in self.targets else [])
        if strengths and tie_strengths and "uts" not in self.targets:  # a UTS target needs t apart from c
            self.groups.append(("strength", strengths))
        else:
            self.groups += [(k, [k]) for k in strengths]
        if "young" in self.free:
            self.groups.append(("young", ["young"]))
        if "gamma" in self.free:
            self.groups.append(("gamma", ["gamma"]))
        # what the scaling and secant steps solve for: the point targets and, when a curve leaves fewer of them
        # than variables, its own peak, strain at peak and slope (only to steer; met is decided by the targets)
        self.steer = dict(self.targets)
        if self.curve is not None:
            cs = curve_summary(self.curve[0], self.curve[1])
            for k in ("ucs", "young_modulus", "strain_at_peak"):  # the slope before the (rougher) strain at peak
                if len(self.steer) < len(self.groups) and k not in self.steer and math.isfinite(cs[k]):
                    self.steer[k] = float(cs[k])
        self.steer_tol = {k: tol.get(k, DEFAULT_TOLERANCE[k]) for k in self.steer}
        self.cache = Path(cache) if cache else None
        self._cached = self._read_cache()
        self.log = log
        self.evaluations = []
        self.t0 = None

    # -- parameters <-> variables
    def params_of(self, x):
        """Full parameter dict for variables ``x`` (log factors on the base values; gamma absolute)."""
        p = dict(self.base)
        for (g, names), xi in zip(self.groups, x):
            for k in names:
                lo, hi = self.free[k]
                v = float(xi) if g == "gamma" else self.base[k] * math.exp(float(xi))
                p[k] = min(max(v, lo), hi)
        return p

    def bounds(self):
        out = []
        for g, names in self.groups:
            if g == "gamma":
                out.append(self.free["gamma"])
            else:
                out.append((max(math.log(self.free[k][0] / self.base[k]) for k in names),
                            min(math.log(self.free[k][1] / self.base[k]) for k in names)))
        return out

    def x_of(self, params):
        return [params["gamma"] if g == "gamma" else math.log(params[names[0]] / self.base[names[0]])
                for g, names in self.groups]

    # -- one evaluation: every seed at one parameter set
    def evaluate(self, params, phase):
        key = _eval_key(self.packings, params, self.scenes)
        rows = self._cached.get(key)
        replay = rows is not None
        if rows is None:
            rows = []
            for i, (pos, rad, attrs, clumps) in enumerate(self.packings):
                res = run_test(pos, rad, dict(params, scene="uniaxial"), attrs, clump_id=clumps)
                a, h = res["attrs"], res["history"]
                self.log(f"  evaluation {len(self.evaluations) + 1}, seed {i + 1}/{len(self.packings)}: "
                         f"{a['status']}, UCS {a['ucs'] / 1e6:.3f} MPa at strain {a['strain_at_peak']:.5f} "
                         f"({a['wall_time_s']:.0f} s)")
                rows.append(dict(seed=i + 1, status=a["status"], ucs=a["ucs"], strain_at_peak=a["strain_at_peak"],
                                 young_modulus=a["young_modulus"], wall_time_s=a["wall_time_s"], steps=int(a["steps"]),
                                 strain=h["strain"].tolist(), stress=h["stress"].tolist()))
                if "tension" in self.scenes:  # the same packing in direct tension
                    t = run_test(pos, rad, dict(params, scene="tension"), attrs, clump_id=clumps)["attrs"]
                    self.log(f"  evaluation {len(self.evaluations) + 1}, seed {i + 1}/{len(self.packings)}, tension: "
                             f"{t['status']}, UTS {t['uts'] / 1e6:.3f} MPa ({t['wall_time_s']:.0f} s)")
                    rows[-1].update(uts=t["uts"], uts_status=t["status"], uts_strain_at_peak=t["strain_at_peak"],
                                    uts_wall_time_s=t["wall_time_s"])
                    rows[-1]["wall_time_s"] += t["wall_time_s"]
            self._append_cache(key, params, rows)
        ev = self._summarise(params, rows, phase, replay)
        self.evaluations.append(ev)
        self.log(f"evaluation {len(self.evaluations)} ({phase}{', cached' if replay else ''}): "
                 + ", ".join(f"{k} {_short(k, params[k])}" for k in self.free) + " -> "
                 + ", ".join(f"{k} {_short(k, ev['mean'][k])} ({ev['error_pct'][k]:+.2f} %)" for k in self.targets)
                 + (f"{', ' if self.targets else ''}curve misfit {ev.get('curve_misfit', float('nan')):.4f} "
                    f"(tolerance {self.tol['curve']:g})" if self.curve is not None else "")
                 + f" [{ev['wall_time_s']:.0f} s]")
        return ev

    def _summarise(self, params, rows, phase, replay):
        ok = [r for r in rows if r["status"] in OK and r.get("uts_status", "ok") in OK]
        mean = {k: float(np.mean([r.get(k, np.nan) for r in ok])) if ok else float("nan") for k in TARGET_KEYS}
        std = {k: float(np.std([r.get(k, np.nan) for r in ok], ddof=1)) if len(ok) > 1 else 0.0 for k in TARGET_KEYS}
        err = {k: 100.0 * (mean[k] - t) / t for k, t in self.targets.items()}
        ev = dict(phase=phase, parameters={k: params[k] for k in self.free}, mean=mean, std=std, error_pct=err,
                  runs=rows, n_failed=len(rows) - len(ok), replayed=replay, scenes=list(self.scenes),
                  wall_time_s=float(sum(r["wall_time_s"] for r in rows)))
        ev["met"] = bool(ok) and len(ok) == len(rows) and all(
            abs(err[k]) <= 100.0 * self.tol[k] for k in self.targets)
        ev["objective"] = (sum((err[k] / (100.0 * self.tol[k])) ** 2 for k in self.targets)
                           if all(math.isfinite(err[k]) for k in self.targets) else 1e12)
        if self.curve is not None:  # the curve is a target of its own: misfit <= tolerance, in the objective too
            m = misfit_details([(np.asarray(r["strain"]), np.asarray(r["stress"])) for r in ok], self.curve,
                               self.curve_post_peak)["value"] if ok else float("nan")
            ev["curve_misfit"] = m
            ev["met"] = ev["met"] and m <= self.tol["curve"]
            ev["objective"] = ev["objective"] + (m / self.tol["curve"]) ** 2 if math.isfinite(m) else 1e12
        return ev

    def _steered(self, ev):
        """The scaling and secant steps' targets (:attr:`steer`) are met, every run finished."""
        return ev["n_failed"] == 0 and all(ev["mean"][k] > 0 and abs(ev["mean"][k] / v - 1) <= self.steer_tol[k]
                                           for k, v in self.steer.items())

    # -- the three phases
    def run(self):
        self.t0 = time.time()
        best = self.evaluate(self.base, "baseline")
        if not best["met"] and self._square():
            best = self._secant(best)
        if not best["met"] and len(self.evaluations) < self.max_evaluations:
            best = self._search(self.params_of(self.x_of({**self.base, **best["parameters"]})), best)
        return self._result(best)

    #: d log(measured) / d log(factor) of the scaling laws: UCS ~ s, strain at peak ~ s / e, slope ~ e;
    #: for gamma d log(measured) / d gamma, measured by the gamma study (Fig. 5.9, 1.25 mm, gamma 1.2-1.5:
    #: UCS 5.39 -> 13.31 MPa, strain at peak 0.00152 -> 0.00195, slope 4.9 -> 12.0 GPa)
    PHYSICS = {"ucs": {"strength": 1.0, "cohesion": 1.0, "tensile_strength": 1.0, "gamma": 3.0},
               "strain_at_peak": {"strength": 1.0, "cohesion": 1.0, "tensile_strength": 1.0, "young": -1.0,
                                  "gamma": 0.83},
               "young_modulus": {"young": 1.0, "gamma": 3.0},
               "uts": {"strength": 1.0, "tensile_strength": 1.0, "gamma": 2.0}}
    #: untied strengths (a UTS target): d log UCS / d log c and / d log t; their sum is 1 (UCS ~ s).  The
    #: 1.25 mm calibration's alternatives (c 7.4 against 10.4 MPa, t 3.90 against 3.66 MPa at the same UCS)
    #: give about 0.15 for c; the quick-profile Morris screening: UTS ~ t, not c; d log UTS / d gamma ~ 2
    UNTIED_UCS = {"cohesion": 0.15, "tensile_strength": 0.85}

    def _square(self):
        """The scaling laws can be solved: one target per variable and an invertible Jacobian."""
        keys = [k for k in TARGET_KEYS if k in self.steer]
        names = [g for g, _ in self.groups]
        if len(keys) != len(names):
            return False
        def slope(k, g):
            if g in STRENGTHS and k in ("ucs", "strain_at_peak") and "strength" not in names:
                return self.UNTIED_UCS[g] if all(s in names for s in STRENGTHS) else 1.0
            return self.PHYSICS[k].get(g, 0.0)

        self._jac = np.array([[slope(k, g) for g in names] for k in keys])
        return abs(np.linalg.det(self._jac)) > 1e-9

    def _secant(self, best):
        """Scaling step, then secant (Broyden) steps: scipy.optimize.root in variables ``v = J u``
        in which the scaling laws read ``log(measured / target) = v - v*`` (Jacobian -I, so that
        the first step is exactly the physical scaling step)."""
        keys = [k for k in TARGET_KEYS if k in self.steer]
        jac_inv = np.linalg.inv(self._jac)
        box = self.bounds()
        state = {"best": best}
        n0 = len(self.evaluations)

        def residual(v):
            u = np.clip(jac_inv @ v, [b[0] for b in box], [b[1] for b in box])
            ev = self._lookup_or_run(self.params_of(u), "scaling" if len(self.evaluations) == n0 else "secant")
            if ev["objective"] < state["best"]["objective"]:
                state["best"] = ev
            if ev["met"] or len(self.evaluations) >= self.max_evaluations \
                    or len(self.evaluations) - n0 > self.secant_steps or (self.curve is not None and self._steered(ev)):
                raise _Done  # with a curve: its misfit is left to the search once the point targets are met
            return np.array([math.log(self.steer[k] / ev["mean"][k]) if ev["mean"][k] > 0 else 0.0
                             for k in keys])

        from scipy.optimize import root  # imported here: the study registry loads this module at every start

        v0 = self._jac @ np.asarray(self.x_of({**self.base, **best["parameters"]}))
        try:
            root(residual, v0, method="broyden1", options={"line_search": None, "jac_options": {"alpha": 1.0},
                                                           "maxiter": self.secant_steps + 2})
        except _Done:
            pass
        return state["best"]

    def _lookup_or_run(self, p, phase):
        for ev in self.evaluations:  # a search revisits points (to round-off): no second run
            if all(math.isclose(ev["parameters"][k], p[k], rel_tol=1e-9) for k in self.free):
                return ev
        return self.evaluate(p, phase)

    def _search(self, params, best):
        box = self.bounds()
        x0 = np.clip(self.x_of(params), [b[0] for b in box], [b[1] for b in box])
        # initial simplex: 3 % steps (the scaling step has landed close), 0.03 in gamma
        simplex = [x0]
        for i in range(len(x0)):
            xi = x0.copy()
            xi[i] += 0.03 if xi[i] + 0.03 <= box[i][1] else -0.03
            simplex.append(xi)
        state = {"best": best}

        def f(x):
            if len(self.evaluations) >= self.max_evaluations:
                raise _Done
            ev = self._lookup_or_run(self.params_of(x), "search")
            if ev["objective"] < state["best"]["objective"]:
                state["best"] = ev
            if ev["met"]:
                raise _Done
            return ev["objective"]

        from scipy.optimize import minimize

        try:
            minimize(f, x0, method="Nelder-Mead", bounds=box,
                     options={"initial_simplex": np.array(simplex), "xatol": 1e-3, "fatol": 1e-3,
                              "maxfev": self.max_evaluations})
        except _Done:
            pass
        return state["best"]

    def _result(self, best):
        params = dict(self.base)
        params.update(best["parameters"])
        ok = [r for r in best["runs"] if r["status"] in OK]
        out = dict(
            converged=best["met"], targets=self.targets, tolerance=self.tol, free={k: list(v) for k, v in self.free.items()},
            groups=[g for g, _ in self.groups],
            start={k: self.base[k] for k in self.free}, parameters=best["parameters"], all_parameters=params,
            ucs_mean=best["mean"]["ucs"], ucs_std=best["std"]["ucs"],
            strain_at_peak_mean=best["mean"]["strain_at_peak"], strain_at_peak_std=best["std"]["strain_at_peak"],
            young_modulus_mean=best["mean"]["young_modulus"], young_modulus_std=best["std"]["young_modulus"],
            uts_mean=best["mean"]["uts"], uts_std=best["std"]["uts"], scenes=list(self.scenes),
            error_pct=best["error_pct"], seeds=len(self.packings),
            per_seed=[{k: r[k] for k in ("seed", "status", "ucs", "strain_at_peak", "young_modulus", "uts") if k in r}
                      for r in ok],
            evaluations=len(self.evaluations),
            runs=len(self.scenes) * sum(len(e["runs"]) for e in self.evaluations),
            runs_computed=len(self.scenes) * sum(len(e["runs"]) for e in self.evaluations if not e["replayed"]),
            wall_time_s=float(sum(e["wall_time_s"] for e in self.evaluations)),
            elapsed_s=time.time() - self.t0,
            history=[{k: e[k] for k in ("phase", "parameters", "mean", "error_pct", "objective", "met", "replayed",
                                        "wall_time_s", "curve_misfit") if k in e} for e in self.evaluations],
        )
        if self.curve is not None:
            out["curve_misfit"] = best["curve_misfit"]
            d = misfit_details(_ok_curves(best), self.curve, self.curve_post_peak) if ok else {}
            out["curve"] = dict(
                misfit=best["curve_misfit"], tolerance=self.tol["curve"], met=bool(best["curve_misfit"] <= self.tol["curve"]),
                grid_start=0.0, grid_end=d.get("grid_end", misfit_grid(self.curve, self.curve_post_peak)["end"]),
                grid_points=d.get("grid_points"), post_peak=self.curve_post_peak, rms_pa=d.get("rms_pa"),
                lab_peak_stress=float(np.max(self.curve[1])),
                lab_peak_strain=float(self.curve[0][int(np.argmax(self.curve[1]))]),
                short_seeds=d.get("short_seeds"), point_targets=[k for k in self.targets],
                steered_by=[k for k in self.steer if k not in self.targets],
                formula="sqrt(mean_i (mean_s sigma_s(eps_i) - sigma_lab(eps_i))^2) / sigma_lab_peak on eps_i = "
                        "i eps_end / (N - 1); sigma_s = 0 beyond the end of seed s's run")
        first = [r for r in self.evaluations[0]["runs"] if r["status"] in OK]
        if first:  # the start parameters' mean curve (Fig. 5.8: before recalibration)
            from ...reporting.figures import mean_curve

            g, m, _, _ = mean_curve([(np.asarray(r["strain"]), np.asarray(r["stress"])) for r in first])
            out["baseline_curve"] = {"strain": g.tolist(), "stress": m.tolist()}
        out["curves"] = [(np.asarray(r["strain"]), np.asarray(r["stress"])) for r in ok]
        return out

    # -- evaluation cache
    def _read_cache(self):
        out = {}
        if self.cache and self.cache.exists():
            for line in self.cache.read_text().splitlines():
                try:
                    d = json.loads(line)
                except json.JSONDecodeError:  # a line cut short by a kill: ignore it
                    continue
                out[d["key"]] = d["runs"]
        return out

    def _append_cache(self, key, params, rows):
        if self.cache is None:
            return
        self.cache.parent.mkdir(parents=True, exist_ok=True)
        with open(self.cache, "a") as f:
            f.write(json.dumps({"key": key, "parameters": {k: params[k] for k in self.free}, "runs": rows}) + "\n")
        self._cached[key] = rows


def check_post_peak(curve, post_peak, params):
    """A post-peak fraction the lab curve reaches and the runs do not stop before (``stop_fraction``)."""
    misfit_grid(curve, post_peak)
    if post_peak is not None and float(post_peak) <= params["stop_fraction"]:
        raise InputError(f"curve_post_peak = {float(post_peak):g}: at or below the runs' stop_fraction "
                         f"{params['stop_fraction']:g}, so the model's curves end before they fall that far; "
                         f"give a larger fraction or --param stop_fraction=<{float(post_peak):g}")


def _ok_curves(ev):
    return [(np.asarray(r["strain"]), np.asarray(r["stress"])) for r in ev["runs"] if r["status"] in OK]


def _eval_key(packings, params, scenes=("uniaxial",)):
    """Cache key of one evaluation: the run fingerprints (packing and parameters) of its seeds, and of
    their tension runs when the evaluation has them."""
    text = "".join(fingerprint(p[0], p[1], params, p[3]) for p in packings)
    for sc in scenes[1:]:
        text += "".join(fingerprint(p[0], p[1], dict(params, scene=sc), p[3]) for p in packings)
    return hashlib.sha256(text.encode()).hexdigest()


def _short(k, v):
    if k in ("ucs", "young_modulus", "young", "cohesion", "tensile_strength"):
        return f"{v / (1e9 if k in ('young', 'young_modulus') else 1e6):.4g} {'GPa' if k in ('young', 'young_modulus') else 'MPa'}"
    return f"{v:.5g}"


def calibrate(packing_files, params, free, targets, out_dir, tolerance=None, max_evaluations=12, secant_steps=4,
              tie_strengths=True, target_curve=None, curve_keys=("ucs", "strain_at_peak"), log=print,
              curve_post_peak=None, curve_sign=1):
    """Calibrate on packing files (one per seed) and write the results to ``out_dir``.

    ``target_curve``: a lab curve, a CSV file with the units in its header (:func:`read_curve_csv`;
    ``curve_sign = -1`` flips one given with compression negative) or ``(strain [-], stress [Pa])``;
    it sets the point targets ``curve_keys`` and is a target of its own (its misfit, on the pre-peak
    part or with ``curve_post_peak = f`` to where the lab stress has fallen to ``f`` of its peak,
    within ``tolerance["curve"]``).

    Writes ``summary.json`` (parameters, means [Pa], errors [%], runs, wall time, every
    evaluation, the curve's misfit), ``report.md``, ``params.yaml`` (a config fragment with the
    calibrated values), ``curves.csv`` (mean curve of the calibrated model: strain [-], stress [Pa]) and
    ``calibration.png``/``.pdf`` (the calibrated curves against the target).  Returns the summary.
    """
    out_dir = Path(out_dir)
    if not packing_files:
        raise InputError("--packing: give at least one packing (one per seed)")
    targets = dict(targets or {})
    curve_file = None
    if target_curve is not None:
        curve_file = None if isinstance(target_curve, tuple) else str(target_curve)
        targets["curve"] = read_curve_csv(target_curve, curve_sign) if curve_file else target_curve
    elif curve_post_peak is not None:
        raise InputError("--curve-post-peak: needs a target curve (--curve CSV)")
    check_targets(targets, tolerance)  # bad input is reported before any packing is read or run
    if "curve" in targets:
        curve_targets(targets["curve"], {}, curve_keys)  # names a bad --curve-targets key
        check_post_peak(targets["curve"], curve_post_peak, validate_params(params))  # names a bad --curve-post-peak
    check_start(validate_params(params), check_free(free))
    check_budget(max_evaluations, secant_steps)
    packings = []
    for path in packing_files:
        pos, rad, attrs = io.read_packing(path)
        clumps = io.read_clumps(path)  # a clump packing: its members may overlap each other
        if clumps is not None and "clump_discretization" not in attrs:
            raise InputError(f"packing {path}: clumps, but no clump_discretization (the grid of their mass "
                             "properties; a Yade text file has none): give calibrate a jcfpm HDF5 clump packing, "
                             "which records it (jcfpm pack --clump)")
        check_packing(pos, rad, attrs, path, clumps)
        packings.append((pos, rad, attrs, clumps))
    out_dir.mkdir(parents=True, exist_ok=True)
    cal = Calibration(packings, params, free, targets, tolerance, max_evaluations, secant_steps, tie_strengths,
                      cache=out_dir / "evaluations.jsonl", log=log, curve_keys=curve_keys,
                      curve_post_peak=curve_post_peak)
    res = cal.run()
    if "curve" in res:
        res["curve"].update(file=curve_file, sign=int(curve_sign))
    res["packings"] = [str(p) for p in packing_files]
    a = packings[0][2]
    res["packing"] = {"method": str(a.get("generator", "")), "radius": float(a.get("radius", np.median(packings[0][1]))),
                      "fuzz": float(a.get("fuzz", 0.0)), "n_particles": [int(len(p[1])) for p in packings]}
    write_outputs(out_dir, res, cal.curve)
    return res


def run_case(spec, packing_files, out_dir, threads=1, start_summary=None, target_curve=None, log=print):
    """One workflow case: start from ``start_summary``'s parameters (a case it depends on) and
    calibrate to ``target_curve`` (CSV) or the spec's targets; outputs as :func:`calibrate`."""
    params = dict(spec["params"], threads=threads)
    if start_summary:
        params.update(json.loads(Path(start_summary).read_text())["parameters"])
    return calibrate(packing_files, params, spec["free"], spec["targets"], out_dir, tolerance=spec["tolerance"],
                     max_evaluations=spec["max_evaluations"], target_curve=target_curve, log=log,
                     curve_post_peak=spec.get("curve_post_peak"))
