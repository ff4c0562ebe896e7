"""Confined (triaxial) compression: a lateral pressure that follows the deforming specimen,
then axial compression at the strain rate (thesis 6.2, future work).

Pressure on the lateral surface (``confining_pressure`` p [Pa]): every ``record_every`` steps
the lateral surface is found again from the current positions: the specimen's side is cut
into bins ``SURFACE_BIN`` sphere diameters wide (cylinder: angle x height about the current
axis; box: the four faces, each in its two in-plane directions); the sphere reaching
furthest out in a bin gives the local outer surface, and the surface spheres are those whose
outer edge lies within one mean radius of it.  Each gets the external force
``p A r_i^2 / sum r_j^2`` along its inward normal (cylinder: radial; box: the face normal),
``A`` the current lateral area (cylinder: ``2 pi rho_s h`` with ``rho_s`` the mean outer
radius of the surface spheres and ``h`` the current height), so the total lateral force is
p times the lateral area.  The small net force
left by the discrete normals is subtracted evenly, so the pressure cannot push the whole
specimen sideways (its layers are free laterally).

Phases:
1. hydrostatic: the loaded layers are force-controlled (their z translation free), each
   pushed inward by ``p A / n_layer`` per sphere (A the stress area), and p ramps linearly
   from 0 over ``10`` transit times of a P wave through the specimen, then holds for
   ``10`` more (damped), so the specimen reaches the hydrostatic state p;
2. axial: the layers' z translation is imposed again and they approach at the strain rate
   (the interior started on the velocity profile), the lateral pressure held.  Strains are
   measured from the start of this phase.

Results: ``peak_stress`` = sigma_1 at the peak [Pa] (platen stress, eq. 5.1, which includes
p), ``deviator_peak`` = sigma_1 - p [Pa]; history ``deviator`` and, as in every platen test,
``lateral_stress`` (the interior Love-Weber radial stress), ``lateral_strain``,
``volumetric_strain``.  With p = 0 this is the uniaxial test.
"""
from __future__ import annotations

import math

import numpy as np

from ..paramtable import Param
from .platens import PlatenTest

#: surface bins span this many sphere diameters: large enough that every bin holds a sphere of
#: the true surface, whose local outer radius the bin's furthest sphere gives
SURFACE_BIN = 3.0
#: transit times of a P wave through the specimen for the pressure ramp, and for the hold
RAMP_TRANSITS = 10.0
HOLD_TRANSITS = 10.0


def surface_forces(pos, radius, p, shape, f_ext, attached=None):
    """Write the confining forces of pressure ``p`` [Pa] on the current lateral surface into
    ``f_ext`` (n,3) [N] (zeroed first); returns the number of loaded spheres.  ``attached``
    (n,) bool: spheres still held by an interaction; a sphere the specimen has shed (no
    interaction left) is not part of its surface and gets no force."""
    f_ext[:] = 0.0
    if p == 0.0:
        return 0
    if attached is not None and not attached.all():
        keep = np.flatnonzero(attached)
        sub = np.zeros((len(keep), 3))
        n = surface_forces(pos[keep], radius[keep], p, shape, sub)
        f_ext[keep] = sub
        return n
    rm = float(radius.mean())
    dbin = SURFACE_BIN * 2.0 * rm
    zlo, zhi = float(np.min(pos[:, 2] - radius)), float(np.max(pos[:, 2] + radius))
    h = zhi - zlo
    nz = max(int(round(h / dbin)), 1)
    iz = np.minimum(((pos[:, 2] - zlo) / h * nz).astype(np.int64), nz - 1)
    if shape == "box":
        lo = np.min(pos - radius[:, None], axis=0)
        hi = np.max(pos + radius[:, None], axis=0)
        loaded = 0
        for c, o in ((0, 1), (1, 0)):
            w = hi[o] - lo[o]
            no = max(int(round(w / dbin)), 1)
            io = np.minimum(((pos[:, o] - lo[o]) / w * no).astype(np.int64), no - 1)
            key = iz * no + io
            both = []
            for sign, reach in ((1.0, pos[:, c] + radius), (-1.0, -(pos[:, c] - radius))):
                ids = _outer_shell(key, reach, rm)
                wgt = radius[ids] ** 2
                f_ext[ids, c] -= sign * p * w * h * wgt / wgt.sum()
                loaded += len(ids)
                both.append(ids)
            ids = np.concatenate(both)
            f_ext[ids, c] -= f_ext[ids, c].mean()  # no net force (see the cylinder case)
        return loaded
    cx = 0.5 * (np.min(pos[:, 0] - radius) + np.max(pos[:, 0] + radius))
    cy = 0.5 * (np.min(pos[:, 1] - radius) + np.max(pos[:, 1] + radius))
    dx, dy = pos[:, 0] - cx, pos[:, 1] - cy
    rho = np.hypot(dx, dy)
    reach = rho + radius
    r_out = float(reach.max())
    nt = max(int(round(2.0 * math.pi * r_out / dbin)), 1)
    it = np.minimum(((np.arctan2(dy, dx) + math.pi) / (2.0 * math.pi) * nt).astype(np.int64), nt - 1)
    near = np.flatnonzero(reach >= r_out - 2.0 * dbin)  # only spheres near the side can be outermost
    ids = near[_outer_shell(iz[near] * nt + it[near], reach[near], rm)]
    area = 2.0 * math.pi * float(reach[ids].mean()) * h
    share = p * area * radius[ids] ** 2 / np.sum(radius[ids] ** 2)
    f_ext[ids, 0] = -share * dx[ids] / rho[ids]
    f_ext[ids, 1] = -share * dy[ids] / rho[ids]
    # the discrete normals do not cancel exactly: remove the net lateral force (a few 1e-3 of the
    # total), which would otherwise drift the free-standing specimen sideways
    f_ext[ids, :2] -= f_ext[ids, :2].mean(axis=0)
    return len(ids)


def cancel_moments(pos, f_ext):
    """Add to the lateral forces a linear-in-z correction that cancels the net moments about x and y
    of ``f_ext`` (no net force added): discrete surface loads would otherwise rock the specimen,
    whose layers are free laterally."""
    ids = np.flatnonzero(np.any(f_ext[:, :2] != 0.0, axis=1))
    if len(ids) < 2:
        return
    f_tot = f_ext.sum(axis=0)
    r = pos - pos[ids].mean(axis=0)
    m = np.sum(np.cross(r, f_ext), axis=0) - np.cross(np.zeros(3), f_tot)
    dz = pos[ids, 2] - pos[ids, 2].mean()
    szz = float(np.sum(dz * dz))
    if szz <= 0.0:
        return
    f_ext[ids, 1] += m[0] / szz * dz  # M_x = sum (y F_z - z F_y)
    f_ext[ids, 0] -= m[1] / szz * dz  # M_y = sum (z F_x - x F_z)


def _outer_shell(key, reach, depth):
    """Indices whose ``reach`` is within ``depth`` of the largest reach of their bin ``key``."""
    uniq, inv = np.unique(key, return_inverse=True)
    top = np.full(len(uniq), -np.inf)
    np.maximum.at(top, inv, reach)
    return np.flatnonzero(reach >= top[inv] - depth)


class ConfinedCompression(PlatenTest):
    NAME = "confined"
    PEAK_NAME = "sigma1_peak"
    SENSE = 1.0
    DEFAULT_STRAIN_RATE = 0.5
    PARAMS = {"confining_pressure": Param(0.0, float, "Pa",
                                          "lateral confining pressure of the confined scene (sigma_3)", 0.0, False,
                                          1e9, False)}
    EXTRA_HISTORY = PlatenTest.EXTRA_HISTORY + ("deviator", "confinement_applied")
    SCENE_SCALARS = PlatenTest.SCENE_SCALARS + ("p", "phase_steps", "hydro_steps", "n_surface")
    SCENE_ARRAYS = PlatenTest.SCENE_ARRAYS + ("pos_prev", "lat_ref")

    def setup(self, positions, radii):
        super().setup(positions, radii)
        sc = self.sc
        self.p = float(self.params.get("confining_pressure", 0.0))
        self.n_surface = 0
        self.pos_prev = sc.pos.copy()
        self.lat_ref = self.lateral.reference
        if self.p == 0.0:
            self.phase_steps = self.hydro_steps = 0
            return
        size = float(np.ptp(positions[:, 2]))
        c = math.sqrt(self.params["young"] / self.params["density"])  # P-wave speed of the particles [m/s]
        transit = size / c / sc.dt
        self.phase_steps = int(math.ceil(RAMP_TRANSITS * transit))
        self.hydro_steps = self.phase_steps + int(math.ceil(HOLD_TRANSITS * transit))
        # hydrostatic phase: everything at rest, the layers force-controlled
        sc.vel[:] = 0.0
        sc.fixed[self.bot_s, 2] = 0
        sc.fixed[self.top_s, 2] = 0
        sc.has_ext = True

    def _apply(self, scale):
        sc = self.sc
        n = surface_forces(sc.pos, sc.radius, scale * self.p, str(self.attrs.get("shape", "cylinder")), sc.f_ext,
                           sc.attached())
        self.n_surface = n
        if sc.step < self.hydro_steps:
            fz = scale * self.p * self.area
            sc.f_ext[self.bot_s, 2] += fz / len(self.bot_s)
            sc.f_ext[self.top_s, 2] -= fz / len(self.top_s)
        cancel_moments(sc.pos, sc.f_ext)

    def restore(self):
        super().restore()
        if hasattr(self, "lat_ref"):  # after a resume: the reference of the axial phase
            self.lateral.reference = self.lat_ref

    def before_chunk(self):
        """Update the confining forces (and finish the hydrostatic phase) before each chunk of steps."""
        if self.p == 0.0:
            return
        sc = self.sc
        self.pos_prev[:] = sc.pos
        if sc.step < self.hydro_steps:
            self._apply(min(1.0, sc.step / max(self.phase_steps, 1)))
            return
        if sc.fixed[self.bot_s[0], 2] == 0:
            self._start_axial()
        self._apply(1.0)

    def _start_axial(self):
        sc = self.sc
        self.h0 = float(self.gauge())
        z_ref = float(sc.pos[self.ref_bottom, 2]) if self.compat else float(sc.pos[self.bot_s, 2].mean())
        self.v_half = self.strain_rate * self.h0 / 2.0
        sc.vel[:, 2] = self.v_half - 2.0 * self.v_half * (sc.pos[:, 2] - z_ref) / self.h0
        sc.vel[self.bot_s, 2] = self.v_half
        sc.vel[self.top_s, 2] = -self.v_half
        sc.fixed[self.bot_s, 2] = 1
        sc.fixed[self.top_s, 2] = 1
        self.lateral.rebase(sc.pos)
        self.lat_ref = self.lateral.reference
        self.work = 0.0

    def in_axial_phase(self):
        return self.p == 0.0 or self.sc.step >= self.hydro_steps

    def strain(self):
        if not self.in_axial_phase():
            return 0.0
        return super().strain()

    def sample_extra(self):
        sc = self.sc
        if self.p:
            # work of the external forces over the chunk just done (held constant over it) [J]
            self.work_ext += float(np.sum(sc.f_ext * (sc.pos - self.pos_prev)))
        row = super().sample_extra()
        row["deviator"] = self.stress() - self.p
        row["confinement_applied"] = self.p * min(1.0, self.sc.step / max(self.phase_steps, 1)) if self.p else 0.0
        return row

    def stop_reason(self, sig, eps):
        if not self.in_axial_phase():
            self.peak = 0.0  # the hydrostatic phase has no peak
            return "max_steps" if self.sc.step >= self.params["max_steps"] else None
        return super().stop_reason(sig, eps)

    def result_attrs(self):
        from ..analysis import secant_modulus
        from .measure import dilatancy_onset, poisson_ratio

        out = super().result_attrs()
        h = {k: np.asarray(v) for k, v in self.hist.items()}
        ax = h["step"] > self.hydro_steps  # the axial phase (all of it when p = 0)
        out.update(confining_pressure=self.p, hydrostatic_steps=self.hydro_steps, n_surface_loaded=self.n_surface)
        if not ax.any():
            return out
        dev, eps = h["deviator"][ax], h["strain"][ax]
        k = int(np.argmax(dev))
        dil = dilatancy_onset(h["volumetric_strain"][ax], dev)
        second = np.arange(len(dev)) >= len(dev) // 2
        out.update(deviator_peak=float(dev[k]), young_modulus=secant_modulus(eps, dev),
                   poisson_ratio=poisson_ratio(eps, h["lateral_strain"][ax], dev),
                   poisson_ratio_full=poisson_ratio(eps, h["lateral_strain_full"][ax], dev),
                   dilatancy_stress=dil[0] + self.p if np.isfinite(dil[0]) else dil[0], dilatancy_fraction=dil[1],
                   lateral_stress_second_half=float(np.mean(h["lateral_stress"][ax][second])),
                   lateral_stress_hydrostatic=float(h["lateral_stress"][~ax][-1]) if (~ax).any() else math.nan,
                   axial_stress_hydrostatic=float(h["lw_stress_zz"][~ax][-1]) if (~ax).any() else math.nan)
        return out
