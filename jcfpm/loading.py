"""The uniaxial compression protocol (thesis 4.4.2, Fig. 5.1) and its run loop.

Loaded layers: the spheres within 2.2 R of each end along the axis z
(``z - 2.2 R <= z_min`` and ``z + 2.2 R >= z_max``, extents including radii, as
Yade's ``negPosExtremeIds(distFactor=2.2)``).  Only their axial velocity is imposed:
each layer moves toward the other at ``strain_rate * L / 2`` from the first step, free
laterally and in rotation; the interior starts on the linear velocity profile
between them (Yade ``UniaxialStrainer(setSpeeds=True)``).

Stress and strain (thesis eq. 5.1-5.2), compression positive:
``sigma = (sum F_z(top layer) - sum F_z(bottom layer)) / (2 A)`` [Pa] and
``eps = 1 - h / h0`` [-].

- default: ``A`` = nominal cross-section (pi D^2/4 for a cylinder, lx ly for a box)
  [m^2], ``h`` = distance between the centroids of the two layers, ``h0`` its
  initial value [m];
- ``yade_compat``: ``A`` from Yade's ``approxSectionArea`` (minimum over 8 interior
  sections of the convex hull of 6 points per sphere cut, see
  :func:`yade_section_area`) and ``h`` = z of the first top-layer sphere minus z of the
  first bottom-layer sphere (lowest input index, Yade's ``posIds[0]``, ``negIds[0]``).
"""
from __future__ import annotations

import math
import sys
import time

import numba
import numpy as np
from scipy.spatial import ConvexHull

from . import __version__
from .scene import Scene


#: with ``threads = 0``, scenes with fewer spheres than this run on one thread
SERIAL_BELOW = 5000


def loaded_layers(pos, radius, factor=2.2):
    """Boolean masks (bottom, top) of the loaded layers (input order)."""
    zmin = float(np.min(pos[:, 2] - radius))
    zmax = float(np.max(pos[:, 2] + radius))
    bottom = pos[:, 2] - factor * radius <= zmin
    top = pos[:, 2] + factor * radius >= zmax
    return bottom, top


def approx_section_area(pos, radius, coord):
    """Yade's ``approxSectionArea(coord, axis=z)`` [m^2].

    Each sphere that the plane z = coord cuts contributes, with its full radius r
    (not the radius of the cut), the points (x ± r, y) and (x ± r/2, y ± sqrt(3) r):
    Yade's hexagon, twice too tall.  The area is that of the convex hull of all
    points.  Checked against the areas Yade reports for both reference packings.
    """
    dz = pos[:, 2] - coord
    cut = np.abs(dz) <= radius
    if np.count_nonzero(cut) < 1:
        return 0.0
    r = radius[cut]
    x, y = pos[cut, 0], pos[cut, 1]
    s3 = math.sqrt(3.0)
    pts = np.concatenate([
        np.stack([x + r, y], 1), np.stack([x - r, y], 1),
        np.stack([x + r / 2, y + s3 * r], 1), np.stack([x - r / 2, y + s3 * r], 1),
        np.stack([x + r / 2, y - s3 * r], 1), np.stack([x - r / 2, y - s3 * r], 1)])
    if len(pts) < 3:
        return 0.0
    return float(ConvexHull(pts).volume)


def yade_section_area(pos, radius, sections=10):
    """Yade's ``uniaxialTestFeatures`` area: min over the interior of ``linspace(zmin, zmax, sections)``."""
    zmin = float(np.min(pos[:, 2] - radius))
    zmax = float(np.max(pos[:, 2] + radius))
    coords = np.linspace(zmin, zmax, sections)[1:-1]
    return min(approx_section_area(pos, radius, c) for c in coords)


def nominal_area(pos, radius, attrs):
    """Nominal cross-section [m^2]: from the packing attributes, else from the extent."""
    shape = str(attrs.get("shape", "")).lower()
    if shape == "cylinder" and "diameter" in attrs:
        return math.pi * float(attrs["diameter"]) ** 2 / 4.0, "cylinder D = %.6g m (packing attribute)" % float(attrs["diameter"])
    if shape == "box" and "box_lx" in attrs:
        return float(attrs["box_lx"]) * float(attrs["box_ly"]), "box (packing attributes)"
    lo = np.min(pos[:, :2] - radius[:, None], axis=0)
    hi = np.max(pos[:, :2] + radius[:, None], axis=0)
    c = 0.5 * (lo + hi)
    d = 2.0 * float(np.max(np.hypot(pos[:, 0] - c[0], pos[:, 1] - c[1]) + radius))
    return math.pi * d * d / 4.0, "cylinder D = %.6g m (estimated from the sphere extent)" % d


class ProgressPrinter:
    """Prints a progress line to a terminal every ``every_s`` seconds; silent elsewhere."""

    def __init__(self, stream=None, every_s=2.0, force=False):
        self.stream = stream or sys.stderr
        self.every_s = every_s
        self.enabled = force or (hasattr(self.stream, "isatty") and self.stream.isatty())
        self._last = 0.0

    def __call__(self, step, strain, stress, peak, rate, final=False):
        if not self.enabled:
            return
        now = time.time()
        if final or now - self._last >= self.every_s:
            self._last = now
            self.stream.write(f"\rstep {step:8d}  strain {strain:.5f}  stress {stress / 1e6:7.3f} MPa"
                              f"  peak {peak / 1e6:7.3f} MPa  {rate:9.0f} steps/s ")
            if final:
                self.stream.write("\n")
            self.stream.flush()


def run_uniaxial(positions, radii, params, attrs=None, progress=None):
    """Run one uniaxial compression test.

    positions (n,3) [m], radii (n,) [m] (input order), params: a dict from
    :func:`jcfpm.params.validate_params`, attrs: packing attributes (shape, size).
    Returns a dict with ``attrs`` (summary and parameters), ``history`` (1-D arrays)
    and ``final`` (sphere and bond state, input order).
    """
    attrs = attrs or {}
    threads = params["threads"]
    if threads == 0:  # all cores, except on scenes too small to pay for parallel launches
        threads = numba.config.NUMBA_NUM_THREADS if len(radii) >= SERIAL_BELOW else 1
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    t_setup = time.time()

    bottom, top = loaded_layers(positions, radii)
    if not bottom.any() or not top.any():
        raise ValueError("no loaded layer found at one end of the specimen")
    compat = bool(params["yade_compat"])
    if compat:
        area = yade_section_area(positions, radii)
        area_note = "Yade approxSectionArea"
        ref_bottom = int(np.flatnonzero(bottom)[0])
        ref_top = int(np.flatnonzero(top)[0])
    else:
        area, area_note = nominal_area(positions, radii, attrs)

    sc = Scene(positions, radii, params)
    inv = np.empty(sc.n, dtype=np.int64)
    inv[sc.order] = np.arange(sc.n)
    bot_s = np.flatnonzero(bottom[sc.order])
    top_s = np.flatnonzero(top[sc.order])

    def gauge():
        if compat:
            return sc.pos[inv[ref_top], 2] - sc.pos[inv[ref_bottom], 2]
        return sc.pos[top_s, 2].mean() - sc.pos[bot_s, 2].mean()

    h0 = float(gauge())
    z_ref = float(sc.pos[inv[ref_bottom], 2]) if compat else float(sc.pos[bot_s, 2].mean())
    v_half = params["strain_rate"] * h0 / 2.0
    # linear profile from +v_half at the bottom reference to -v_half at the top one
    sc.vel[:, 2] = v_half - 2.0 * v_half * (sc.pos[:, 2] - z_ref) / h0
    sc.vel[bot_s, 2] = v_half
    sc.vel[top_s, 2] = -v_half
    sc.fixed_z[bot_s] = 1
    sc.fixed_z[top_s] = 1

    sc.prepare(params["verlet_margin"] * float(sc.radius.min()))
    dt = sc.dt
    setup_s = time.time() - t_setup

    t0 = time.time()
    sc.warm_up()
    jit_s = time.time() - t0

    hist = {k: [] for k in ("step", "time", "strain", "stress", "broken_tensile", "broken_shear",
                            "kinetic_energy", "n_interactions")}
    rec = params["record_every"]
    step, next_rec = 0, rec
    status = "ok"
    peak = 0.0
    t_run = time.time()
    while True:
        sc.advance(next_rec - step)
        step = sc.step
        next_rec += rec
        sig = (sc.f[top_s, 2].sum() - sc.f[bot_s, 2].sum()) / (2.0 * area)
        eps = 1.0 - gauge() / h0
        ke = sc.kinetic_energy()
        bt, bs = sc.broken_counts()
        for k, v in (("step", step), ("time", step * dt), ("strain", eps), ("stress", sig),
                     ("broken_tensile", bt), ("broken_shear", bs), ("kinetic_energy", ke),
                     ("n_interactions", int(np.count_nonzero(sc.state[: sc.n_act])))):
            hist[k].append(v)
        if not (math.isfinite(sig) and math.isfinite(ke)):
            status = f"diverged: non-finite stress or kinetic energy at step {step}"
            break
        peak = max(peak, sig)
        if progress is not None:
            progress(step, eps, sig, peak, step / max(time.time() - t_run, 1e-9))
        if len(hist["stress"]) > 20 and peak > 0 and sig < params["stop_fraction"] * peak:
            status = "ok"
            break
        if eps >= params["max_strain"]:
            status = "max_strain"
            break
        if step >= params["max_steps"]:
            status = "max_steps"
            break
    wall = time.time() - t_run
    if progress is not None:
        progress(step, hist["strain"][-1], hist["stress"][-1], peak, step / max(wall, 1e-9), final=True)

    from .analysis import curve_summary
    summ = curve_summary(hist["strain"], hist["stress"])
    bt, bs = sc.broken_counts()
    out_attrs = dict(
        ucs=summ["ucs"], strain_at_peak=summ["strain_at_peak"], young_modulus=summ["young_modulus"],
        n_particles=sc.n, n_bonds_initial=sc.n_bonds, coordination=sc.coordination(),
        steps=step, dt=dt, wall_time_s=wall, setup_time_s=setup_s, jit_load_time_s=jit_s,
        particle_steps_per_s=sc.n * step / max(wall, 1e-12), status=status,
        broken_tensile=bt, broken_shear=bs, stress_area=area, stress_area_method=area_note,
        gauge_length=h0, layer_speed=v_half, n_bottom_layer=len(bot_s), n_top_layer=len(top_s),
        neighbour_rebuilds=sc.n_rebuild, threads=numba.get_num_threads(), jcfpm_version=__version__,
    )
    # final state in input order
    a_in = sc.order[sc.ia[: sc.n_bonds]]
    b_in = sc.order[sc.ib[: sc.n_bonds]]
    final = dict(
        positions=sc.pos[inv], velocities=sc.vel[inv], radii=sc.radius[inv],
        bond_ids=np.stack([np.minimum(a_in, b_in), np.maximum(a_in, b_in)], 1),
        bond_broken=(sc.broken_mode != 0).astype(np.int8), bond_mode=sc.broken_mode.copy(),
        bond_break_step=sc.broken_step.copy(),
        bond_break_strain=_strain_at_steps(sc.broken_step, hist),
        bottom_layer=np.flatnonzero(bottom), top_layer=np.flatnonzero(top),
    )
    history = {k: np.asarray(v) for k, v in hist.items()}
    return dict(attrs=out_attrs, params=dict(params), history=history, final=final)


def _strain_at_steps(steps, hist):
    """Strain [-] at the given step numbers, interpolated on the history (NaN for -1)."""
    out = np.full(len(steps), np.nan)
    ok = steps >= 0
    if ok.any() and len(hist["step"]):
        out[ok] = np.interp(steps[ok], np.asarray(hist["step"], float), np.asarray(hist["strain"], float))
    return out
