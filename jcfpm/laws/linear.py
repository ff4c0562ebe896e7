"""A linear elastic-brittle bond law: the smallest law that fills the contract of :mod:`jcfpm.laws`.

A test law: it proves that a law is one module plus one registry line (its parameters reach
``jcfpm simulate --help``, the parameter schema and the validation).  Speed does not matter
here: one plain parallel loop over the interactions, serial contact detection.

For one interaction between spheres a and b (normal ``n`` from a to b, ``xa``, ``xb`` the centres):

- bonds: at step 0 between every pair with ``|xb - xa| <= linear_range (Ra + Rb)``, stress-free
  (``init_d`` = the penetration ``pen = Ra + Rb - |xb - xa|`` [m] then, negative across a gap);
- stiffness (a bar of section ``A`` and length ``Ra + Rb``): ``kn = E A / (Ra + Rb)`` [N/m] with
  ``A = pi min(Ra, Rb)^2`` [m^2], ``ks = linear_shear_ratio kn`` [N/m];
- normal: ``D = pen - init_d`` [m] (compression positive), ``Fn = kn D`` [N];
- shear (incremental, as Yade's ScGeom without the anti-ratcheting factor):
  ``Fs = rotate(Fs_old) - ks dus`` [N], ``rotate`` the small rotation from the old normal to the
  new one and the twist ``dt/2 (n_old . (wa + wb))`` about it,
  ``dus = dt * tangential part of [(vb - va) - (Ra wa + Rb wb) x n]`` [m];
- brittle rupture, no softening, no friction: a bond breaks in tension when ``-Fn > t A``
  [N] (t ``tensile_strength`` [Pa]), else in shear when ``|Fs| > c A`` [N] (c ``cohesion``
  [Pa]).  A broken bond is erased, or, if it broke in shear with ``D >= 0``, becomes a contact;
- contact (a broken bond in compression, or a pair that touches later, stress-free at
  detection like Yade's: ``init_d`` = its penetration then): ``Fn = kn D``, ``Fs = 0``
  (frictionless), erased as soon as ``D < 0``;
- force on b ``f = Fn n + Fs``, on a ``-f``; torque on body k ``(Rk - pen/2) n x (-f)`` (the
  core's reduction);
- elastic energy of an interaction: ``1/2 kn D^2 + 1/2 |Fs|^2 / ks`` [J].

Interaction ``state``: 0 erased, 1 bond, 2 contact.  The crack log row of a broken bond: the
contact point ``xa + (Ra - pen/2) n`` [m], ``n`` and the energy the bond held at rupture [J].
"""
import numpy as np
from numba import njit, prange

from ..core import clumps as _clumps
from ..core import walls as _walls
from ..core.clumps import step_clumps
from ..core.integrate import add_tail_forces, gather_forces, keep_top_two, leapfrog
from ..core.jit import JIT_FLAGS, PAR_FLAGS
from ..core.kinematics import incident_velocity, rotate_into_plane, shear_increment, twist
from ..core.paramtable import Param
from ..core.walls import wall_forces, wall_shift2

NAME = "linear"

DEAD = 0
BONDED = 1
CONTACT = 2

MODE_NONE = 0
MODE_TENSILE = 1
MODE_SHEAR = 2

#: the law's parameters: its own (``linear_*``) and, declared exactly as the JCFPM law declares
#: them, the ones it shares with it (merged in :data:`jcfpm.params.PARAMS`)
PARAMS = {
    "young": Param(17e9, float, "Pa", "Young's modulus E of the particles", 0.0, True),
    "density": Param(2400.0, float, "kg/m^3", "particle density rho", 0.0, True),
    "tensile_strength": Param(3.163e6, float, "Pa", "bond tensile strength t (eq. 3.10)", 0.0, False),
    "cohesion": Param(9e6, float, "Pa", "bond cohesion c (eq. 3.13)", 0.0, False),
    "linear_range": Param(1.3, float, "-",
                          "bond range of the linear law: bond if distance <= linear_range (Ra+Rb) at step 0",
                          1.0, False, 3.0, False),
    "linear_shear_ratio": Param(0.2, float, "-", "shear to normal stiffness ratio ks/kn of the linear law",
                                0.0, True, 10.0, False),
}


@njit(**JIT_FLAGS)
def pair_stiffness(ra, rb, young, shear_ratio):
    """kn, ks [N/m] of a pair: ``kn = E pi min(Ra, Rb)^2 / (Ra + Rb)``, ``ks = shear_ratio kn``.
    Scalars or arrays [m], E [Pa], shear_ratio [-]."""
    rmin = np.minimum(ra, rb)
    kn = young * np.pi * rmin * rmin / (ra + rb)
    return kn, shear_ratio * kn


def stiffness(mat, ra, rb):
    """kn, ks [N/m] of pairs of radii ``ra``, ``rb`` [m] under the material tuple ``mat``
    (:func:`material`), for callers that hold the scene's ``mat`` rather than the parameters."""
    return pair_stiffness(ra, rb, mat[0], mat[1])


def material(params):
    """The tuple every kernel takes: (E [Pa], ks/kn [-], t [Pa], c [Pa])."""
    return (float(params["young"]), float(params["linear_shear_ratio"]), float(params["tensile_strength"]),
            float(params["cohesion"]))


@njit(**JIT_FLAGS)
def _geometry(a, b, pos, radius):
    """``(ra, rb, nx, ny, nz, pen)`` of the pair (a, b): radii, unit normal a to b, penetration [m]."""
    ra = radius[a]
    rb = radius[b]
    dx = pos[b, 0] - pos[a, 0]
    dy = pos[b, 1] - pos[a, 1]
    dz = pos[b, 2] - pos[a, 2]
    dist = np.sqrt(dx * dx + dy * dy + dz * dz)
    return ra, rb, dx / dist, dy / dist, dz / dist, ra + rb - dist


@njit(**JIT_FLAGS)
def law_one(k, ia, ib, state, init_d, shear, normal, pos, vel, angvel, radius, dt, mat, step, n_bond_slots,
             bond_of, broken_mode, broken_step, fn_out, pen_out):
    """The law on interaction ``k`` (writes slot ``k`` only); returns 1 if a bond broke, else 0."""
    young, ratio, t_strength, cohesion = mat
    st = state[k]
    if st == DEAD:
        return 0
    a = ia[k]
    b = ib[k]
    ra, rb, nx, ny, nz, pen = _geometry(a, b, pos, radius)
    d = pen - init_d[k]
    kn, ks = pair_stiffness(ra, rb, young, ratio)
    fn = kn * d
    sx = 0.0
    sy = 0.0
    sz = 0.0
    mode = MODE_NONE
    if st == BONDED:
        ox = normal[k, 0]
        oy = normal[k, 1]
        oz = normal[k, 2]
        sx, sy, sz = rotate_into_plane(shear[k, 0], shear[k, 1], shear[k, 2], ox, oy, oz, nx, ny, nz)
        sx, sy, sz = twist(sx, sy, sz, ox, oy, oz, 0.5 * dt * (ox * (angvel[a, 0] + angvel[b, 0])
                                                              + oy * (angvel[a, 1] + angvel[b, 1])
                                                              + oz * (angvel[a, 2] + angvel[b, 2])))
        rvx, rvy, rvz = incident_velocity(vel[b, 0] - vel[a, 0], vel[b, 1] - vel[a, 1], vel[b, 2] - vel[a, 2],
                                          ra * angvel[a, 0] + rb * angvel[b, 0], ra * angvel[a, 1] + rb * angvel[b, 1],
                                          ra * angvel[a, 2] + rb * angvel[b, 2], nx, ny, nz)
        sx, sy, sz = shear_increment(sx, sy, sz, rvx, rvy, rvz, nx, ny, nz, ks * dt)
        rmin = min(ra, rb)
        area = np.pi * rmin * rmin
        fs_max = cohesion * area
        if -fn > t_strength * area:
            mode = MODE_TENSILE
        elif sx * sx + sy * sy + sz * sz > fs_max * fs_max:
            mode = MODE_SHEAR
    # the shear force stays in place for the crack record (record_cracks sets it to 0 then)
    shear[k, 0] = sx
    shear[k, 1] = sy
    shear[k, 2] = sz
    normal[k, 0] = nx
    normal[k, 1] = ny
    normal[k, 2] = nz
    if mode != MODE_NONE:
        broken_mode[bond_of[k]] = mode  # a bond is in a bond slot, k < n_bond_slots
        broken_step[bond_of[k]] = step
        if mode == MODE_SHEAR and d >= 0.0:
            state[k] = CONTACT
            fn_out[k] = fn
            pen_out[k] = pen
            return 1
        state[k] = DEAD
        fn_out[k] = 0.0
        pen_out[k] = 0.0
        return 1
    if d < 0.0 and st == CONTACT:  # an open contact: erased, no force
        state[k] = DEAD
        fn = 0.0
        pen = 0.0
    fn_out[k] = fn
    pen_out[k] = pen
    return 0


@njit(**PAR_FLAGS)
def interaction_forces(n_act, ia, ib, state, init_d, shear, normal, pos, vel, angvel, radius, dt, mat, step,
                       n_bond_slots, bond_of, broken_mode, broken_step, fn_out, pen_out):
    """The law on interactions ``0..n_act-1`` (one step), each iteration on its own slot (and its own
    bond's ``broken_mode`` / ``broken_step``): no shared writes.  Returns the bonds broken (an
    integer sum: the same whatever the threads)."""
    n_broken = 0
    for k in prange(n_act):
        n_broken += law_one(k, ia, ib, state, init_d, shear, normal, pos, vel, angvel, radius, dt, mat, step,
                             n_bond_slots, bond_of, broken_mode, broken_step, fn_out, pen_out)
    return n_broken


@njit(**JIT_FLAGS)
def record_cracks(step, n_new, n_bond_slots, bond_of, broken_step, ia, ib, state, init_d, shear, pos, radius, mat,
                  n_cracks, crack_bond, crack_a, crack_b, crack_point, crack_normal, crack_energy):
    """Append the rows of the ``n_new`` bonds broken at ``step`` to the crack log, in bond (slot) order,
    from the positions the law saw and the shear force it left; then set those shear forces to 0.
    Returns the new row count, or ``-(rows needed)`` without writing anything when the log is short."""
    if n_cracks + n_new > crack_bond.shape[0]:
        return -(n_cracks + n_new)
    young, ratio = mat[0], mat[1]
    r = n_cracks
    for k in range(n_bond_slots):
        bond = bond_of[k]
        if broken_step[bond] != step:
            continue
        a = ia[k]
        b = ib[k]
        ra, rb, nx, ny, nz, pen = _geometry(a, b, pos, radius)
        kn, ks = pair_stiffness(ra, rb, young, ratio)
        d = pen - init_d[k]
        lever = ra - 0.5 * pen
        crack_bond[r] = bond
        crack_a[r] = a
        crack_b[r] = b
        crack_point[r, 0] = pos[a, 0] + lever * nx
        crack_point[r, 1] = pos[a, 1] + lever * ny
        crack_point[r, 2] = pos[a, 2] + lever * nz
        crack_normal[r, 0] = nx
        crack_normal[r, 1] = ny
        crack_normal[r, 2] = nz
        crack_energy[r] = 0.5 * kn * d * d + 0.5 * (shear[k, 0] ** 2 + shear[k, 1] ** 2 + shear[k, 2] ** 2) / ks
        shear[k, 0] = 0.0
        shear[k, 1] = 0.0
        shear[k, 2] = 0.0
        r += 1
    return r


@njit(**JIT_FLAGS)
def new_contacts(n_act, cand_a, cand_b, cand_link, ia, ib, state, init_d, shear, normal, pos, radius):
    """Append, in candidate order, a stress-free contact for every candidate pair that touches
    (``|xb - xa| < Ra + Rb``) and has no live interaction.  Returns the new interaction count, or -1
    when the arrays are too short (nothing appended then)."""
    need = 0
    for c in range(cand_a.shape[0]):
        k = cand_link[c]
        if k < 0 or state[k] == DEAD:
            need += _geometry(cand_a[c], cand_b[c], pos, radius)[5] > 0.0
    if need == 0:
        return n_act
    if n_act + need > ia.shape[0]:
        return -1
    for c in range(cand_a.shape[0]):
        k = cand_link[c]
        if k >= 0 and state[k] != DEAD:
            continue
        a = cand_a[c]
        b = cand_b[c]
        _, _, nx, ny, nz, pen = _geometry(a, b, pos, radius)
        if pen <= 0.0:
            continue
        k = n_act
        n_act += 1
        cand_link[c] = k
        ia[k] = a
        ib[k] = b
        state[k] = CONTACT
        init_d[k] = pen
        shear[k, 0] = 0.0
        shear[k, 1] = 0.0
        shear[k, 2] = 0.0
        normal[k, 0] = nx
        normal[k, 1] = ny
        normal[k, 2] = nz
    return n_act


@njit(**JIT_FLAGS)
def elastic_energy_kernel(n_act, ia, ib, state, init_d, shear, pos, radius, mat):
    """``sum 1/2 kn D^2 + 1/2 |Fs|^2 / ks`` [J] over the live interactions, in slot order."""
    e = 0.0
    for k in range(n_act):
        if state[k] == DEAD:
            continue
        ra, rb, _, _, _, pen = _geometry(ia[k], ib[k], pos, radius)
        kn, ks = pair_stiffness(ra, rb, mat[0], mat[1])
        d = pen - init_d[k]
        e += 0.5 * kn * d * d + 0.5 * (shear[k, 0] ** 2 + shear[k, 1] ** 2 + shear[k, 2] ** 2) / ks
    return e


# ----------------------------------------------------------------------------- step loop
#: rebuild once the two largest displacements since the last one add up to this share of the margin
REBUILD_SHARE = 1.0 - 1e-6
DONE = 0
REBUILD = 1
GROW = 2
GROW_CRACKS = 3


@njit(**JIT_FLAGS)
def run_steps(n_steps, step0, resume, n_act, n_bond_slots, n_csr, ia, ib, state, init_d, shear, normal, fn, pen,
              bond_of, broken_mode, broken_step, cracks, ptr, ent, cand_a, cand_b, cand_link,
              pos, vel, angvel, radius, mass, inertia, fixed, f_ext, has_ext, f, t, pos_ref,
              dt, damping, mat, rebuild_disp, walls, clumps):
    """``n_steps`` steps from step ``step0``: new contacts -> law (and its crack records) -> core
    reduction -> walls -> leapfrog; ``(steps_done, code, n_act)`` with the codes of
    :func:`jcfpm.laws.jcfpm.run_steps` (``DONE``, ``REBUILD``, ``GROW``, ``GROW_CRACKS``)."""
    n = pos.shape[0]
    has_walls = walls[0].shape[0] > 0
    has_clumps = clumps[0].shape[0] > 1
    n_cracks, crack_bond, crack_a, crack_b, crack_point, crack_normal, crack_energy = cracks
    for s in range(n_steps):
        if not (resume and s == 0):
            r = new_contacts(n_act, cand_a, cand_b, cand_link, ia, ib, state, init_d, shear, normal, pos, radius)
            if r < 0:
                return s, GROW, n_act
            n_act = r
            n_broken = interaction_forces(n_act, ia, ib, state, init_d, shear, normal, pos, vel, angvel, radius,
                                          dt, mat, step0 + s, n_bond_slots, bond_of, broken_mode, broken_step, fn, pen)
            if n_broken > 0:
                r = record_cracks(step0 + s, n_broken, n_bond_slots, bond_of, broken_step, ia, ib, state, init_d,
                                  shear, pos, radius, mat, n_cracks[0], crack_bond, crack_a, crack_b, crack_point,
                                  crack_normal, crack_energy)
                if r < 0:
                    return s, GROW_CRACKS, n_act
                n_cracks[0] = r
        gather_forces(n, ptr, ent, fn, shear, normal, pen, radius, f, t)
        if n_act > n_csr:
            add_tail_forces(n_csr, n_act, ia, ib, fn, shear, normal, pen, radius, f, t)
        if has_walls:
            wall_forces(step0 + s, dt, walls, pos, vel, angvel, radius, f, t)
        m1, m2 = leapfrog(n, f, t, pos, vel, angvel, mass, inertia, fixed, f_ext, has_ext, dt, damping, pos_ref)
        if has_clumps:  # the clumps as rigid bodies, their members where they carry them (jcfpm.core.clumps)
            c1, c2 = step_clumps(clumps, f, t, f_ext, has_ext, pos, vel, angvel, pos_ref, dt, damping)
            m1, m2 = keep_top_two(m1, m2, c1)
            m1, m2 = keep_top_two(m1, m2, c2)
        if has_walls:  # a wall's shift counts as two displacements
            w2 = wall_shift2(step0 + s + 1, dt, walls)
            m1, m2 = keep_top_two(m1, m2, w2)
            m1, m2 = keep_top_two(m1, m2, w2)
        if np.sqrt(m1) + np.sqrt(m2) > rebuild_disp:
            return s + 1, REBUILD, n_act
    return n_steps, DONE, n_act


# ----------------------------------------------------------------------------- the core's view
INTER_ARRAYS = {"ia": ((), np.int32), "ib": ((), np.int32), "state": ((), np.int8),
                "init_d": ((), np.float64), "pen": ((), np.float64),
                "shear": ((3,), np.float64), "normal": ((3,), np.float64), "fn": ((), np.float64)}


def bond_range(params):
    """Bonds join pairs within ``linear_range (Ra + Rb)`` at step 0 [-]."""
    return params["linear_range"]


def make_bonds(sc, pairs):
    """The first ``len(pairs)`` slots of ``sc``: stress-free bonds (``init_d`` = penetration now)."""
    nb = len(pairs)
    a, b = pairs[:, 0], pairs[:, 1]
    sc.ia[:nb] = a
    sc.ib[:nb] = b
    sc.state[:nb] = BONDED
    dvec = sc.pos[b] - sc.pos[a]
    dist = np.sqrt(np.sum(dvec ** 2, axis=1))
    sc.init_d[:nb] = sc.radius[a] + sc.radius[b] - dist
    sc.normal[:nb] = dvec / dist[:, None]


def _cracks(sc):
    return (sc.n_cracks, sc.crack_bond, sc.crack_a, sc.crack_b, sc.crack_point, sc.crack_normal, sc.crack_energy)


def record_step_cracks(sc, step, n_new=None):
    """The crack-log rows of the ``n_new`` bonds broken at ``step`` (counted if not given), the log
    grown as needed."""
    if n_new is None:
        n_new = int(np.count_nonzero(sc.broken_step[: sc.n_bonds] == step))
    while True:
        r = record_cracks(step, n_new, sc.n_bond_slots, sc.bond_of, sc.broken_step, sc.ia, sc.ib, sc.state,
                          sc.init_d, sc.shear, sc.pos, sc.radius, sc.mat, int(sc.n_cracks[0]), sc.crack_bond,
                          sc.crack_a, sc.crack_b, sc.crack_point, sc.crack_normal, sc.crack_energy)
        if r >= 0:
            sc.n_cracks[0] = r
            return
        sc.grow_crack_log(-r)


def advance(sc, n_steps, damping, resume=False):
    """One call of :func:`run_steps` on scene ``sc``: ``(steps_done, code, n_act)``."""
    return run_steps(n_steps, sc.step, resume, sc.n_act, sc.n_bond_slots, sc.n_csr, sc.ia, sc.ib, sc.state,
                     sc.init_d, sc.shear, sc.normal, sc.fn, sc.pen, sc.bond_of, sc.broken_mode, sc.broken_step,
                     _cracks(sc), sc.ptr, sc.ent, sc.cand_a, sc.cand_b, sc.cand_link,
                     sc.pos, sc.vel, sc.angvel, sc.radius, sc.mass, sc.inertia, sc.fixed, sc.f_ext, sc.has_ext,
                     sc.f, sc.t, sc.pos_ref, sc.dt, damping, sc.mat, REBUILD_SHARE * sc.margin,
                     _walls.kernel_args(sc), _clumps.kernel_args(sc))


def compute_forces(sc, step=0):
    """The law on every interaction of ``sc`` (its cracks recorded at ``step``) and the sphere sums
    ``f``, ``t`` (walls included), without moving anything."""
    n_broken = interaction_forces(sc.n_act, sc.ia, sc.ib, sc.state, sc.init_d, sc.shear, sc.normal, sc.pos,
                                  sc.vel, sc.angvel, sc.radius, sc.dt, sc.mat, step, sc.n_bond_slots, sc.bond_of,
                                  sc.broken_mode, sc.broken_step, sc.fn, sc.pen)
    if n_broken:
        record_step_cracks(sc, step, n_broken)
    gather_forces(sc.n, sc.ptr, sc.ent, sc.fn, sc.shear, sc.normal, sc.pen, sc.radius, sc.f, sc.t)
    if sc.n_act > sc.n_csr:
        add_tail_forces(sc.n_csr, sc.n_act, sc.ia, sc.ib, sc.fn, sc.shear, sc.normal, sc.pen, sc.radius, sc.f, sc.t)
    if _walls.n_walls(sc):
        wall_forces(step, sc.dt, _walls.kernel_args(sc), sc.pos, sc.vel, sc.angvel, sc.radius, sc.f, sc.t)


def elastic_energy(sc):
    """Elastic energy stored in the live interactions of ``sc`` [J]."""
    return float(elastic_energy_kernel(sc.n_act, sc.ia, sc.ib, sc.state, sc.init_d, sc.shear, sc.pos, sc.radius,
                                       sc.mat))


def broken_counts(sc):
    """(tensile, shear) ruptures of the step-0 bonds so far."""
    bm = sc.broken_mode
    return int(np.count_nonzero(bm == MODE_TENSILE)), int(np.count_nonzero(bm == MODE_SHEAR))
