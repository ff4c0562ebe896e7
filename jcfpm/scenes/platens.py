"""Two loaded layers driven along the axis z at a set strain rate: what the uniaxial
compression and the direct tension tests share (thesis 4.4.2, Fig. 5.1).

Loaded layers: the spheres within 2.2 R of each end along z (``z - 2.2 R <= z_min`` and
``z + 2.2 R >= z_max``, extents including radii, as Yade's
``negPosExtremeIds(distFactor=2.2)``).  Only their axial velocity is imposed (the z
translation is blocked in the scene's ``fixed`` mask): each layer moves at
``strain_rate * L / 2``, toward the other in compression and away from it in tension,
from the first step; they are free laterally and in rotation; the interior starts on the
linear velocity profile between them (Yade ``UniaxialStrainer(setSpeeds=True)``).

Stress and strain (thesis eq. 5.1-5.2), each positive in the scene's own loading sense
(``SENSE`` = +1 compression, -1 tension):
``sigma = SENSE (sum F_z(top layer) - sum F_z(bottom layer)) / (2 A)`` [Pa], which is
``(|sum F_top| + |sum F_bottom|) / (2 A)`` while both layers hold the specimen back, and
``eps = SENSE (1 - h / h0)`` [-].

- default: ``A`` = nominal cross-section (pi D^2/4 for a cylinder, lx ly for a box) of the
  packing's ``shape`` attribute (required; the size from the attributes, else the sphere extent:
  :func:`nominal_area`) [m^2], ``h`` = distance between the centroids of the two layers, ``h0`` its
  initial value [m];
- ``yade_compat``: ``A`` from Yade's ``approxSectionArea`` (minimum over 8 interior
  sections of the convex hull of 6 points per sphere cut, see
  :func:`yade_section_area`) and ``h`` = z of the first top-layer sphere minus z of the
  first bottom-layer sphere (lowest input index, Yade's ``posIds[0]``, ``negIds[0]``).

Both tests also record the lateral and volumetric strain and the interior Love-Weber stress
(:mod:`jcfpm.scenes.measure`) at every sample, and report ``poisson_ratio`` and the
dilatancy onset.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import ConvexHull

from ..core.paramtable import Param
from .base import LoadTest
from .measure import (FROM_EXTENT, FROM_PACKING, LATERAL_KEYS, STRESS_KEYS, CentralVolume, LateralGauge,
                      dilatancy_onset, love_weber, poisson_ratio, specimen_shape)


def loaded_layers(pos, radius, factor=2.2):
    """Boolean masks (bottom, top) of the loaded layers (input order)."""
    zmin = float(np.min(pos[:, 2] - radius))
    zmax = float(np.max(pos[:, 2] + radius))
    bottom = pos[:, 2] - factor * radius <= zmin
    top = pos[:, 2] + factor * radius >= zmax
    return bottom, top


def whole_clumps(bottom, top, clump_id):
    """The layers ``bottom``, ``top`` (boolean masks, input order) with every member of a clump that has a
    member in them (a clump is driven as one body); ``clump_id`` None: spheres only."""
    if clump_id is None:
        return bottom, top
    out = []
    for mask in (bottom, top):
        ids = np.unique(clump_id[mask & (clump_id >= 0)])
        out.append(mask | (np.isin(clump_id, ids) & (clump_id >= 0)))
    if np.any(out[0] & out[1]):
        raise ValueError("a clump reaches into both loaded layers: the specimen is too short for its clumps")
    return out[0], out[1]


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
    """Nominal cross-section [m^2] and how it was obtained: ``pi D^2 / 4`` of a cylinder, ``lx ly`` of a
    box, of the shape ``attrs['shape']`` (required: :func:`jcfpm.scenes.measure.specimen_shape`).  A size
    the attributes do not give is taken from the sphere extent (cylinder: D twice the largest
    ``rho + r`` about the extent centre in x-y; box: the extent along x and y).  The note names where
    the shape and the size came from (``shape_from``, ``diameter_from``, ``box_from``: jcfpm simulate's
    options, the packing attributes or the sphere extent)."""
    shape = specimen_shape(attrs, "the stress area")
    shape_from = attrs.get("shape_from", FROM_PACKING)
    lo = np.min(pos[:, :2] - radius[:, None], axis=0)
    hi = np.max(pos[:, :2] + radius[:, None], axis=0)
    if shape == "box":
        if all(k in attrs for k in ("box_lx", "box_ly")):
            lx, ly, size_from = float(attrs["box_lx"]), float(attrs["box_ly"]), attrs.get("box_from", FROM_PACKING)
        else:
            lx, ly, size_from = float(hi[0] - lo[0]), float(hi[1] - lo[1]), FROM_EXTENT
        return lx * ly, "box %.6g m x %.6g m; shape from %s, size from %s" % (lx, ly, shape_from, size_from)
    if "diameter" in attrs:
        d, size_from = float(attrs["diameter"]), attrs.get("diameter_from", FROM_PACKING)
    else:
        c = 0.5 * (lo + hi)
        d, size_from = 2.0 * float(np.max(np.hypot(pos[:, 0] - c[0], pos[:, 1] - c[1]) + radius)), FROM_EXTENT
    return math.pi * d * d / 4.0, "cylinder D = %.6g m; shape from %s, D from %s" % (d, shape_from, size_from)


#: the loading schedule's parameters (jcfpm.scenes.PARAMS): the layers' speed over the run
SCHEDULE_PARAMS = {
    "rate_schedule": Param("constant", str, "-",
                           "loading schedule of the platen scenes: constant (the strain rate from the first "
                           "step) or adaptive (rate_fast_factor times it until the first bond breaks, then "
                           "down to it over rate_ramp_transits P-wave transits)",
                           choices=("constant", "adaptive")),
    "rate_fast_factor": Param(4.0, float, "-", "adaptive schedule: the elastic phase's strain rate over the "
                              "scene's", 1.0, False, 50.0, False),
    "rate_ramp_transits": Param(5.0, float, "-", "adaptive schedule: the slow-down from the fast to the scene's "
                                "rate, in P-wave transit times of the gauge length", 0.0, False, 1000.0, False),
}


class PlatenTest(LoadTest):
    """Two loaded layers driven apart or together along z (see the module docstring).

    Loading schedule (``rate_schedule``): ``constant`` drives the layers at the strain rate from the
    first step; ``adaptive`` starts at ``rate_fast_factor`` times it (and the interior on that
    profile), keeps it while no bond has broken (sampled every ``record_every`` steps), then lowers the
    layers' speed linearly to the scene's over ``rate_ramp_transits`` P-wave transit times of the gauge
    length (``h0 / (sqrt(E / rho) dt)`` steps each), after which the run is the constant one's.  The run
    file records ``rate_switch_step``, ``rate_switch_strain`` and ``rate_ramp_end_step`` (-1: never)."""

    #: +1: the layers approach (compression); -1: they move apart (tension)
    SENSE = 1.0
    PARAMS = SCHEDULE_PARAMS
    SCENE_SCALARS = ("v_half", "ref_bottom", "ref_top", "v_base", "rate_switch_step", "rate_switch_strain",
                     "rate_ramp_end_step")
    SCENE_ARRAYS = ("bottom_in", "top_in", "bot_s", "top_s")
    EXTRA_HISTORY = LATERAL_KEYS + STRESS_KEYS
    HISTORY_UNITS = {k: "Pa" for k in STRESS_KEYS}  # the strains are dimensionless

    def setup(self, positions, radii):
        sc = self.sc
        bottom, top = whole_clumps(*loaded_layers(positions, radii), self.clump_id)
        if not bottom.any() or not top.any():
            raise ValueError("no loaded layer found at one end of the specimen")
        if self.compat:
            self.area = yade_section_area(positions, radii)
            self.area_note = "Yade approxSectionArea"
        else:
            self.area, self.area_note = nominal_area(positions, radii, self.attrs)
        self.bottom_in, self.top_in = np.flatnonzero(bottom), np.flatnonzero(top)  # input order
        self.bot_s = np.flatnonzero(bottom[sc.order])
        self.top_s = np.flatnonzero(top[sc.order])
        # Yade's gauge: the first sphere (lowest input index) of each layer
        self.ref_bottom = int(self.inv[self.bottom_in[0]])
        self.ref_top = int(self.inv[self.top_in[0]])
        self.h0 = float(self.gauge())
        z_ref = float(sc.pos[self.ref_bottom, 2]) if self.compat else float(sc.pos[self.bot_s, 2].mean())
        self.v_base = self.strain_rate * self.h0 / 2.0
        self.rate_switch_step = self.rate_ramp_end_step = -1
        self.rate_switch_strain = math.nan
        self.v_half = self.v_base * self.fast_factor()
        s = self.SENSE
        # linear profile from +v_half at the bottom reference to -v_half at the top one (compression)
        sc.vel[:, 2] = s * (self.v_half - 2.0 * self.v_half * (sc.pos[:, 2] - z_ref) / self.h0)
        self.drive_layers()
        sc.fixed[self.bot_s, 2] = 1
        sc.fixed[self.top_s, 2] = 1
        self.restore()

    # ------------------------------------------------------------------ loading schedule
    def fast_factor(self):
        """The elastic phase's rate over the scene's: ``rate_fast_factor`` (adaptive), else 1."""
        return float(self.params["rate_fast_factor"]) if self.params["rate_schedule"] == "adaptive" else 1.0

    def transit_steps(self):
        """Steps a P wave takes over the gauge length: ``h0 / (sqrt(E / rho) dt)``."""
        return self.h0 / (math.sqrt(self.params["young"] / self.params["density"]) * self.sc.dt)

    def before_chunk(self):
        """The adaptive schedule: fast until the first rupture, then the ramp down to the scene's rate."""
        if self.v_half == self.v_base:
            return
        sc, h = self.sc, self.hist
        if self.rate_switch_step < 0:
            if not h["step"] or h["broken_tensile"][-1] + h["broken_shear"][-1] == 0:
                return
            self.rate_switch_step, self.rate_switch_strain = int(sc.step), float(h["strain"][-1])
            self.rate_ramp_end_step = int(sc.step + math.ceil(float(self.params["rate_ramp_transits"])
                                                              * self.transit_steps()))
        fast = self.fast_factor()
        span = max(self.rate_ramp_end_step - self.rate_switch_step, 1)
        done = min(1.0, (sc.step - self.rate_switch_step) / span)
        self.v_half = self.v_base if done >= 1.0 else self.v_base * (fast - (fast - 1.0) * done)
        self.drive_layers()

    def drive_layers(self):
        """Impose ``v_half`` on the loaded layers (toward each other in compression)."""
        sc = self.sc
        sc.vel[self.bot_s, 2] = self.SENSE * self.v_half
        sc.vel[self.top_s, 2] = -self.SENSE * self.v_half

    def restore(self):
        """The lateral gauge and the central volume, from the initial positions (also after a resume)."""
        sc = self.sc
        p0 = self.pos0[sc.order]
        self.lateral = LateralGauge(p0, sc.radius, self.attrs)
        self.central = CentralVolume(p0, sc.radius, self.attrs)

    def gauge(self):
        """Current gauge length h [m]."""
        sc = self.sc
        if self.compat:
            return sc.pos[self.ref_top, 2] - sc.pos[self.ref_bottom, 2]
        return sc.pos[self.top_s, 2].mean() - sc.pos[self.bot_s, 2].mean()

    def stress(self):
        """Axial stress [Pa], positive in the scene's loading sense (eq. 5.1)."""
        f = self.sc.f
        return self.SENSE * (f[self.top_s, 2].sum() - f[self.bot_s, 2].sum()) / (2.0 * self.area)

    def strain(self):
        """Axial strain [-], positive in the scene's loading sense (eq. 5.2)."""
        return self.SENSE * (1.0 - self.gauge() / self.h0)

    def sample_extra(self):
        sc = self.sc
        lat = self.SENSE * self.lateral.strain(sc.pos, "band")
        row = {"lateral_strain": lat, "lateral_strain_full": self.SENSE * self.lateral.strain(sc.pos, "full"),
               "volumetric_strain": self.strain() + 2.0 * lat}
        s, zz_all = love_weber(sc, self.central)
        for k, v in zip(STRESS_KEYS[:6], s):
            row[k] = self.SENSE * v
        row["lateral_stress"] = self.SENSE * 0.5 * (s[0] + s[1])
        row["lw_stress_zz_all"] = self.SENSE * zz_all / (self.area * self.gauge())
        return row

    def result_attrs(self):
        h = self.hist
        dil_stress, dil_frac = dilatancy_onset(h["volumetric_strain"], h["stress"])
        return dict(layer_speed=self.v_base, n_bottom_layer=len(self.bot_s), n_top_layer=len(self.top_s),
                    rate_switch_step=self.rate_switch_step, rate_switch_strain=self.rate_switch_strain,
                    rate_ramp_end_step=self.rate_ramp_end_step,
                    poisson_ratio=poisson_ratio(h["strain"], h["lateral_strain"], h["stress"]),
                    poisson_ratio_full=poisson_ratio(h["strain"], h["lateral_strain_full"], h["stress"]),
                    dilatancy_stress=dil_stress, dilatancy_fraction=dil_frac,
                    n_lateral_gauge=self.lateral.n_band, lw_volume=self.central.volume)

    def final_arrays(self):
        return dict(bottom_layer=self.bottom_in, top_layer=self.top_in)
