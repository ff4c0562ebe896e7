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
left by the discrete normals is subtracted evenly, and their moments about the three axes are
cancelled by zero-force fields (:func:`cancel_moments`), so the pressure can neither push the
whole specimen sideways nor tilt or twist it (its layers are free laterally and in rotation).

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
``volumetric_strain``, and ``lateral_stress_section`` (:func:`section_stress`: the lateral force
carried across the two axial mid-planes over their area, p at equilibrium).  With p = 0 this is
the uniaxial test.

The two lateral stresses measure different things (docs/confinement.md).  The central-volume
Love-Weber stress is local: in the hydrostatic state it exceeds p uniformly inside the specimen
(on the 1.25 mm cylinder by 8 %), because the outer shell, about three radii thick, holds fewer
bonds per volume and carries less, and the balance of each half-specimen fixes only the section
mean; after cracking starts, the cracked central region carries less and the intact parts more.
The section stress is the specimen's whole answer to the pressure.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.paramtable import Param
from .analysis import secant_modulus
from .measure import dilatancy_onset, poisson_ratio, specimen_shape
from .platens import PlatenTest

#: surface bins span this many sphere diameters: large enough that every bin holds a sphere of
#: the true surface, whose local outer radius the bin's furthest sphere gives
SURFACE_BIN = 3.0
#: transit times of a P wave through the specimen for the pressure ramp, and for the hold
RAMP_TRANSITS = 10.0
HOLD_TRANSITS = 10.0


def hydrostatic_steps(size, young, density, dt):
    """(ramp, ramp + hold) steps of the hydrostatic phase for a specimen ``size`` [m] long (the
    extent of the sphere centres along z), particles of ``young`` [Pa] and ``density`` [kg/m^3],
    time step ``dt`` [s]: ``RAMP_TRANSITS`` and ``HOLD_TRANSITS`` transit times of a P wave."""
    transit = size / math.sqrt(young / density) / dt
    ramp = int(math.ceil(RAMP_TRANSITS * transit))
    return ramp, ramp + int(math.ceil(HOLD_TRANSITS * transit))


def axial_start_step(hydro_steps, record_every):
    """Step at which the axial phase starts: the first chunk boundary (a multiple of
    ``record_every``, where :meth:`ConfinedCompression.before_chunk` runs) at or after the end of
    the hydrostatic phase; 0 without one.  Samples after it are the axial phase."""
    if hydro_steps <= 0:
        return 0
    return int(math.ceil(hydro_steps / record_every)) * int(record_every)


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
    rm, dbin, h, iz = _height_bins(pos, radius)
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
    ids, dx, dy, rho, reach = _cylinder_shell(pos, radius, (rm, dbin, h, iz))
    area = 2.0 * math.pi * float(reach.mean()) * h
    share = p * area * radius[ids] ** 2 / np.sum(radius[ids] ** 2)
    f_ext[ids, 0] = -share * dx / rho
    f_ext[ids, 1] = -share * dy / rho
    # the discrete normals do not cancel exactly: remove the net lateral force (a few 1e-3 of the
    # total), which would otherwise drift the free-standing specimen sideways
    f_ext[ids, :2] -= f_ext[ids, :2].mean(axis=0)
    return len(ids)


def _height_bins(pos, radius):
    """The surface bins along the axis (module doc): mean radius rm, bin width dbin [m], the
    specimen's current height h [m] (extents with radii) and each sphere's bin index along z."""
    rm = float(radius.mean())
    dbin = SURFACE_BIN * 2.0 * rm
    zlo, zhi = float(np.min(pos[:, 2] - radius)), float(np.max(pos[:, 2] + radius))
    h = zhi - zlo
    nz = max(int(round(h / dbin)), 1)
    iz = np.minimum(((pos[:, 2] - zlo) / h * nz).astype(np.int64), nz - 1)
    return rm, dbin, h, iz


def _cylinder_shell(pos, radius, bins=None):
    """The lateral-surface spheres of a cylinder (module doc): their indices and, for them, the
    offsets dx, dy [m] from the current axis, the distance rho from it and the outer reach
    rho + r [m].  ``bins``: :func:`_height_bins` of the same spheres, if already computed."""
    rm, dbin, h, iz = _height_bins(pos, radius) if bins is None else bins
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
    return ids, dx[ids], dy[ids], rho[ids], reach[ids]


def cancel_moments(pos, f_ext):
    """Add to the lateral forces the correction that cancels the net moments of ``f_ext`` about x,
    y and z (no net force added): a field linear in z (``F_y ~ dz``, ``F_x ~ -dz``: tilting, M_x
    and M_y) and a rotation field about the loaded spheres' centroid (``F ~ e_z x r``: twisting,
    M_z), their three amplitudes solved together.  Discrete surface loads would otherwise rock or
    twist the specimen, whose layers are free laterally and in rotation: a box's face loads, on the
    outermost spheres of each bin at uneven offsets, spun a 10 x 10 x 20 mm box about its axis to
    metres per second; a cylinder's radial loads give almost no M_z."""
    ids = np.flatnonzero(np.any(f_ext[:, :2] != 0.0, axis=1))
    if len(ids) < 3:
        return
    r = pos - pos[ids].mean(axis=0)
    m = np.sum(np.cross(r, f_ext), axis=0)
    ri = r[ids]
    fields = np.zeros((3, len(ids), 3))
    fields[0, :, 1] = ri[:, 2]  # M_x = sum (y F_z - z F_y)
    fields[1, :, 0] = -ri[:, 2]  # M_y = sum (z F_x - x F_z)
    fields[2, :, 0] = -ri[:, 1]  # M_z = sum (x F_y - y F_x)
    fields[2, :, 1] = ri[:, 0]
    a = np.stack([np.sum(np.cross(ri, fields[k]), axis=0) for k in range(3)], axis=1)
    coef = np.linalg.lstsq(a, -m, rcond=None)[0]
    f_ext[ids] += np.tensordot(coef, fields, axes=1)


def section_stress(pos, radius, ia, ib, state, force, shape, attached=None):
    """Lateral stress carried across the specimen's two axial mid-planes [Pa], compression positive.

    The normal force that the live interactions crossing the plane x = c_x (and y = c_y, through
    the current axis) transmit, divided by the plane's area: ``2 rho_s h`` for a cylinder
    (``rho_s`` the mean outer radius of the surface spheres and ``h`` the height, the ones the
    pressure is applied with in :func:`surface_forces`), the face width times ``h`` for a box;
    the mean of the two planes.  Each half of the specimen is held sideways by the pressure on
    its half of the surface alone (the layers are free laterally), so at equilibrium this is p
    whatever the stress does locally: it checks that the specimen carries the applied pressure.
    ``ia``, ``ib``, ``state``, ``force``: interaction arrays (``force`` on sphere ``ib`` [N]);
    ``attached``: as in :func:`surface_forces` (shed spheres do not count in the extents)."""
    live = state != 0
    a, b, f = ia[live], ib[live], force[live]
    keep = np.arange(len(radius)) if attached is None else np.flatnonzero(attached)
    pk, rk = pos[keep], radius[keep]
    lo = np.min(pk - rk[:, None], axis=0)
    hi = np.max(pk + rk[:, None], axis=0)
    c = 0.5 * (lo + hi)
    h = float(hi[2] - lo[2])
    rho_s = float(np.mean(_cylinder_shell(pk, rk)[4])) if shape != "box" else 0.0
    out = []
    for k in (0, 1):
        side_a, side_b = pos[a, k] > c[k], pos[b, k] > c[k]
        cross = side_a != side_b
        # compression positive: the force on sphere b pushes it away from a, across the plane
        sgn = np.where(side_b[cross], 1.0, -1.0)
        total = float(np.sum(f[cross, k] * sgn))
        width = float(hi[1 - k] - lo[1 - k]) if shape == "box" else 2.0 * rho_s
        out.append(total / (width * h))
    return 0.5 * (out[0] + out[1])


def _outer_shell(key, reach, depth):
    """Indices whose ``reach`` is within ``depth`` of the largest reach of their bin ``key``."""
    uniq, inv = np.unique(key, return_inverse=True)
    top = np.full(len(uniq), -np.inf)
    np.maximum.at(top, inv, reach)
    return np.flatnonzero(reach >= top[inv] - depth)


class ConfinedCompression(PlatenTest):
    NAME = "confined"
    PEAK_NAME = "sigma1_peak"
    PEAK_LABEL = "sigma1 at peak"
    SENSE = 1.0
    DEFAULT_STRAIN_RATE = 0.5
    PARAMS = {**PlatenTest.PARAMS, "confining_pressure": Param(0.0, float, "Pa",
                                          "lateral confining pressure of the confined scene (sigma_3)", 0.0, False,
                                          1e9, False)}
    EXTRA_HISTORY = PlatenTest.EXTRA_HISTORY + ("deviator", "confinement_applied", "lateral_stress_section")
    HISTORY_UNITS = {**PlatenTest.HISTORY_UNITS, "deviator": "Pa", "confinement_applied": "Pa",
                     "lateral_stress_section": "Pa"}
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
        self.phase_steps, self.hydro_steps = hydrostatic_steps(float(np.ptp(positions[:, 2])), self.params["young"],
                                                               self.params["density"], sc.dt)
        # hydrostatic phase: everything at rest, the layers force-controlled
        sc.vel[:] = 0.0
        sc.fixed[self.bot_s, 2] = 0
        sc.fixed[self.top_s, 2] = 0
        sc.enable_external_forces()

    def _apply(self, scale):
        sc = self.sc
        n = surface_forces(sc.pos, sc.radius, scale * self.p, specimen_shape(self.attrs), sc.f_ext,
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
        """Update the confining forces (and finish the hydrostatic phase) before each chunk of steps; in the
        axial phase the loading schedule (:meth:`PlatenTest.before_chunk`)."""
        if self.p == 0.0:
            super().before_chunk()
            return
        sc = self.sc
        self.pos_prev[:] = sc.pos
        if sc.step < self.hydro_steps:
            self._apply(min(1.0, sc.step / max(self.phase_steps, 1)))
            return
        if sc.fixed[self.bot_s[0], 2] == 0:
            self._start_axial()
        else:
            super().before_chunk()
        self._apply(1.0)

    def _start_axial(self):
        sc = self.sc
        self.h0 = float(self.gauge())
        z_ref = float(sc.pos[self.ref_bottom, 2]) if self.compat else float(sc.pos[self.bot_s, 2].mean())
        self.v_base = self.strain_rate * self.h0 / 2.0
        self.v_half = self.v_base * self.fast_factor()
        sc.vel[:, 2] = self.v_half - 2.0 * self.v_half * (sc.pos[:, 2] - z_ref) / self.h0
        self.drive_layers()
        sc.fixed[self.bot_s, 2] = 1
        sc.fixed[self.top_s, 2] = 1
        self.lateral.rebase(sc.pos)
        self.lat_ref = self.lateral.reference
        self.work = 0.0

    def in_axial_phase(self):
        """True once the layers are driven (the sample that ends the hydrostatic phase, taken before
        :meth:`_start_axial` runs, still belongs to it: strain 0, no peak)."""
        return self.p == 0.0 or bool(self.sc.fixed[self.bot_s[0], 2])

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
        n = sc.n_act
        row["lateral_stress_section"] = section_stress(sc.pos, sc.radius, sc.ia[:n], sc.ib[:n], sc.state[:n],
                                                       sc.contact_force(), specimen_shape(self.attrs),
                                                       sc.attached())
        return row

    def stop_reason(self, sig, eps):
        if not self.in_axial_phase():
            self.peak = 0.0  # the hydrostatic phase has no peak
            return "max_steps" if self.sc.step >= self.params["max_steps"] else None
        return super().stop_reason(sig, eps)

    def result_attrs(self):
        out = super().result_attrs()
        h = {k: np.asarray(v) for k, v in self.hist.items()}
        start = axial_start_step(self.hydro_steps, self.params["record_every"])
        ax = h["step"] > start  # the axial phase (all of it when p = 0)
        out.update(confining_pressure=self.p, hydrostatic_steps=self.hydro_steps, axial_start_step=start,
                   n_surface_loaded=self.n_surface)
        if not ax.any():
            return out
        dev, eps = h["deviator"][ax], h["strain"][ax]
        k = int(np.argmax(dev))
        dil = dilatancy_onset(h["volumetric_strain"][ax], dev)
        second = np.arange(len(dev)) >= len(dev) // 2
        pre = np.arange(len(dev)) <= k
        out.update(deviator_peak=float(dev[k]), young_modulus=secant_modulus(eps, dev),
                   poisson_ratio=poisson_ratio(eps, h["lateral_strain"][ax], dev),
                   poisson_ratio_full=poisson_ratio(eps, h["lateral_strain_full"][ax], dev),
                   dilatancy_stress=dil[0] + self.p if np.isfinite(dil[0]) else dil[0], dilatancy_fraction=dil[1],
                   lateral_stress_second_half=float(np.mean(h["lateral_stress"][ax][second])),
                   lateral_stress_prepeak=float(np.mean(h["lateral_stress"][ax][pre])),
                   lateral_stress_section_second_half=float(np.mean(h["lateral_stress_section"][ax][second])),
                   lateral_stress_hydrostatic=float(h["lateral_stress"][~ax][-1]) if (~ax).any() else math.nan,
                   axial_stress_hydrostatic=float(h["lw_stress_zz"][~ax][-1]) if (~ax).any() else math.nan)
        return out
