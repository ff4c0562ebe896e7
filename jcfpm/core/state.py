"""Scene state: struct-of-arrays for spheres and interactions, and bond setup.

Spheres (n of them): ``pos`` (n,3) [m], ``vel`` (n,3) [m/s], ``angvel`` (n,3) [rad/s],
``radius`` (n,) [m], ``mass`` = rho 4/3 pi R^3 [kg], ``inertia`` = 0.4 m R^2 [kg m^2].
Spheres are stored in a spatial (cell) order for memory locality; ``order[i]`` is
the index in the input packing of stored sphere ``i``.

Interactions (capacity m, ``n_act`` used): pair ``ia < ib`` (int32), ``state`` (0
erased, 1 bond, 2 frictional), ``init_d`` [m], ``dmax`` [m] (largest softening
opening), ``shear`` (m,3) [N], ``normal`` (m,3) [-], and the last evaluated force on b
``force`` (m,3) [N] with the penetration ``pen`` [m].  Stiffness ``kn``, ``ks`` [N/m]
and strengths follow from the radii (one material) and are available as properties
for inspection.  The first ``n_bonds``
slots are the bonds made at step 0 (thesis eq. 4.3: distance <= gamma (Ra+Rb)); they
never move, so ``broken_mode`` / ``broken_step`` (n_bonds,) record each bond's fate.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from . import contact
from .engine import GROW, REBUILD, run_steps
from .integrate import add_tail_forces, build_csr, gather_forces


def pairs_within(pos, radius, factor, margin=0.0, chunk=1 << 20):
    """Pairs (p, 2) int64, i < j, sorted, with |xj-xi| <= factor (Ri+Rj) + margin.

    Memory-lean: the distance filter runs in chunks (it is skipped when every pair that
    scipy returns qualifies: equal radii and no margin), and the sort uses one int64 key.
    """
    n = len(radius)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    rmax = float(radius.max())
    tree = cKDTree(pos)
    pairs = np.asarray(tree.query_pairs(r=factor * 2.0 * rmax + margin, output_type="ndarray"), dtype=np.int64)
    del tree
    if len(pairs) == 0:
        return pairs.reshape(0, 2)
    if margin != 0.0 or float(radius.min()) != rmax:
        keep = np.empty(len(pairs), dtype=bool)
        for s in range(0, len(pairs), chunk):
            a, b = pairs[s:s + chunk, 0], pairs[s:s + chunk, 1]
            d2 = np.sum((pos[b] - pos[a]) ** 2, axis=1)
            lim = factor * (radius[a] + radius[b]) + margin
            keep[s:s + chunk] = d2 <= lim * lim
        pairs = pairs[keep]
    pairs.sort(axis=1)
    key = pairs[:, 0] * n + pairs[:, 1]
    return np.ascontiguousarray(pairs[np.argsort(key, kind="stable")])


def spatial_order(pos, cell):
    """Permutation that sorts spheres by cell (z, then y, then x) for memory locality."""
    c = np.floor((pos - pos.min(axis=0)) / cell).astype(np.int64)
    return np.lexsort((c[:, 0], c[:, 1], c[:, 2]))


class Scene:
    """All arrays of one simulation (see the module docstring for names and units)."""

    def __init__(self, positions, radii, params, spatial_sort=True):
        positions = np.asarray(positions, dtype=np.float64)
        radii = np.asarray(radii, dtype=np.float64)
        n = len(radii)
        self.params = params
        if spatial_sort and n > 1:
            order = spatial_order(positions, 2.0 * float(radii.max()))
        else:
            order = np.arange(n)
        self.order = order.astype(np.int64)
        self.n = n
        self.pos = np.ascontiguousarray(positions[order])
        self.radius = np.ascontiguousarray(radii[order])
        self.vel = np.zeros((n, 3))
        self.angvel = np.zeros((n, 3))
        rho = params["density"]
        self.mass = rho * 4.0 / 3.0 * math.pi * self.radius ** 3
        self.inertia = 0.4 * self.mass * self.radius ** 2
        self.fixed_z = np.zeros(n, dtype=np.uint8)
        self.f = np.zeros((n, 3))
        self.t = np.zeros((n, 3))
        self.dt = params["dt_safety"] * float(np.min(self.radius * math.sqrt(rho / params["young"])))
        self.tan_b = math.tan(math.radians(params["friction_deg"]))
        self.tan_c = math.tan(math.radians(params["residual_friction_deg"]))
        self._make_bonds()

    # ------------------------------------------------------------------ bonds
    def _make_bonds(self):
        p = self.params
        pairs = pairs_within(self.pos, self.radius, p["gamma"])
        nb = len(pairs)
        self.n_bonds = nb
        cap = nb + max(self.n // 10, 64)  # room for new contacts; grown on demand
        self._alloc(cap)
        self.ia[:nb] = pairs[:, 0]
        self.ib[:nb] = pairs[:, 1]
        del pairs
        self.state[:nb] = contact.BONDED
        chunk = 1 << 18  # temporaries in chunks: the peak memory is the arrays themselves
        for s in range(0, nb, chunk):
            e = min(s + chunk, nb)
            a, b = self.ia[s:e], self.ib[s:e]
            dvec = self.pos[b] - self.pos[a]
            dist = np.sqrt(np.sum(dvec ** 2, axis=1))
            self.init_d[s:e] = self.radius[a] + self.radius[b] - dist
            self.normal[s:e] = dvec / dist[:, None]
        self.n_act = nb
        self.broken_mode = np.zeros(nb, dtype=np.int8)
        self.broken_step = np.full(nb, -1, dtype=np.int32)
        self.rebuild_csr()

    def _alloc(self, cap):
        self.ia = np.zeros(cap, dtype=np.int32)
        self.ib = np.zeros(cap, dtype=np.int32)
        self.state = np.zeros(cap, dtype=np.int8)
        for name in ("init_d", "dmax", "pen"):
            setattr(self, name, np.zeros(cap))
        for name in ("shear", "normal", "force"):
            setattr(self, name, np.zeros((cap, 3)))

    INTER_ARRAYS = ("ia", "ib", "state", "init_d", "dmax", "pen", "shear", "normal", "force")

    @property
    def kn(self):
        """Normal stiffness of interactions 0..n_act-1 [N/m] (eq. 4.4)."""
        ra, rb = self.radius[self.ia[: self.n_act]], self.radius[self.ib[: self.n_act]]
        return 2.0 * self.params["young"] * ra * rb / (ra + rb)

    @property
    def ks(self):
        """Shear stiffness [N/m] (eq. 4.5, one material: nu kn)."""
        return self.params["poisson"] * self.kn

    def grow(self, need):
        """Enlarge the interaction capacity to at least ``need`` slots."""
        cap = max(need, int(1.5 * len(self.ia)))
        for name in self.INTER_ARRAYS:
            old = getattr(self, name)
            new = np.zeros((cap,) + old.shape[1:], dtype=old.dtype)
            new[: self.n_act] = old[: self.n_act]
            setattr(self, name, new)

    def compact(self):
        """Drop erased interactions past the bond slots (keeping order)."""
        n_act, nb = self.n_act, self.n_bonds
        tail = np.arange(nb, n_act)
        keep_tail = tail[self.state[nb:n_act] != contact.DEAD]
        m = nb + len(keep_tail)
        if m == n_act:
            return
        for name in self.INTER_ARRAYS:
            arr = getattr(self, name)
            arr[nb:m] = arr[keep_tail]
            arr[m:n_act] = 0
        self.n_act = m

    def rebuild_csr(self):
        self.ptr, self.ent = build_csr(self.n, self.n_act, self.ia, self.ib)
        self.n_csr = self.n_act

    # ------------------------------------------------------------------ neighbours
    def rebuild_candidates(self, margin):
        """Verlet list of pairs within Ra+Rb+margin, linked to their live interaction."""
        self.compact()
        self.rebuild_csr()
        cand = pairs_within(self.pos, self.radius, 1.0, margin)
        self.cand_a = np.ascontiguousarray(cand[:, 0], dtype=np.int32)
        self.cand_b = np.ascontiguousarray(cand[:, 1], dtype=np.int32)
        n = self.n
        keys_c = self.cand_a.astype(np.int64) * n + self.cand_b
        live = np.flatnonzero(self.state[: self.n_act] != contact.DEAD)
        keys_i = self.ia[live].astype(np.int64) * n + self.ib[live]
        srt = np.argsort(keys_i, kind="stable")
        keys_sorted = keys_i[srt]
        link = np.full(len(keys_c), -1, dtype=np.int64)
        if len(keys_sorted):
            loc = np.minimum(np.searchsorted(keys_sorted, keys_c), len(keys_sorted) - 1)
            found = keys_sorted[loc] == keys_c
            link[found] = live[srt[loc[found]]]
        self.cand_link = link
        self.flag = np.zeros(len(keys_c), dtype=np.uint8)
        self.pos_ref = self.pos.copy()
        self.disp2 = np.zeros(n)

    # ------------------------------------------------------------------ time stepping
    def prepare(self, margin):
        """Build the neighbour list with Verlet margin ``margin`` [m]; call before :meth:`advance`."""
        self.margin = margin
        self.step = 0
        self.n_rebuild = 0
        self.rebuild_candidates(margin)

    def _run(self, n_steps, damping):
        p = self.params
        return run_steps(n_steps, self.step, self.n_act, self.n_bonds, self.n_csr,
                         self.ia, self.ib, self.state, self.init_d, self.dmax, self.shear, self.normal,
                         self.force, self.pen, self.broken_mode, self.broken_step, self.ptr, self.ent,
                         self.cand_a, self.cand_b, self.cand_link, self.flag,
                         self.pos, self.vel, self.angvel, self.radius, self.mass, self.inertia,
                         self.fixed_z, self.f, self.t, self.pos_ref, self.disp2,
                         self.dt, damping, p["young"], p["poisson"], p["tensile_strength"], p["cohesion"],
                         self.tan_b, self.tan_c, p["softening"], (0.5 * self.margin) ** 2)

    def advance(self, n_steps, damping=None):
        """Advance exactly ``n_steps`` time steps (rebuilding neighbours and growing arrays as needed)."""
        damping = self.params["damping"] if damping is None else damping
        left = n_steps
        while left > 0:
            done, code, n_act = self._run(left, damping)
            self.n_act = n_act
            self.step += done
            left -= done
            if code == GROW:
                self.grow(self.n_act + len(self.cand_a))
            elif code == REBUILD:
                self.rebuild_candidates(self.margin)
                self.n_rebuild += 1

    def compute_forces(self, step=0):
        """Evaluate the contact law and sphere forces ``f``, torques ``t`` at the current
        state without moving anything (note: updates the interactions' own state)."""
        p = self.params
        contact.interaction_forces(self.n_act, self.ia, self.ib, self.state, self.init_d, self.dmax,
                                   self.shear, self.normal, self.pos, self.vel, self.angvel, self.radius,
                                   self.dt, p["young"], p["poisson"], p["tensile_strength"], p["cohesion"],
                                   self.tan_b, self.tan_c, p["softening"], step, self.n_bonds,
                                   self.broken_mode, self.broken_step, self.force, self.pen)
        gather_forces(self.n, self.ptr, self.ent, self.force, self.normal, self.pen, self.radius, self.f, self.t)
        if self.n_act > self.n_csr:
            add_tail_forces(self.n_csr, self.n_act, self.ia, self.ib, self.force, self.normal, self.pen,
                            self.radius, self.f, self.t)

    def warm_up(self):
        """Compile the kernels (or load them from numba's cache) without advancing."""
        self._run(0, 0.0)
        self.elastic_energy()

    # ------------------------------------------------------------------ checkpoints
    STATE_SCALARS = ("n", "n_bonds", "n_act", "n_csr", "dt", "tan_b", "tan_c", "margin", "step", "n_rebuild")

    def checkpoint_state(self):
        """All arrays and scalars of the scene: ``(arrays, scalars)`` (see :meth:`from_checkpoint_state`)."""
        arrays = {k: v for k, v in vars(self).items() if isinstance(v, np.ndarray)}
        scalars = {k: getattr(self, k) for k in self.STATE_SCALARS}
        return arrays, scalars

    @classmethod
    def from_checkpoint_state(cls, arrays, scalars, params):
        """The scene exactly as :meth:`checkpoint_state` saw it."""
        self = cls.__new__(cls)
        self.params = params
        for k, v in arrays.items():
            setattr(self, k, np.ascontiguousarray(v))
        for k in cls.STATE_SCALARS:
            v = scalars[k]
            setattr(self, k, int(v) if isinstance(v, (np.integer, int)) else float(v))
        return self

    # ------------------------------------------------------------------ summaries
    def coordination(self):
        """Bonds per particle (2 * bonds / n) at creation."""
        return 2.0 * self.n_bonds / max(self.n, 1)

    def kinetic_energy(self):
        """Translational + rotational kinetic energy [J]."""
        return float(0.5 * np.sum(self.mass * np.sum(self.vel ** 2, axis=1))
                     + 0.5 * np.sum(self.inertia * np.sum(self.angvel ** 2, axis=1)))

    def elastic_energy(self):
        """Elastic energy stored in live interactions, normal + shear [J] (kernel: contact.elastic_energy)."""
        return float(contact.elastic_energy(self.n_act, self.ia, self.ib, self.state, self.init_d, self.shear,
                                            self.pos, self.radius, self.params["young"], self.params["poisson"]))

    def broken_counts(self):
        bm = self.broken_mode
        return int(np.count_nonzero(bm == contact.MODE_TENSILE)), int(np.count_nonzero(bm == contact.MODE_SHEAR))
