"""Scene state: struct-of-arrays for spheres, boundary and interactions; the Python step loop.

Spheres (n of them): ``pos`` (n,3) [m], ``vel`` (n,3) [m/s], ``angvel`` (n,3) [rad/s],
``radius`` (n,) [m], ``mass`` = rho 4/3 pi R^3 [kg], ``inertia`` = 0.4 m R^2 [kg m^2].
Spheres are stored in a spatial (cell) order for memory locality; ``order[i]`` is
the index in the input packing of stored sphere ``i``.

Boundary (set by the test scene, read by the integrator): ``fixed`` (n,6) uint8, a
degree of freedom whose acceleration is blocked (x, y, z, then rotations about x, y, z),
and ``f_ext`` (n,3) [N], external forces added when ``has_ext`` is set; rigid walls moving at a
set velocity (``wall_*`` arrays, empty without walls: :mod:`jcfpm.core.walls`).

Interactions (capacity m, ``n_act`` used): the arrays the contact law declares
(``law.INTER_ARRAYS``; every law has the pair ``ia < ib`` (int32), ``state`` (0 erased),
``normal`` (m,3) [-], and the last force on b in its normal and tangential parts, ``fn`` [N] (along
``normal``) and ``shear`` (m,3) [N], with the penetration ``pen`` [m]: :meth:`Scene.contact_force`).
The ``n_bonds`` bonds are made at step 0 (pairs within ``law.bond_range`` (Ra+Rb), thesis
eq. 4.3) in bond order into the first slots; ``broken_mode`` / ``broken_step`` (n_bonds,) record
each bond's fate by bond index.  A neighbour-list rebuild drops the erased slots, the broken bonds'
too (:meth:`Scene.compact`: the law's chunks stay dense on a cracked specimen; between rebuilds
:meth:`Scene.drop_erased` once many are erased), keeping the order,
so the bonds still in place are the first ``n_bond_slots`` slots and ``bond_of[k]`` is the bond
index of slot ``k < n_bond_slots`` (increasing in ``k``).  The crack log holds one row per broken
bond, in the order they broke (step, then bond index): ``crack_bond`` (bond index), ``crack_a``,
``crack_b`` (its spheres), ``crack_point`` (3,) [m], ``crack_normal`` (3,) [-] and ``crack_energy``
[J] (written by the law), ``n_cracks[0]`` rows used; :meth:`Scene.crack_log` gives them, and
:meth:`Scene.bond_pairs` every bond's spheres, from its slot or its crack row.
"""
from __future__ import annotations

import math

import numpy as np

from . import clumps, walls
from .integrate import bond_counts, build_csr, candidate_order, compact_rows, link_candidates, live_slots
from .neighbours import pairs_within, spatial_order

DEAD = 0  # the interaction state every law uses for an erased slot


class Scene:
    """All arrays of one simulation (see the module docstring for names and units)."""

    def __init__(self, positions, radii, params, law, spatial_sort=True, clump_id=None, clump_discretization=0):
        positions = np.asarray(positions, dtype=np.float64)
        radii = np.asarray(radii, dtype=np.float64)
        n = len(radii)
        self.params = params
        self.law = law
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
        self.fixed = np.zeros((n, 6), dtype=np.uint8)
        self.f_ext = np.zeros((0, 3))  # allocated by enable_external_forces, for a scene that uses it
        self.has_ext = False
        self.f = np.zeros((n, 3))
        self.t = np.zeros((n, 3))
        self.dt = params["dt_safety"] * float(np.min(self.radius * math.sqrt(rho / params["young"])))
        self.mat = self.law.material(params)
        walls.no_walls(self)  # a scene that has rigid walls sets them (jcfpm.core.walls.set_walls)
        if clump_id is None:
            clumps.no_clumps(self)
        else:  # rigid clusters of these spheres (jcfpm.core.clumps): before the bonds, which skip a clump's own pairs
            ids = clumps.check_clump_ids(clump_id, n)
            clumps.set_clumps(self, ids[order], clump_discretization)
        self._make_bonds()

    # ------------------------------------------------------------------ bonds
    def _make_bonds(self):
        pairs = clumps.exclude_pairs(pairs_within(self.pos, self.radius, self.law.bond_range(self.params)),
                                     self.clump_of)
        nb = len(pairs)
        self.n_bonds = nb
        self._alloc(nb + max(self.n // 10, 64))  # room for new contacts; grown on demand
        self.law.make_bonds(self, pairs)
        del pairs
        self.n_act = nb
        self.n_bond_slots = nb
        self.bond_of = np.arange(nb, dtype=np.int32)
        self.broken_mode = np.zeros(nb, dtype=np.int8)
        self.broken_step = np.full(nb, -1, dtype=np.int32)
        self._alloc_cracks()
        self.rebuild_csr()

    def _alloc_cracks(self, cap=None):
        """The crack log the law appends to when a bond breaks (module docstring): room for ``cap`` rows
        (default: a sixteenth of the bonds, at least 256), grown on demand (:meth:`grow_crack_log`).
        Single precision (7 digits: 3 nm on a 5 cm specimen): outputs only, nothing in the motion reads
        them.  A log of the broken bonds rather than a record per bond: 32 bytes per crack, against 28
        bytes per bond kept for every bond."""
        cap = max(256, self.n_bonds // 16) if cap is None else cap
        self.n_cracks = np.zeros(1, dtype=np.int64)
        self.crack_bond = np.zeros(cap, dtype=np.int32)
        self.crack_a = np.zeros(cap, dtype=np.int32)
        self.crack_b = np.zeros(cap, dtype=np.int32)
        self.crack_point = np.zeros((cap, 3), dtype=np.float32)
        self.crack_normal = np.zeros((cap, 3), dtype=np.float32)
        self.crack_energy = np.zeros(cap, dtype=np.float32)

    CRACK_LOG = ("crack_bond", "crack_point", "crack_normal", "crack_energy")
    #: the log's other columns: the broken bond's spheres (stored order), for :meth:`crack_spheres`,
    #: :meth:`bond_counts` and :meth:`bond_pairs`
    CRACK_PAIRS = ("crack_a", "crack_b")

    def grow_crack_log(self, need):
        """Room for at least ``need`` rows in the crack log (rows kept)."""
        cap = max(int(need), 2 * len(self.crack_bond))
        m = int(self.n_cracks[0])
        for name in self.CRACK_LOG + self.CRACK_PAIRS:
            old = getattr(self, name)
            new = np.zeros((cap,) + old.shape[1:], dtype=old.dtype)
            new[:m] = old[:m]
            setattr(self, name, new)

    def crack_log(self):
        """The rows of the crack log used so far: ``(bond (m,) int32, point (m,3) [m], normal (m,3) [-],
        energy (m,) [J])``, single precision, in the order the bonds broke (views, not copies)."""
        m = int(self.n_cracks[0])
        return tuple(getattr(self, name)[:m] for name in self.CRACK_LOG)

    def crack_spheres(self):
        """The spheres (stored order) of the crack log's rows used so far: ``(a (m,), b (m,))`` int32
        (views), row for row with :meth:`crack_log`."""
        m = int(self.n_cracks[0])
        return self.crack_a[:m], self.crack_b[:m]

    def bond_counts(self):
        """Per sphere, stored order, (n,) int32 each: ``(bonds at step 0, broken in tension, broken in
        shear)``, counted without a temporary per bond (the output of a large run)."""
        return bond_counts(self.n, self.n_bond_slots, self.ia, self.ib, self.bond_of, self.broken_mode,
                           int(self.n_cracks[0]), self.crack_bond, self.crack_a, self.crack_b)

    def bond_pairs(self):
        """``(a, b)``, (n_bonds,) int32 each: the spheres (stored order) of every step-0 bond, from its
        slot while it is in place, from its crack row once broken (a bond leaves its slot only
        erased, and only a recorded rupture erases a bond)."""
        a = np.full(self.n_bonds, -1, dtype=np.int32)
        b = np.full(self.n_bonds, -1, dtype=np.int32)
        m, nbs = int(self.n_cracks[0]), self.n_bond_slots
        a[self.crack_bond[:m]] = self.crack_a[:m]
        b[self.crack_bond[:m]] = self.crack_b[:m]
        a[self.bond_of[:nbs]] = self.ia[:nbs]
        b[self.bond_of[:nbs]] = self.ib[:nbs]
        if self.n_bonds and a.min() < 0:
            raise RuntimeError("bond_pairs: a bond is neither in its slot nor in the crack log")
        return a, b

    def _alloc(self, cap):
        unused = set(getattr(self.law, "unused_arrays", lambda p: ())(self.params))
        for name, (shape, dtype) in self.law.INTER_ARRAYS.items():
            setattr(self, name, np.zeros((0 if name in unused else cap,) + shape, dtype=dtype))

    def enable_external_forces(self):
        """Allocate ``f_ext`` (n, 3) [N] (zero) and switch it on: the integrator adds it from now on."""
        if self.f_ext.shape[0] != self.n:
            self.f_ext = np.zeros((self.n, 3))
        self.has_ext = True

    @property
    def kn(self):
        """Normal stiffness of interactions 0..n_act-1 [N/m] (the law's ``stiffness``; JCFPM: eq. 4.4)."""
        ra, rb = self.radius[self.ia[: self.n_act]], self.radius[self.ib[: self.n_act]]
        return self.law.stiffness(self.mat, ra, rb)[0]

    @property
    def ks(self):
        """Shear stiffness of interactions 0..n_act-1 [N/m] (the law's ``stiffness``; JCFPM: eq. 4.5)."""
        ra, rb = self.radius[self.ia[: self.n_act]], self.radius[self.ib[: self.n_act]]
        return self.law.stiffness(self.mat, ra, rb)[1]

    def contact_force(self, k=None):
        """Force on sphere b of interactions ``k`` (default: slots ``0..n_act-1``) [N], (len, 3):
        ``fn normal + shear``, as the reduction sums it (0 on an erased slot)."""
        k = slice(0, self.n_act) if k is None else k
        return self.fn[k][:, None] * self.normal[k] + self.shear[k]

    def grow(self, need):
        """Enlarge the interaction capacity to at least ``need`` slots."""
        cap = max(need, int(1.5 * len(self.ia)))
        for name in self.law.INTER_ARRAYS:
            old = getattr(self, name)
            if len(old) == 0:  # an array these parameters never use stays empty
                continue
            new = np.zeros((cap,) + old.shape[1:], dtype=old.dtype)
            new[: self.n_act] = old[: self.n_act]
            setattr(self, name, new)

    def compact(self, keep_bonds=False):
        """Drop the erased interactions, keeping the order of the others (run at every neighbour-list
        rebuild).  The broken bonds' slots go too, so that the law's chunks of a cracked specimen
        stay dense (its vectorised in-place path instead of gathering a half-live chunk); the bonds
        left keep their order, so ``bond_of`` maps their slots to their bonds and the reduction
        sums every sphere's forces in the same order as before (the same bits).  In place, no
        temporary of the arrays.  ``keep_bonds``: leave the bond slots where they are (the layout
        before, for checks)."""
        n_act, nbs = self.n_act, self.n_bond_slots
        keep = live_slots(n_act, self.state)
        if keep_bonds:
            keep = np.concatenate([np.arange(nbs, dtype=np.int32), keep[keep >= nbs]])
        m = len(keep)
        if m == n_act:
            return
        for name in self.law.INTER_ARRAYS:
            arr = getattr(self, name)
            if len(arr) == 0:
                continue
            compact_rows(arr.reshape(len(arr), -1), keep, n_act)
        n_kept = int(np.searchsorted(keep, nbs))  # bond slots kept, the first n_kept of keep
        compact_rows(self.bond_of.reshape(-1, 1), keep[:n_kept], nbs)
        self.n_bond_slots = n_kept
        self.n_act = m

    #: between rebuilds, :meth:`advance` drops the erased slots (:meth:`drop_erased`) once more than this
    #: share of the interactions is erased: the law's in-place path wants chunks 7/8 live
    DROP_ERASED_SHARE = 1.0 / 16.0

    def drop_erased(self):
        """:meth:`compact` between two rebuilds: the neighbour list kept, the CSR rebuilt and the
        candidates relinked to the moved slots.  The same bits: the interactions that were past the
        CSR (the reduction's tail, added in slot order after the CSR sums) join their spheres' CSR
        entries last, in the same order, with the same arithmetic."""
        self.compact()
        self.rebuild_csr()
        self.cand_link = link_candidates(self.cand_a, self.cand_b, self.ptr, self.ent, self.ia, self.ib, self.state)
        self.cand_order = candidate_order(self.cand_link, self.state)

    def rebuild_csr(self):
        self.ptr, self.ent = build_csr(self.n, self.n_act, self.ia, self.ib, self.state)
        self.n_csr = self.n_act

    # ------------------------------------------------------------------ neighbours
    def rebuild_candidates(self, margin):
        """Verlet list of pairs within Ra+Rb+margin, linked to their live interaction."""
        self.compact()
        self.rebuild_csr()
        cand = clumps.exclude_pairs(pairs_within(self.pos, self.radius, 1.0, margin), self.clump_of)
        self.cand_a = np.ascontiguousarray(cand[:, 0], dtype=np.int32)
        self.cand_b = np.ascontiguousarray(cand[:, 1], dtype=np.int32)
        del cand
        self.cand_link = link_candidates(self.cand_a, self.cand_b, self.ptr, self.ent, self.ia, self.ib, self.state)
        self.cand_order = candidate_order(self.cand_link, self.state)
        self.flag = np.zeros(len(self.cand_a), dtype=np.uint8)
        if getattr(self, "pos_ref", None) is not None and self.pos_ref.shape == self.pos.shape:
            np.copyto(self.pos_ref, self.pos)  # in place: no second copy of the positions at a rebuild
        else:
            self.pos_ref = self.pos.copy()
        walls.rebuild(self, margin)

    #: arrays only the stepping needs, rebuilt by :meth:`rebuild_candidates`
    NEIGHBOUR_ARRAYS = ("cand_a", "cand_b", "cand_link", "cand_order", "flag", "ptr", "ent", "pos_ref")

    def release_neighbour_list(self):
        """Free the neighbour list, the CSR and the rebuild reference (about 160 bytes a sphere) once
        the run is over, so that writing its output does not add to the peak memory; a later
        :meth:`advance` rebuilds them first."""
        for name in self.NEIGHBOUR_ARRAYS:
            if hasattr(self, name):
                delattr(self, name)

    def _ensure_neighbour_list(self):
        """Rebuild what :meth:`release_neighbour_list` freed (nothing to do otherwise, or before
        :meth:`prepare` has set the margin)."""
        if not hasattr(self, "cand_a") and hasattr(self, "margin"):
            self.rebuild_candidates(self.margin)

    # ------------------------------------------------------------------ time stepping
    def prepare(self, margin):
        """Build the neighbour list with Verlet margin ``margin`` [m]; call before :meth:`advance`."""
        self.margin = margin
        self.step = 0
        self.n_rebuild = 0
        self.rebuild_candidates(margin)

    def advance(self, n_steps, damping=None):
        """Advance exactly ``n_steps`` time steps (rebuilding neighbours and growing arrays as needed)."""
        damping = self.params["damping"] if damping is None else damping
        law = self.law
        self._ensure_neighbour_list()
        if clumps.n_clumps(self):  # the scene's boundary of their members, before the clumps move
            clumps.sync_boundary(self)
        left = n_steps
        resume = False
        while left > 0:
            done, code, n_act = law.advance(self, left, damping, resume)
            resume = False
            self.n_act = n_act
            self.step += done
            left -= done
            if code == law.GROW:
                self.grow(self.n_act + len(self.cand_a))
            elif code == law.REBUILD:
                self.rebuild_candidates(self.margin)
                self.n_rebuild += 1
            elif code == law.GROW_CRACKS:  # the law has run on this step; its cracks, then the rest of it
                law.record_step_cracks(self, self.step)
                resume = True
            elif self.n_act - np.count_nonzero(self.state[: self.n_act]) > self.DROP_ERASED_SHARE * self.n_act:
                self.drop_erased()
        clumps.snapshot(self)  # the members' velocities as the clumps left them

    def compute_forces(self, step=0):
        """Evaluate the contact law and sphere forces ``f``, torques ``t`` at the current
        state without moving anything (note: updates the interactions' own state)."""
        self._ensure_neighbour_list()
        self.law.compute_forces(self, step)

    def warm_up(self):
        """Compile the kernels (or load them from numba's cache) without advancing."""
        self.law.advance(self, 0, 0.0)
        self.elastic_energy()

    # ------------------------------------------------------------------ checkpoints
    STATE_SCALARS = ("n", "n_bonds", "n_bond_slots", "n_act", "n_csr", "dt", "margin", "step", "n_rebuild",
                     "has_ext")

    def checkpoint_state(self):
        """All arrays and scalars of the scene: ``(arrays, scalars)`` (see :meth:`from_checkpoint_state`)."""
        arrays = {k: v for k, v in vars(self).items() if isinstance(v, np.ndarray)}
        scalars = {k: getattr(self, k) for k in self.STATE_SCALARS}
        return arrays, scalars

    @classmethod
    def from_checkpoint_state(cls, arrays, scalars, params, law):
        """The scene exactly as :meth:`checkpoint_state` saw it, with the contact law module ``law``."""
        self = cls.__new__(cls)
        self.params = params
        self.law = law
        self.mat = self.law.material(params)
        if "force" in arrays and "fn" not in arrays:  # before fn: the normal part of the stored force
            arrays = dict(arrays)
            f, n, s = arrays.pop("force"), arrays["normal"], arrays["shear"]
            dead = arrays["state"] == DEAD  # erased slots carry no force
            arrays["fn"] = np.where(dead, 0.0, np.einsum("ij,ij->i", f - s, n))
            arrays["shear"] = np.where(dead[:, None], 0.0, s)
        for k, v in arrays.items():
            setattr(self, k, np.ascontiguousarray(v))
        if "n_bond_slots" not in scalars:  # before the bond slots moved: every bond in its slot
            scalars = dict(scalars, n_bond_slots=scalars["n_bonds"])
            self.bond_of = np.arange(int(scalars["n_bonds"]), dtype=np.int32)
        for k in cls.STATE_SCALARS:
            v = scalars[k]
            if k == "has_ext":
                self.has_ext = bool(v)
            else:
                setattr(self, k, int(v) if isinstance(v, (np.integer, int)) else float(v))
        if "crack_point" not in arrays:  # a checkpoint written before the rupture records
            self._alloc_cracks()
        elif "crack_bond" not in arrays:  # per-bond records (before the crack log): the broken bonds' rows
            per_bond = {name: arrays[name] for name in ("crack_point", "crack_normal", "crack_energy")}
            k = np.flatnonzero(self.broken_mode != 0)
            k = k[np.lexsort((k, self.broken_step[k]))]
            self._alloc_cracks(max(256, self.n_bonds // 16, 2 * len(k)))
            self.n_cracks[0] = len(k)
            self.crack_bond[: len(k)] = k
            for name, v in per_bond.items():
                getattr(self, name)[: len(k)] = v[k]
        if "crack_a" not in arrays:  # before the log kept the spheres: the bonds were in their slots
            self.crack_a = self.ia[self.crack_bond].astype(np.int32)
            self.crack_b = self.ib[self.crack_bond].astype(np.int32)
        if "cand_a" in arrays and "cand_order" not in arrays:  # written before the candidates' visiting order
            self.cand_order = candidate_order(self.cand_link, self.state)
        if "wall_normal" not in arrays:  # a checkpoint written before the walls
            walls.no_walls(self)
        if "clump_of" not in arrays:  # a checkpoint written before the clumps
            clumps.no_clumps(self)
        return self

    # ------------------------------------------------------------------ summaries
    def coordination(self):
        """Bonds per particle (2 * bonds / n) at creation."""
        return 2.0 * self.n_bonds / max(self.n, 1)

    def attached(self):
        """(n,) bool: spheres that still have a live interaction (the others the specimen has shed)."""
        live = self.state[: self.n_act] != DEAD
        out = np.zeros(self.n, dtype=bool)
        out[self.ia[: self.n_act][live]] = True
        out[self.ib[: self.n_act][live]] = True
        return out

    def kinetic_energy(self):
        """Translational + rotational kinetic energy [J] (clumps as rigid bodies: :func:`clumps.kinetic_energy`)."""
        return clumps.kinetic_energy(self)

    def elastic_energy(self):
        """Elastic energy stored in live interactions [J] (the law's kernel)."""
        return self.law.elastic_energy(self)

    def broken_counts(self):
        """(tensile, shear) ruptures of the step-0 bonds so far."""
        return self.law.broken_counts(self)
