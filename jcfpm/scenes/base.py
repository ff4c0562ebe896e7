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


HISTORY_KEYS = ("step", "time", "strain", "stress", "broken_tensile", "broken_shear", "kinetic_energy",
                "work", "elastic_energy", "n_interactions")

#: a sphere this many specimen sizes from the specimen's centre means the run has blown up
ESCAPE_FACTOR = 2.0


def set_threads(threads, n):
    """Use ``threads`` numba threads (0: all cores, or one below :data:`SERIAL_BELOW` spheres)."""
    if threads == 0:  # all cores, except on scenes too small to pay for parallel launches
        threads = numba.config.NUMBA_NUM_THREADS if n >= SERIAL_BELOW else 1
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


class UniaxialTest:
    """One uniaxial compression test: set-up, run loop, checkpoint state and result.

    positions (n,3) [m], radii (n,) [m] (input order), params: a dict from
    :func:`jcfpm.params.validate_params`, attrs: packing attributes (shape, size).
    """

    def __init__(self, positions, radii, params, attrs=None):
        self.params = dict(params)
        self.attrs = dict(attrs or {})
        set_threads(params["threads"], len(radii))
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        radii = np.ascontiguousarray(radii, dtype=np.float64)
        self.pos0 = positions.copy()  # initial positions (n, 3) [m], input order
        t_setup = time.time()
        bottom, top = loaded_layers(positions, radii)
        if not bottom.any() or not top.any():
            raise ValueError("no loaded layer found at one end of the specimen")
        self.compat = bool(params["yade_compat"])
        if self.compat:
            self.area = yade_section_area(positions, radii)
            self.area_note = "Yade approxSectionArea"
        else:
            self.area, self.area_note = nominal_area(positions, radii, self.attrs)
        sc = self.sc = Scene(positions, radii, params)
        self.inv = np.empty(sc.n, dtype=np.int64)
        self.inv[sc.order] = np.arange(sc.n)
        self.bottom_in, self.top_in = np.flatnonzero(bottom), np.flatnonzero(top)  # input order
        self.bot_s = np.flatnonzero(bottom[sc.order])
        self.top_s = np.flatnonzero(top[sc.order])
        # Yade's gauge: the first sphere (lowest input index) of each layer
        self.ref_bottom = int(self.inv[self.bottom_in[0]])
        self.ref_top = int(self.inv[self.top_in[0]])
        self.h0 = float(self.gauge())
        z_ref = float(sc.pos[self.ref_bottom, 2]) if self.compat else float(sc.pos[self.bot_s, 2].mean())
        self.v_half = params["strain_rate"] * self.h0 / 2.0
        # linear profile from +v_half at the bottom reference to -v_half at the top one
        sc.vel[:, 2] = self.v_half - 2.0 * self.v_half * (sc.pos[:, 2] - z_ref) / self.h0
        sc.vel[self.bot_s, 2] = self.v_half
        sc.vel[self.top_s, 2] = -self.v_half
        sc.fixed_z[self.bot_s] = 1
        sc.fixed_z[self.top_s] = 1
        sc.prepare(params["verlet_margin"] * float(sc.radius.min()))
        self.setup_s = time.time() - t_setup
        # divergence watch: energy balance and escaping spheres
        self.ke0 = sc.kinetic_energy()
        self.work = 0.0
        self.centre = 0.5 * (positions.min(axis=0) + positions.max(axis=0))
        self.size = float(np.max(np.ptp(positions, axis=0)))
        self.hist = {k: [] for k in HISTORY_KEYS}
        self.next_rec = params["record_every"]
        self.peak = 0.0
        self.status = None
        self.wall_s = 0.0
        self.jit_s = 0.0
        self.resumed_at = -1

    # ------------------------------------------------------------------ measurement
    def gauge(self):
        """Current gauge length h [m]."""
        sc = self.sc
        if self.compat:
            return sc.pos[self.ref_top, 2] - sc.pos[self.ref_bottom, 2]
        return sc.pos[self.top_s, 2].mean() - sc.pos[self.bot_s, 2].mean()

    def stress(self):
        """Axial stress [Pa], compression positive (eq. 5.1)."""
        f = self.sc.f
        return (f[self.top_s, 2].sum() - f[self.bot_s, 2].sum()) / (2.0 * self.area)

    def strain(self):
        """Axial strain [-], compression positive (eq. 5.2)."""
        return 1.0 - self.gauge() / self.h0

    # ------------------------------------------------------------------ run loop
    def run(self, progress=None, on_sample=None, checkpoint=None, checkpoint_every_s=300.0):
        """Run until a stop rule fires.  ``on_sample(test)`` is called after every history
        sample; ``checkpoint(test)`` every ``checkpoint_every_s`` seconds of wall time."""
        sc, p = self.sc, self.params
        set_threads(p["threads"], sc.n)
        t0 = time.time()
        sc.warm_up()
        self.jit_s += time.time() - t0
        rec = p["record_every"]
        t_run = t_last = time.time()
        wall0, step0 = self.wall_s, sc.step
        while self.status is None:
            sc.advance(self.next_rec - sc.step)
            self.next_rec += rec
            self._sample()
            if on_sample is not None:
                on_sample(self)
            if progress is not None:
                progress(sc.step, self.hist["strain"][-1], self.hist["stress"][-1], self.peak,
                         (sc.step - step0) / max(time.time() - t_run, 1e-9))
            if checkpoint is not None and time.time() - t_last >= checkpoint_every_s and self.status is None:
                self.wall_s = wall0 + time.time() - t_run
                checkpoint(self)
                t_last = time.time()
        self.wall_s = wall0 + time.time() - t_run
        if progress is not None:
            progress(sc.step, self.hist["strain"][-1], self.hist["stress"][-1], self.peak,
                     (sc.step - step0) / max(time.time() - t_run, 1e-9), final=True)
        return self.result()

    def _sample(self):
        sc, p, h = self.sc, self.params, self.hist
        sig, eps, ke = self.stress(), self.strain(), sc.kinetic_energy()
        bt, bs = sc.broken_counts()
        # work of the platens [J]: A h0 * integral of sigma d(eps), trapezoids between samples
        s0, e0 = (h["stress"][-1], h["strain"][-1]) if h["stress"] else (0.0, 0.0)
        self.work += self.area * self.h0 * 0.5 * (s0 + sig) * (eps - e0)
        for k, v in (("step", sc.step), ("time", sc.step * sc.dt), ("strain", eps), ("stress", sig),
                     ("broken_tensile", bt), ("broken_shear", bs), ("kinetic_energy", ke), ("work", self.work),
                     ("elastic_energy", sc.elastic_energy()), ("n_interactions", int(np.count_nonzero(sc.state[: sc.n_act])))):
            h[k].append(v)
        cause = self._divergence(sig, ke)
        if cause:
            zmax = int(np.max(np.bincount(np.concatenate([sc.ia[: sc.n_bonds], sc.ib[: sc.n_bonds]]),
                                          minlength=sc.n))) if sc.n_bonds else 0
            self.status = (f"diverged at step {sc.step}: {cause}; time step too large for this coordination "
                           f"({sc.coordination():.1f} bonds per sphere, up to {zmax}): "
                           f"try dt_safety <= {0.5 * p['dt_safety']:g}")
            return
        self.peak = max(self.peak, sig)
        if len(h["stress"]) > 20 and self.peak > 0 and sig < p["stop_fraction"] * self.peak:
            self.status = "ok"
        elif eps >= p["max_strain"]:
            self.status = "max_strain"
        elif sc.step >= p["max_steps"]:
            self.status = "max_steps"

    def _divergence(self, sig, ke):
        """Why the run has blown up, or '' (checked at every history sample)."""
        if not (math.isfinite(sig) and math.isfinite(ke)):
            return "non-finite stress or kinetic energy"
        # energy conservation: kinetic energy can never exceed the initial one plus the platens' work
        # (healthy runs stay below 2 % of it; an explicit-integration instability exceeds it at once)
        if ke > self.ke0 + max(self.work, 0.0) and ke > 1e-12:
            return f"kinetic energy {ke:.3g} J exceeds the work put in, {self.ke0 + max(self.work, 0.0):.3g} J"
        d = np.abs(self.sc.pos - self.centre).max()
        if not math.isfinite(d) or d > ESCAPE_FACTOR * self.size:
            return f"a sphere is {d / self.size:.1f} specimen sizes from the centre"
        return ""

    # ------------------------------------------------------------------ output
    def result(self):
        """``dict(attrs, params, history, final)`` for :func:`jcfpm.io.write_run`."""
        from .analysis import curve_summary

        sc, hist = self.sc, self.hist
        summ = curve_summary(hist["strain"], hist["stress"])
        bt, bs = sc.broken_counts()
        wall = self.wall_s
        out_attrs = dict(
            ucs=summ["ucs"], strain_at_peak=summ["strain_at_peak"], young_modulus=summ["young_modulus"],
            n_particles=sc.n, n_bonds_initial=sc.n_bonds, coordination=sc.coordination(),
            steps=sc.step, dt=sc.dt, wall_time_s=wall, setup_time_s=self.setup_s, jit_load_time_s=self.jit_s,
            particle_steps_per_s=sc.n * sc.step / max(wall, 1e-12), status=self.status or "running",
            broken_tensile=bt, broken_shear=bs, stress_area=self.area, stress_area_method=self.area_note,
            gauge_length=self.h0, layer_speed=self.v_half, n_bottom_layer=len(self.bot_s),
            n_top_layer=len(self.top_s), neighbour_rebuilds=sc.n_rebuild, threads=numba.get_num_threads(),
            resumed_at_step=self.resumed_at, kinetic_energy_initial=self.ke0, jcfpm_version=__version__,
        )
        inv = self.inv
        a_in = sc.order[sc.ia[: sc.n_bonds]]
        b_in = sc.order[sc.ib[: sc.n_bonds]]
        final = dict(
            positions=sc.pos[inv], velocities=sc.vel[inv], radii=sc.radius[inv],
            bond_ids=np.stack([np.minimum(a_in, b_in), np.maximum(a_in, b_in)], 1).astype(np.int32),
            bond_broken=(sc.broken_mode != 0).astype(np.int8), bond_mode=sc.broken_mode.copy(),
            bond_break_step=sc.broken_step.copy(),
            bond_break_strain=_strain_at_steps(sc.broken_step, hist),
            bottom_layer=self.bottom_in, top_layer=self.top_in, positions0=self.pos0,
        )
        history = {k: np.asarray(v) for k, v in hist.items()}
        return dict(attrs=out_attrs, params=dict(self.params), history=history, final=final)

    # ------------------------------------------------------------------ checkpoints
    STATE_SCALARS = ("compat", "area", "area_note", "h0", "v_half", "ref_bottom", "ref_top", "next_rec",
                     "peak", "wall_s", "setup_s", "jit_s", "ke0", "work", "size")
    STATE_ARRAYS = ("inv", "bottom_in", "top_in", "bot_s", "top_s", "centre", "pos0")

    def checkpoint_state(self):
        """Everything needed to continue the run bit for bit: ``(arrays, scalars)``."""
        arrays = {f"test/{k}": getattr(self, k) for k in self.STATE_ARRAYS}
        arrays.update({f"hist/{k}": np.asarray(v) for k, v in self.hist.items()})
        sc_arrays, sc_scalars = self.sc.checkpoint_state()
        arrays.update({f"scene/{k}": v for k, v in sc_arrays.items()})
        scalars = {k: getattr(self, k) for k in self.STATE_SCALARS}
        scalars.update({f"scene.{k}": v for k, v in sc_scalars.items()})
        return arrays, scalars

    @classmethod
    def from_checkpoint_state(cls, arrays, scalars, params, attrs):
        """Rebuild a test from :meth:`checkpoint_state` (read back by :func:`jcfpm.io.read_checkpoint`)."""
        self = cls.__new__(cls)
        self.params, self.attrs = dict(params), dict(attrs)
        for k in cls.STATE_ARRAYS:
            setattr(self, k, arrays[f"test/{k}"])
        for k in cls.STATE_SCALARS:
            setattr(self, k, scalars[k])
        self.hist = {k: list(arrays[f"hist/{k}"]) for k in HISTORY_KEYS}
        self.sc = Scene.from_checkpoint_state({k[6:]: v for k, v in arrays.items() if k.startswith("scene/")},
                                   {k[6:]: v for k, v in scalars.items() if k.startswith("scene.")}, params)
        self.peak = float(self.peak)
        self.status = None
        self.resumed_at = int(self.sc.step)
        return self


def run_uniaxial(positions, radii, params, attrs=None, progress=None, on_sample=None):
    """Run one uniaxial compression test (see :class:`UniaxialTest`).

    Returns a dict with ``attrs`` (summary and parameters), ``history`` (1-D arrays)
    and ``final`` (sphere and bond state, input order).
    """
    return UniaxialTest(positions, radii, params, attrs).run(progress=progress, on_sample=on_sample)


def _strain_at_steps(steps, hist):
    """Strain [-] at the given step numbers, interpolated on the history (NaN for -1)."""
    out = np.full(len(steps), np.nan)
    ok = steps >= 0
    if ok.any() and len(hist["step"]):
        out[ok] = np.interp(steps[ok], np.asarray(hist["step"], float), np.asarray(hist["strain"], float))
    return out
