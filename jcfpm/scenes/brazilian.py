"""The Brazilian (splitting tensile) test of ASTM C496: the cylinder laid on its side between two
rigid platens that close at a prescribed rate (thesis 6.2, future work).

Specimen: the packing's cylinder (axis z, as every jcfpm and Yade cylinder is made) is turned
a quarter turn about y through its centre, ``(x, y, z) -> (z, y, -x)`` about the extent
centre, so its axis lies along x and the load acts along z; the run file's positions
(``final/positions0``, ``final/positions``) are in this loading frame.  Diameter D and length L
[m]: the packing's ``diameter`` and ``height`` attributes, each one not given from the sphere
extent (L along the axis; D twice the largest ``rho + r`` about the extent centre).  The packing
must say it is a cylinder (``shape``; a Yade text packing: ``jcfpm simulate --shape cylinder``);
a box packing is refused.

Platens (:mod:`jcfpm.core.walls`): two rigid planes normal to z, touching the lowest and the
highest sphere at the start (``z_min = min(z - r)``, ``z_max = max(z + r)``), each moving
toward the other at ``strain_rate * D / 2`` from the first step, the spheres at rest; the
sphere-platen contact has the sphere's stiffness (``kn = E R``, ``ks = nu E R``: Yade's
wall contact, a wall of the sphere's material) and Coulomb friction ``platen_friction_deg``;
it carries no tension.  Bearing strips (ASTM C496's plywood strips, 25 mm wide on the 150 mm
cylinder: ``bearing_width`` = b/D, default 1/6): a bare rigid plane on the rough surface of a
sphere packing touches only its few highest spheres (measured: 2-4 on the 20 mm test
cylinder, which then splits at a third of its direct tensile strength), not the line
of the analytic solution; a strip conforms to the surface.  Here each sphere of the strip
(centre within b/2 of the loaded generator, its top not covered in plan by another sphere)
gets a seat on the platen equal to its gap to the platen plane at the start
(:mod:`jcfpm.core.walls`), so the whole strip touches stress-free from the first step and
carries the load along the full length; every other sphere meets the bare plane.

Measured (positive in this scene's loading sense):

- load ``P`` [N]: the mean of the two platens' reactions along z (history ``load``,
  ``load_bottom``, ``load_top``; ``platen_contacts``: spheres touching a platen);
- stress: the splitting stress ``sigma_sp = 2 P / (pi L D)`` [Pa] (ASTM C496), i.e. the
  stress area is ``pi L D / 2``; its peak is ``splitting_strength`` (= ``peak_stress``);
- strain: the platen closure over the diameter, ``(total platen travel) / D`` [-], which is
  ``strain_rate * time`` (``gauge_length`` = D), so the loading work ``A h0 sigma d eps`` is
  ``P d(closure)``;
- the Love-Weber stress of a central box (the central half of the length, a square of side
  ``D / 4`` in the cross-section: :data:`CENTRE_HALF`), ``lw_stress_*`` compression
  positive as in :mod:`jcfpm.scenes.measure`, with ``centre_tension = -lw_stress_yy`` (the
  horizontal stress across the loaded plane, tension positive) and ``centre_compression =
  lw_stress_zz``.  The elastic disc under two opposite line loads (Hertz 1883; Timoshenko &
  Goodier, the disc compressed along a diameter) has at its centre a horizontal tension
  ``2 P / (pi L D)`` and a vertical compression ``6 P / (pi L D)``; averaged over the central
  square these are ``0.913`` and ``0.970`` times that (:func:`disc_centre_average`), recorded
  as ``centre_tension_analytic`` and ``centre_compression_analytic``, against the measured
  ``centre_tension_ratio`` (``centre_tension / sigma_sp``) and ``centre_compression_ratio``
  (``centre_compression / (3 sigma_sp)``), each the median over the samples between 10 % and
  50 % of the peak.  The centre cracks where its tension is largest: ``centre_crack_stress``
  [Pa] is the splitting stress then (up to the peak), ``centre_crack_fraction`` its fraction
  of the peak (a crack that grows stably to the peak leaves it below 1).

Stop rule: the post-peak drop (below ``stop_fraction`` of the peak), as in the other scenes,
or ``max_strain`` (closure / D).  Default rate :data:`BrazilianSplitting.DEFAULT_STRAIN_RATE`
(see docs/scenes.md for its rate study).
"""
from __future__ import annotations

import math

import numpy as np

from scipy.spatial import cKDTree

from ..core import walls
from ..io import InputError
from ..core.paramtable import Param
from .base import LoadTest
from .measure import FROM_EXTENT, FROM_PACKING, love_weber, specimen_shape

#: half-size of the central measurement square, as a fraction of D (a square of side D/4)
CENTRE_HALF = 0.125

LW_KEYS = ("lw_stress_xx", "lw_stress_yy", "lw_stress_zz", "lw_stress_xy", "lw_stress_yz", "lw_stress_zx")


def lay_on_side(positions, radii):
    """The packing turned a quarter turn about y through its extent centre: ``(x, y, z) -> (z, y, -x)``
    (the cylinder's axis z becomes x; the load acts along z).  (n, 3) [m]."""
    lo = np.min(positions - radii[:, None], axis=0)
    hi = np.max(positions + radii[:, None], axis=0)
    c = 0.5 * (lo + hi)
    out = np.empty_like(positions)
    out[:, 0] = c[0] + (positions[:, 2] - c[2])
    out[:, 1] = positions[:, 1]
    out[:, 2] = c[2] - (positions[:, 0] - c[0])
    return out


def specimen_size(pos, radii, attrs):
    """``(D, L, note)`` [m] of the cylinder laid along x (``pos`` in the loading frame): the packing's
    ``diameter`` and ``height`` attributes, each one not given from the sphere extent.  The shape is
    required (``attrs['shape']``, :func:`jcfpm.scenes.measure.specimen_shape`) and must be a cylinder;
    ``note`` names where the shape, D and L came from (jcfpm simulate's options, the packing
    attributes or the sphere extent)."""
    shape = specimen_shape(attrs, "scene = 'brazilian'")
    if shape != "cylinder":
        raise InputError(f"scene = 'brazilian': the splitting test needs a cylinder packing; this one is a {shape}")
    if "height" in attrs:
        length, l_from = float(attrs["height"]), attrs.get("height_from", FROM_PACKING)
    else:
        length, l_from = float(np.max(pos[:, 0] + radii) - np.min(pos[:, 0] - radii)), FROM_EXTENT
    if "diameter" in attrs:
        d, d_from = float(attrs["diameter"]), attrs.get("diameter_from", FROM_PACKING)
    else:
        lo = np.min(pos[:, 1:] - radii[:, None], axis=0)
        hi = np.max(pos[:, 1:] + radii[:, None], axis=0)
        c = 0.5 * (lo + hi)
        d, d_from = 2.0 * float(np.max(np.hypot(pos[:, 1] - c[0], pos[:, 2] - c[1]) + radii)), FROM_EXTENT
    return d, length, f"shape from {attrs.get('shape_from', FROM_PACKING)}, D from {d_from}, L from {l_from}"


def disc_centre_average(half=CENTRE_HALF, n=400):
    """Average over the central square ``|y|, |z| <= half D`` of the elastic disc's horizontal
    tension and vertical compression under two opposite line loads P along z (Hertz; plane
    stress and plane strain alike), in units of ``2 P / (pi L D)`` and ``6 P / (pi L D)``:
    ``(k_t, k_c)`` [-], both 1 at the centre.  Midpoint rule on ``n x n`` points."""
    r = 0.5  # D = 1
    g = (np.arange(n) + 0.5) / n * 2.0 * half - half
    y, z = np.meshgrid(g, g)
    r1 = y * y + (r - z) ** 2
    r2 = y * y + (r + z) ** 2
    s_h = 1.0 - y * y * ((r - z) / r1 ** 2 + (r + z) / r2 ** 2)
    s_v = 1.0 - ((r - z) ** 3 / r1 ** 2 + (r + z) ** 3 / r2 ** 2)
    return float(s_h.mean()), float(-s_v.mean() / 3.0)


def strip_seats(pos, radii, plane, side, centre_y, half_width):
    """``(seat [m] (n,), strip (n,) bool)`` on the platen ``z = plane`` above (``side`` +1) or below
    (-1) the specimen: for each sphere of the bearing strip, its gap to the plane; 0 elsewhere.  The strip: the
    spheres whose centre lies within ``half_width`` [m] of ``y = centre_y`` on that side and
    whose top (the point of the sphere nearest the plane) no other sphere covers in plan."""
    seat = np.zeros(len(radii))
    strip_mask = np.zeros(len(radii), dtype=bool)
    if half_width <= 0.0:
        return seat, strip_mask
    top = side * pos[:, 2] + radii  # height of each sphere's top toward the platen
    cz = 0.5 * (float(np.min(pos[:, 2] - radii)) + float(np.max(pos[:, 2] + radii)))
    near = np.flatnonzero(side * (pos[:, 2] - cz) > 0.0)  # the platen's half of the specimen
    strip = near[np.abs(pos[near, 1] - centre_y) <= half_width]
    if len(strip) == 0:
        return seat, strip_mask
    tree = cKDTree(pos[near, :2])
    rmax = float(radii.max())
    for i in strip:
        j = near[tree.query_ball_point(pos[i, :2], rmax)]
        rho2 = np.sum((pos[j, :2] - pos[i, :2]) ** 2, axis=1)
        cover = rho2 < radii[j] ** 2
        cover &= j != i
        h = side * pos[j[cover], 2] + np.sqrt(radii[j[cover]] ** 2 - rho2[cover])
        if not np.any(h > top[i]):
            seat[i] = max(side * plane - top[i], 0.0)
            strip_mask[i] = True
    return seat, strip_mask


class CentralBox:
    """The central measurement box of :func:`jcfpm.scenes.measure.love_weber` (its box mode)."""

    def __init__(self, centre, half):
        self.centre = np.asarray(centre, dtype=np.float64)
        self.half = np.asarray(half, dtype=np.float64)
        self.rad = 0.0
        self.box = True
        self.volume = float(np.prod(2.0 * self.half))


class BrazilianSplitting(LoadTest):
    NAME = "brazilian"
    PEAK_NAME = "splitting_strength"
    PEAK_LABEL = "f_sp (splitting)"
    STRAIN_LABEL = "closure/D"     # platen travel over the diameter, not a material strain
    MODULUS_LABEL = None           # the slope of f_sp against closure/D is not a modulus
    DEFAULT_STRAIN_RATE = 0.3
    PARAMS = {"platen_friction_deg": Param(34.25, float, "deg",
                                           "friction angle of the brazilian scene's sphere-platen contacts "
                                           "(default: the bond friction angle of Table 4.4)",
                                           0.0, False, 90.0, True),
              "bearing_width": Param(1.0 / 6.0, float, "-",
                                     "width of the brazilian scene's bearing strips over the diameter, b/D "
                                     "(ASTM C496: 25 mm on 150 mm; 0 = bare platens)", 0.0, False, 1.0, True)}
    EXTRA_HISTORY = ("load", "load_bottom", "load_top", "platen_contacts") + LW_KEYS + (
        "centre_tension", "centre_compression")
    HISTORY_UNITS = {"load": "N", "load_bottom": "N", "load_top": "N", **{k: "Pa" for k in LW_KEYS},
                     "centre_tension": "Pa", "centre_compression": "Pa"}
    SCENE_SCALARS = ("diameter", "length", "size_note", "v_half", "n_strip_bottom", "n_strip_top")

    def __init__(self, positions, radii, params, attrs=None, clump_id=None):
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        radii = np.ascontiguousarray(radii, dtype=np.float64)
        super().__init__(lay_on_side(positions, radii), radii, params, attrs, clump_id=clump_id)

    def setup(self, positions, radii):
        sc = self.sc
        self.diameter, self.length, self.size_note = specimen_size(positions, radii, self.attrs)
        self.area = math.pi * self.length * self.diameter / 2.0
        self.area_note = f"pi L D / 2 (ASTM C496 2P/(pi L D); L, D: {self.size_note})"
        self.h0 = self.diameter
        self.v_half = self.strain_rate * self.diameter / 2.0
        z_lo = float(np.min(positions[:, 2] - radii))
        z_hi = float(np.max(positions[:, 2] + radii))
        cx, cy = 0.5 * (np.min(positions[:, :2] - radii[:, None], axis=0)
                        + np.max(positions[:, :2] + radii[:, None], axis=0))
        hw = 0.5 * self.params["bearing_width"] * self.diameter
        (s_lo, m_lo), (s_hi, m_hi) = (strip_seats(positions, radii, z_lo, -1.0, cy, hw),
                                      strip_seats(positions, radii, z_hi, 1.0, cy, hw))
        seat = np.stack([s_lo, s_hi])
        self.n_strip_bottom, self.n_strip_top = int(m_lo.sum()), int(m_hi.sum())
        walls.set_walls(sc, normals=[[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]],
                        origins=[[cx, cy, z_lo], [cx, cy, z_hi]],
                        velocities=[[0.0, 0.0, self.v_half], [0.0, 0.0, -self.v_half]],
                        friction_deg=self.params["platen_friction_deg"], seat=seat[:, sc.order])
        self.restore()

    def restore(self):
        """The central box, from the initial positions (also after a resume)."""
        sc = self.sc
        p0 = self.pos0[sc.order]
        lo = np.min(p0 - sc.radius[:, None], axis=0)
        hi = np.max(p0 + sc.radius[:, None], axis=0)
        a = CENTRE_HALF * self.diameter
        self.central = CentralBox(0.5 * (lo + hi), [0.25 * self.length, a, a])

    def loads(self):
        """(bottom, top) platen reactions along z [N], positive when they compress the specimen."""
        fw = self.sc.wall_force
        return -float(fw[0, 2]), float(fw[1, 2])

    def stress(self):
        """The splitting stress 2P/(pi L D) [Pa], P the mean platen reaction."""
        lb, lt = self.loads()
        return 0.5 * (lb + lt) / self.area

    def strain(self):
        """Platen closure / D [-]."""
        sc = self.sc
        closing = float(np.sum(sc.wall_velocity * sc.wall_normal))  # both platens' speeds toward each other
        return closing * (sc.step * sc.dt) / self.diameter

    def sample_extra(self):
        sc = self.sc
        lb, lt = self.loads()
        row = {"load": 0.5 * (lb + lt), "load_bottom": lb, "load_top": lt,
               "platen_contacts": int(np.sum(sc.wall_touching))}
        s, _ = love_weber(sc, self.central)
        row.update(zip(LW_KEYS, s))
        row["centre_tension"] = -s[1]
        row["centre_compression"] = s[2]
        return row

    def result_attrs(self):
        h = {k: np.asarray(v, dtype=float) for k, v in self.hist.items()}
        kt, kc = disc_centre_average()
        ratio_t = ratio_c = crack = math.nan
        if len(h["stress"]):
            k = int(np.argmax(h["stress"]))
            peak = h["stress"][k]
            sel = (np.arange(len(h["stress"])) <= k) & (h["stress"] >= 0.1 * peak) & (h["stress"] <= 0.5 * peak)
            if peak > 0 and sel.any():
                ratio_t = float(np.median(h["centre_tension"][sel] / h["stress"][sel]))
                ratio_c = float(np.median(h["centre_compression"][sel] / (3.0 * h["stress"][sel])))
            crack = float(h["stress"][int(np.argmax(h["centre_tension"][: k + 1]))])
        peak = float(np.max(h["stress"])) if len(h["stress"]) else math.nan
        return dict(specimen_diameter=self.diameter, specimen_length=self.length, specimen_size_from=self.size_note,
                    specimen_axis="x (the packing's z axis turned about y: (x, y, z) -> (z, y, -x))",
                    loading_axis="z", platen_speed=self.v_half, bearing_width=float(self.params["bearing_width"]),
                    n_strip_bottom=self.n_strip_bottom, n_strip_top=self.n_strip_top,
                    platen_friction_deg=float(self.params["platen_friction_deg"]), peak_load=peak * self.area,
                    centre_tension_ratio=ratio_t, centre_compression_ratio=ratio_c, centre_crack_stress=crack,
                    centre_crack_fraction=crack / peak if peak > 0 else math.nan,
                    centre_tension_analytic=kt, centre_compression_analytic=kc, lw_volume=self.central.volume)
