"""The JCFPM contact law: its parameters, its pair stiffness (once), its kernels and its step loop.

The Jointed Cohesive Frictional Particle Model (Scholtès & Donzé 2012, 2013), as the
thesis states it (chapter 3.2.2) and as Yade 2023.02a's
``Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM`` performs it.  For one
interaction between spheres a and b (normal ``n`` from a to b):

- stiffness (eq. 4.4-4.5): ``kn = 2 Ea Ra Eb Rb / (Ea Ra + Eb Rb)`` [N/m],
  ``ks`` the same with ``E nu`` [N/m]; bond area ``A = pi min(Ra, Rb)^2`` [m^2];
- normal (eq. 3.8): ``D = pen - init_d`` [m] (compression positive, ``init_d`` the
  penetration at creation, negative across a gap), ``Fn = kn D`` [N];
- tensile rupture (eq. 3.10): a bond breaks when ``-D > zeta * fn_max / kn`` with
  ``fn_max = t A`` [N].  ``zeta = 1`` (Yade) breaks at the elastic limit.  For
  ``zeta > 1`` the bond softens linearly (eq. 3.11): beyond ``Dt = fn_max/kn`` the
  tensile force falls from ``fn_max`` to 0 at ``zeta Dt`` (softening stiffness
  ``kn/(zeta-1)``) and unloads along the secant to the origin;
- shear (eq. 3.12): ``Fs = rotate(Fs_old) - ks dus``, the small-rotation update of
  ScGeom::rotate (normal rotation ``n_old x n`` and twist ``dt/2 (n_old . (wa+wb)) n_old``),
  ``dus = dt * tangential part of [alpha (vb - va) + wb x (-Rb n) - wa x (Ra n)]`` with
  Yade's anti-ratcheting factor ``alpha = (Ra+Rb)/|xb-xa|``;
- Mohr-Coulomb (eq. 3.13): ``Fs_max = fs_max + Fn tan(phi)`` with ``fs_max = c A``; above
  it ``Fs`` is scaled back to ``Fs_max``; a bond that does this breaks in shear and
  becomes frictional (``fs_max = fn_max = 0``), or is erased if ``D < 0``.  Its friction
  afterwards: by default ``tan(phi) -> tan(phi_c)`` (eq. 3.14); with ``yade_compat`` it
  keeps ``tan(phi_b)`` (state ``SHEARED``), as Yade does, which fixes ``tan(phi)`` when an
  interaction is created, so ``phi_c`` applies only to contacts made later;
- a frictional (broken or never bonded) contact is erased as soon as ``D < 0``;
- force on b ``f = Fn n + Fs``, on a ``-f``; torque on body k ``(Rk - pen/2) n x (-f)``.

One material (the thesis' case): stiffness, strengths and friction are derived from
the radii and the interaction state in the kernel, not stored per interaction.  The
material enters every kernel as one tuple, :func:`material`.

Interaction ``state``: 0 erased, 1 cohesive bond, 2 frictional contact (``tan(phi_c)``),
3 frictional contact of a bond broken in shear that keeps ``tan(phi_b)`` (``yade_compat``).

This module is the law's whole contract with the core (:mod:`jcfpm.laws` lists it):
``PARAMS`` (the parameters it declares), ``INTER_ARRAYS`` (its per-interaction arrays),
``make_bonds`` (interactions at step 0), ``advance`` / ``compute_forces`` (its compiled
step loop over the core's reduction and integrator), ``elastic_energy``, ``broken_counts``.
Numba caches a compiled loop only when the force kernel is a global of its module
(a loop that takes the kernel as an argument or a closure misses the cache at every
start, measured with numba 0.61-0.68), so each law compiles its own 20-line step loop,
:func:`run_steps`.
"""
import math

import numpy as np
from numba import njit, prange

from ..core.jit import JIT_FLAGS, PAR_FLAGS
from ..core import clumps as _clumps
from ..core import walls as _walls
from ..core.clumps import step_clumps
from ..core.kinematics import incident_velocity, rotate_into_plane, shear_increment, twist
from ..core.integrate import add_tail_forces, gather_forces, keep_top_two, leapfrog
from ..core.walls import wall_forces, wall_shift2
from ..core.paramtable import Param

NAME = "jcfpm"

DEAD = 0
BONDED = 1
FRICTIONAL = 2
SHEARED = 3

MODE_NONE = 0
MODE_TENSILE = 1
MODE_SHEAR = 2


#: the law's parameters (thesis Table 4.4, gamma of Table 4.5); merged with the numerics and
#: the scenes' parameters in :data:`jcfpm.params.PARAMS`
PARAMS = {
    "young": Param(17e9, float, "Pa", "Young's modulus E of the particles", 0.0, True),
    "poisson": Param(0.15, float, "-", "Poisson's ratio nu (acts as ks/kn)", 0.0, True, 1.0, False),
    "density": Param(2400.0, float, "kg/m^3", "particle density rho", 0.0, True),
    "tensile_strength": Param(3.163e6, float, "Pa", "bond tensile strength t (eq. 3.10)", 0.0, False),
    "cohesion": Param(9e6, float, "Pa", "bond cohesion c (eq. 3.13)", 0.0, False),
    "friction_deg": Param(34.25, float, "deg", "local (bond) friction angle phi_b", 0.0, False, 90.0, True),
    "residual_friction_deg": Param(None, float, "deg",
                                   "residual friction angle phi_c after rupture (eq. 3.14); default = friction_deg",
                                   0.0, False, 90.0, True),
    "softening": Param(1.0, float, "-",
                       "tensile softening factor zeta (eq. 3.11): rupture opening / elastic-limit opening; 1 = Yade",
                       1.0, False),
    "gamma": Param(1.45, float, "-", "interaction range coefficient: bond if distance <= gamma (Ra+Rb)",
                   1.0, False, 3.0, False),
}


@njit(**JIT_FLAGS)
def pair_stiffness(ra, rb, young, poisson):
    """kn, ks [N/m] of a pair of one material (thesis eq. 4.4-4.5; Yade
    Ip2_JCFpmMat_JCFpmMat_JCFpmPhys): ``kn = 2 E Ra Rb / (Ra + Rb)``, ``ks = nu kn``.
    Scalars or arrays [m], E [Pa], nu [-].  The one place this formula is written."""
    kn = 2.0 * young * ra * rb / (ra + rb)
    return kn, poisson * kn


def stiffness(mat, ra, rb):
    """kn, ks [N/m] of pairs of radii ``ra``, ``rb`` [m] under the material tuple ``mat``
    (:func:`material`): :func:`pair_stiffness` with its E and nu.  What the core calls (a wall's
    stiffness, ``Scene.kn``), so that it needs no parameter of the law's."""
    return pair_stiffness(ra, rb, mat[0], mat[1])


def material(params):
    """The material tuple every kernel takes: (E [Pa], nu [-], t [Pa], c [Pa], tan(phi_b),
    tan(phi_c), zeta [-], 1.0 if a shear-broken bond keeps tan(phi_b) (``yade_compat``) else 0.0)."""
    return (float(params["young"]), float(params["poisson"]), float(params["tensile_strength"]),
            float(params["cohesion"]), math.tan(math.radians(params["friction_deg"])),
            math.tan(math.radians(params["residual_friction_deg"])), float(params["softening"]),
            1.0 if params.get("yade_compat") else 0.0)


@njit(**JIT_FLAGS)
def _pair_geometry(a, b, pos, radius):
    """Radii, ``1/|xb - xa|``, unit normal ``n`` (a to b) and penetration ``Ra + Rb - |xb - xa|`` [m] of
    the pair (a, b): ``(ra, rb, inv, nx, ny, nz, pen)``, the one place this arithmetic is written."""
    ra = radius[a]
    rb = radius[b]
    dx = pos[b, 0] - pos[a, 0]
    dy = pos[b, 1] - pos[a, 1]
    dz = pos[b, 2] - pos[a, 2]
    dist = np.sqrt(dx * dx + dy * dy + dz * dz)
    inv = 1.0 / dist  # one division on the critical path instead of four
    return ra, rb, inv, dx * inv, dy * inv, dz * inv, ra + rb - dist


@njit(**JIT_FLAGS)
def _held_energy(kn, ks, d, sx, sy, sz):
    """Elastic energy [J] an interaction holds: ``1/2 kn D^2`` (eq. 3.8) plus ``1/2 |Fs|^2 / ks`` (eq. 3.12)."""
    return 0.5 * kn * d * d + 0.5 * (sx * sx + sy * sy + sz * sz) / ks


@njit(**JIT_FLAGS)
def elastic_energy_kernel(n_act, ia, ib, state, init_d, shear, pos, radius, mat):
    """Elastic energy [J] stored in the live interactions ``0..n_act-1``: ``1/2 kn D^2`` (eq. 3.8)
    plus ``1/2 |Fs|^2 / ks`` (eq. 3.12), kn and ks of eq. 4.4-4.5; summed in interaction order."""
    young = mat[0]
    poisson = mat[1]
    e = 0.0
    for k in range(n_act):
        if state[k] == DEAD:
            continue
        ra, rb, _, _, _, _, pen = _pair_geometry(ia[k], ib[k], pos, radius)
        kn, ks = pair_stiffness(ra, rb, young, poisson)
        e += _held_energy(kn, ks, pen - init_d[k], shear[k, 0], shear[k, 1], shear[k, 2])
    return e


@njit(**JIT_FLAGS)
def _zero(fn_out, pen_out, k):
    fn_out[k] = 0.0
    pen_out[k] = 0.0


@njit(**JIT_FLAGS)
def record_cracks(step, n_new, n_bond_slots, bond_of, broken_step, ia, ib, state, init_d, shear, pos, radius, mat,
                  n_cracks, crack_bond, crack_a, crack_b, crack_point, crack_normal, crack_energy, chunk_broke):
    """Append the rupture record of every bond that broke at ``step`` to the crack log, in bond order.

    Run after :func:`interaction_forces` and before the spheres move, so it sees the positions the law
    saw: the contact point ``xa + (Ra - pen/2) n`` [m] (Yade's ScGeom contact point), the unit normal
    ``n`` (a to b) and the elastic energy the bond held, ``1/2 kn D^2 + 1/2 |Fs|^2 / ks`` [J] (D at
    rupture; ``Fs`` the stored shear force of a tensile rupture, the force capped at the Mohr-Coulomb
    limit of a shear rupture: the law leaves either in ``shear``).  Log rows ``n_cracks..``:
    ``crack_bond`` (bond index), ``crack_a``, ``crack_b`` (its spheres), ``crack_point``, ``crack_normal``,
    ``crack_energy``; bonds in slot order, which is bond order (``bond_of``); ``n_new`` bonds broke
    at ``step`` (what :func:`interaction_forces` returned).  Returns the new
    row count, or ``-(rows needed)`` without writing anything when the log is too short.  Then sets
    the shear force of the erased ones to 0 (the force of an erased slot is 0).

    Only the chunks of :data:`CHUNK` slots flagged in ``chunk_broke`` (uint8, one per chunk) are looked
    at: :func:`interaction_forces` flags those it broke a bond in (:func:`all_chunks` flags every one);
    their flags are cleared once the records are written.  Scanning every bond slot was a serial pass
    over all bonds at every step with a rupture, which a cracking specimen has at nearly every step."""
    young, poisson = mat[0], mat[1]
    if n_cracks + n_new > crack_bond.shape[0]:
        return -(n_cracks + n_new)
    r = n_cracks
    for ch in range((n_bond_slots + CHUNK - 1) // CHUNK):
        if chunk_broke[ch] == 0:
            continue
        chunk_broke[ch] = 0
        for k in range(ch * CHUNK, min((ch + 1) * CHUNK, n_bond_slots)):
            bond = bond_of[k]
            if broken_step[bond] == step:
                _record_one(k, bond, r, ia, ib, state, init_d, shear, pos, radius, young, poisson, crack_bond,
                            crack_a, crack_b, crack_point, crack_normal, crack_energy)
                r += 1
    return r


@njit(**JIT_FLAGS)
def _record_one(k, bond, r, ia, ib, state, init_d, shear, pos, radius, young, poisson, crack_bond, crack_a, crack_b,
                crack_point, crack_normal, crack_energy):
    """Row ``r`` of the crack log: the rupture record of bond ``bond``, in slot ``k`` (:func:`record_cracks`)."""
    a = ia[k]
    b = ib[k]
    ra, rb, _, nx, ny, nz, pen = _pair_geometry(a, b, pos, radius)
    knk, ksk = pair_stiffness(ra, rb, young, poisson)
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
    crack_energy[r] = _held_energy(knk, ksk, pen - init_d[k], shear[k, 0], shear[k, 1], shear[k, 2])
    if state[k] == DEAD:  # recorded: an erased slot carries no force
        shear[k, 0] = 0.0
        shear[k, 1] = 0.0
        shear[k, 2] = 0.0


def all_chunks(n_slots):
    """``chunk_broke`` flags (uint8) for ``n_slots`` interaction slots, every chunk flagged: a
    :func:`record_cracks` that looks at every bond slot."""
    return np.ones((n_slots + CHUNK - 1) // CHUNK, dtype=np.uint8)


@njit(**JIT_FLAGS)
def _put(u, shear, normal, fn_out, pen_out, sx, sy, sz, nx, ny, nz, fn, pen):
    """Interaction ``u``'s shear force, normal, normal force and penetration set to these values."""
    shear[u, 0] = sx
    shear[u, 1] = sy
    shear[u, 2] = sz
    normal[u, 0] = nx
    normal[u, 1] = ny
    normal[u, 2] = nz
    fn_out[u] = fn
    pen_out[u] = pen


@njit(**JIT_FLAGS)
def law_one(k, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel, radius, dt, mat, step, n_bond_slots,
             bond_of, broken_mode, broken_step, fn_out, pen_out):
    """The law on interaction ``k``, every branch of it (arguments as :func:`interaction_forces`).

    The reference form of the law: :func:`interaction_forces` evaluates the common case of
    every interaction in vectorised chunks and hands each one that needs a branch (erased,
    breaking, softening, at the Mohr-Coulomb cap) to this function, untouched."""
    young, poisson, t_strength, cohesion, tan_b, tan_c, zeta, keep_phi_b = mat
    sheared = SHEARED if keep_phi_b != 0.0 else FRICTIONAL
    st = state[k]
    if st == DEAD:
        return
    a = ia[k]
    b = ib[k]
    ra, rb, inv, nx, ny, nz, pen = _pair_geometry(a, b, pos, radius)
    d = pen - init_d[k]
    knk, ksk = pair_stiffness(ra, rb, young, poisson)
    bonded = st == BONDED
    rmin = min(ra, rb)
    area = np.pi * rmin * rmin
    fn_max = t_strength * area if bonded else 0.0
    fs_max = cohesion * area if bonded else 0.0
    tan_phi = tan_b if (bonded | (st == SHEARED)) else tan_c
    d_rupture = zeta * fn_max / knk
    # erased this step (rare, so one predictable branch): an open frictional contact, or a bond
    # opened past its rupture opening (eq. 3.10)
    if (d < 0.0) & ((st != BONDED) | ((fn_max > 0.0) & (-d > d_rupture))):
        state[k] = DEAD
        if bonded and k < n_bond_slots:  # its record: record_cracks, from the shear force left in place
            broken_mode[bond_of[k]] = MODE_TENSILE
            broken_step[bond_of[k]] = step
        else:  # an erased slot carries no force (fn, pen and shear 0); a broken bond's, once recorded
            shear[k, 0] = 0.0
            shear[k, 1] = 0.0
            shear[k, 2] = 0.0
        _zero(fn_out, pen_out, k)
        return
    fn = knk * d
    if zeta > 1.0 and d < 0.0:
        # softening branch (eq. 3.11), with secant unloading from the largest opening
        dt_el = fn_max / knk
        u = -d
        if u > dmax[k]:
            dmax[k] = u
        um = dmax[k]
        if um > dt_el:
            env = fn_max * (zeta * dt_el - um) / ((zeta - 1.0) * dt_el)
            fn = -env * u / um

    # rotate the stored shear force into the current contact plane and twist it (ScGeom::rotate)
    ox = normal[k, 0]
    oy = normal[k, 1]
    oz = normal[k, 2]
    sx, sy, sz = rotate_into_plane(shear[k, 0], shear[k, 1], shear[k, 2], ox, oy, oz, nx, ny, nz)
    ang = 0.5 * dt * (ox * (angvel[a, 0] + angvel[b, 0]) + oy * (angvel[a, 1] + angvel[b, 1])
                      + oz * (angvel[a, 2] + angvel[b, 2]))
    sx, sy, sz = twist(sx, sy, sz, ox, oy, oz, ang)

    # incremental shear displacement at the contact point (ScGeom::getIncidentVel), Yade's
    # anti-ratcheting factor alpha on the translation; wb x (-rb n) - wa x (ra n) = -(rb wb + ra wa) x n
    alpha = (ra + rb) * inv
    rvx, rvy, rvz = incident_velocity(alpha * (vel[b, 0] - vel[a, 0]), alpha * (vel[b, 1] - vel[a, 1]),
                                      alpha * (vel[b, 2] - vel[a, 2]), rb * angvel[b, 0] + ra * angvel[a, 0],
                                      rb * angvel[b, 1] + ra * angvel[a, 1], rb * angvel[b, 2] + ra * angvel[a, 2],
                                      nx, ny, nz)
    sx, sy, sz = shear_increment(sx, sy, sz, rvx, rvy, rvz, nx, ny, nz, ksk * dt)

    # Mohr-Coulomb cap (eq. 3.13 bonded, eq. 3.14 frictional)
    fs_cap = fs_max + fn * tan_phi
    fs2 = sx * sx + sy * sy + sz * sz
    # |Fs| > cap, without a square root in the common (elastic) case
    if fs_cap < 0.0 or fs2 > fs_cap * fs_cap:
        fs_norm = np.sqrt(fs2)
        if fs_norm != 0.0:
            scale = fs_cap / fs_norm
            sx *= scale
            sy *= scale
            sz *= scale
        else:
            sx = 0.0
            sy = 0.0
            sz = 0.0
        if st == BONDED:
            if k < n_bond_slots:  # its record: record_cracks, from the capped shear force stored below
                broken_mode[bond_of[k]] = MODE_SHEAR
                broken_step[bond_of[k]] = step
            if d < 0.0:
                state[k] = DEAD
                shear[k, 0] = sx
                shear[k, 1] = sy
                shear[k, 2] = sz
                _zero(fn_out, pen_out, k)
                return
            state[k] = sheared

    _put(k, shear, normal, fn_out, pen_out, sx, sy, sz, nx, ny, nz, fn, pen)


@njit(inline="always", **JIT_FLAGS)
def _common_case(st, ra, rb, dx, dy, dz, vx, vy, vz, wx, wy, wz, qx, qy, qz, s0, s1, s2, ox, oy, oz, init_d, dt,
                 mat):
    """The law's common case on one interaction, from scalars: its state ``st``, the radii, the
    branch vector ``d = xb - xa``, the relative velocity ``v = vb - va``, the spin sum ``w = wa + wb``
    and ``q = rb wb + ra wa``, the stored shear force ``s`` and normal ``o``, its initial
    penetration.  Returns ``(shear (3), normal (3), fn, pen, rare)``: the results as
    :func:`law_one` would leave them when nothing is erased, breaking, softening or at the
    Mohr-Coulomb cap, and ``rare`` set when one of those is the case (the results then do not
    count: :func:`law_one` evaluates that interaction).  Inlined into the calling loop
    (``inline="always"``), so that the loop stays one that LLVM vectorises."""
    young, poisson, t_strength, cohesion, tan_b, tan_c, zeta, keep_phi_b = mat
    dist = np.sqrt(dx * dx + dy * dy + dz * dz)
    inv = 1.0 / dist
    nx = dx * inv
    ny = dy * inv
    nz = dz * inv
    pen = ra + rb - dist
    d = pen - init_d
    knk, ksk = pair_stiffness(ra, rb, young, poisson)
    bonded = st == BONDED
    rmin = min(ra, rb)
    area = np.pi * rmin * rmin
    fn_max_b = t_strength * area
    fs_max_b = cohesion * area
    fn_max = fn_max_b if bonded else 0.0
    fs_max = fs_max_b if bonded else 0.0
    tan_phi = tan_b if (bonded | (st == SHEARED)) else tan_c
    d_rupture = zeta * fn_max / knk
    opened = (d < 0.0) & ((st != BONDED) | ((fn_max > 0.0) & (-d > d_rupture)) | (zeta > 1.0))
    fn = knk * d
    sx, sy, sz = rotate_into_plane(s0, s1, s2, ox, oy, oz, nx, ny, nz)
    sx, sy, sz = twist(sx, sy, sz, ox, oy, oz, 0.5 * dt * (ox * wx + oy * wy + oz * wz))
    alpha = (ra + rb) * inv
    rvx, rvy, rvz = incident_velocity(alpha * vx, alpha * vy, alpha * vz, qx, qy, qz, nx, ny, nz)
    sx, sy, sz = shear_increment(sx, sy, sz, rvx, rvy, rvz, nx, ny, nz, ksk * dt)
    fs_cap = fs_max + fn * tan_phi
    fs2 = sx * sx + sy * sy + sz * sz
    rare = opened | (fs_cap < 0.0) | (fs2 > fs_cap * fs_cap)
    return sx, sy, sz, nx, ny, nz, fn, pen, rare


#: interactions per chunk of :func:`interaction_forces`: its 32 buffer rows (16 kB) stay in L1
CHUNK = 64
#: a chunk with at least DIRECT_NUM / DIRECT_DEN of its slots live takes phase 2 on its slots in place
#: (the erased ones evaluated and undone); a sparser one gathers its live interactions first
DIRECT_NUM = 7
DIRECT_DEN = 8
#: parts of :func:`interaction_forces` (consecutive chunks of about equal work; a thread takes a
#: contiguous range of them and allocates its buffers once per part): about PART_CHUNKS chunks of
#: work each, and at least PARTS_MIN of them where there are that many chunks
PART_CHUNKS = 32
PARTS_MIN = 16
#: the work of a chunk, in live interactions, beyond its live interactions (its scan of the states)
CHUNK_WORK = 4
#: rows of the chunk buffer: inputs gathered per live interaction, then the results
(_DX, _DY, _DZ, _RA, _RB, _VX, _VY, _VZ, _WX, _WY, _WZ, _QX, _QY, _QZ, _ID, _S0, _S1, _S2, _O0, _O1, _O2,
 _SX, _SY, _SZ, _NX, _NY, _NZ, _FN, _PEN, _ROWS) = range(30)


@njit(**JIT_FLAGS)
def balanced_parts(n_act, state, n_parts):
    """``(bounds, live)``: chunk bounds ``(n_parts + 1,)`` of :func:`interaction_forces`' parts, and the
    live interactions of every chunk (the law's choice of path).  The parts are consecutive chunks of
    about equal work (live interactions, plus a little per chunk), so that a thread's share of the
    parts (a contiguous range of them) is its share of the work whatever the erased slots (a broken
    specimen's bonds, the contacts that opened since the last rebuild, all at the end).  The parts
    are independent, so where they end changes no result."""
    n_chunks = (n_act + CHUNK - 1) // CHUNK
    live = np.empty(n_chunks, dtype=np.int64)
    # whole chunks: a fixed-length count LLVM vectorises (6 us for 70 k slots, 6x the plain loop's)
    sv = state.view(np.uint8)
    n_whole = n_act // CHUNK
    for ch in range(n_whole):
        v = sv[ch * CHUNK:(ch + 1) * CHUNK]
        c = np.uint32(0)
        for j in range(CHUNK):
            c += np.uint32(v[j] != DEAD)
        live[ch] = c
    if n_whole < n_chunks:
        c_last = 0
        for k in range(n_whole * CHUNK, n_act):
            c_last += state[k] != DEAD
        live[n_whole] = c_last
    total = 0
    for ch in range(n_chunks):
        total += live[ch] + CHUNK_WORK
    bounds = np.empty(n_parts + 1, dtype=np.int64)
    bounds[0] = 0
    p = 1
    cum = 0
    for ch in range(n_chunks):
        cum += live[ch] + CHUNK_WORK
        while p < n_parts and cum * n_parts >= p * total:
            bounds[p] = ch + 1
            p += 1
    while p <= n_parts:
        bounds[p] = n_chunks
        p += 1
    return bounds, live


@njit(**PAR_FLAGS)
def interaction_forces(n_act, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel,
                       radius, dt, mat, step, n_bond_slots, bond_of, broken_mode, broken_step, fn_out, pen_out,
                       chunk_broke):
    """Evaluate the JCFPM law on interactions ``0..n_act-1`` (one step).

    One material: ``kn``, ``ks`` (eq. 4.4-4.5), ``fn_max = t A``, ``fs_max = c A`` and
    ``tan(phi)`` follow from the radii and the state (bond: ``tan_b``, frictional:
    ``tan_c``), so they are computed here rather than stored: the kernel is limited
    by memory traffic.  Updates each interaction's own state (``state``, ``shear``
    (m,3) [N], ``normal`` (m,3), ``dmax`` [m], breakage records of the bonds in slots
    ``k < n_bond_slots``, bond ``bond_of[k]``) and writes its normal force on b, ``fn_out`` [N] (along ``normal``: the force on b
    is ``fn n + shear``; an erased slot has fn, pen and shear 0), and the
    penetration ``pen_out`` [m] (lever arm of sphere i: ``R_i - pen/2``).  A bond in slot
    ``k < n_bond_slots`` that breaks gets ``broken_mode[j]`` and ``broken_step[j] = step``, ``j = bond_of[k]``;
    its record (contact point,
    normal, energy) is :func:`record_cracks`' to write, from what this leaves in ``shear``, and its chunk
    of :data:`CHUNK` slots gets ``chunk_broke[chunk] = 1`` (uint8, at least one per chunk) for it to look
    at.  Returns the number of bonds broken.  Each
    iteration touches only its own interaction: no shared writes, so the result does
    not depend on thread scheduling.  ``mat``: :func:`material`.

    How (bit for bit the arithmetic of :func:`law_one`, which states the law once): the
    interactions go in chunks of :data:`CHUNK`.  Phase 1 (scalar) lists the chunk's live
    interactions and gathers their spheres' data into contiguous buffers.  Phase 2 evaluates the
    common case (elastic, below the cap, nothing erased; :func:`_common_case`) branch-free, which
    LLVM vectorises (IEEE operations give the same bits in vector and scalar form, and
    ``fastmath`` stays off), and flags the rest.  In a chunk with at least :data:`DIRECT_NUM` /
    :data:`DIRECT_DEN` of its slots live, the common case, phase 2 runs on every slot: it reads the
    interactions' own state from their consecutive slots and writes the results straight back,
    keeping the old shear force, normal, normal force and penetration in the buffers; phase 3 puts
    them back for every flagged interaction and erased slot, and hands the flagged ones to
    :func:`law_one`.  (No copy of the
    state into buffers and of the results out of them: on a Zen 4 the law went from about 15-22
    to 13-20 ns per interaction, docs/performance.md.)  A sparser chunk copies its live
    interactions' state into the buffers, evaluates phase 2 there and writes the common ones back
    in phase 3.  The (m, 3) and (n, 3) arrays are read through flat views with unsigned indices:
    the scalar passes then compute no strides and no negative-index wrap-around.  Each thread
    takes a contiguous range of the parts (runs of consecutive chunks, :data:`PART_CHUNKS`), cut by
    :func:`balanced_parts` to about equal numbers of live interactions: erased slots make equal
    slot ranges uneven (an even split in slot order gave one of two threads 3.7 times the other's
    live interactions on a cracked calibration specimen).
    """
    n_chunks = (n_act + CHUNK - 1) // CHUNK
    n_parts = max(min(PARTS_MIN, n_chunks), n_chunks // PART_CHUNKS)
    bounds, live = balanced_parts(n_act, state, n_parts)
    broken = np.zeros(n_parts, dtype=np.int64)  # bonds broken per part
    # flat views of the (n, 3) and (m, 3) arrays: index 3 i + c, no strides to multiply by
    pp = pos.reshape(-1)
    vv = vel.reshape(-1)
    ww = angvel.reshape(-1)
    ss = shear.reshape(-1)
    oo = normal.reshape(-1)
    one = np.uint64(1)
    two = np.uint64(2)
    for part in prange(n_parts):
        n_broken = 0
        buf = np.empty((_ROWS, CHUNK))
        bdx = buf[_DX]
        bdy = buf[_DY]
        bdz = buf[_DZ]
        bra = buf[_RA]
        brb = buf[_RB]
        bvx = buf[_VX]
        bvy = buf[_VY]
        bvz = buf[_VZ]
        bwx = buf[_WX]
        bwy = buf[_WY]
        bwz = buf[_WZ]
        bqx = buf[_QX]
        bqy = buf[_QY]
        bqz = buf[_QZ]
        bid = buf[_ID]
        bs0 = buf[_S0]
        bs1 = buf[_S1]
        bs2 = buf[_S2]
        bo0 = buf[_O0]
        bo1 = buf[_O1]
        bo2 = buf[_O2]
        bsx = buf[_SX]
        bsy = buf[_SY]
        bsz = buf[_SZ]
        bnx = buf[_NX]
        bny = buf[_NY]
        bnz = buf[_NZ]
        bfn = buf[_FN]
        bpen = buf[_PEN]
        bst = np.empty(CHUNK, dtype=np.int8)
        rare = np.empty(CHUNK, dtype=np.uint8)
        idx = np.empty(CHUNK, dtype=np.int64)
        for ch in range(bounds[part], bounds[part + 1]):
            k0 = ch * CHUNK
            k1 = min(k0 + CHUNK, n_act)
            # phase 1 (scalar): the chunk's slots (every one, erased ones too, where phase 2 runs in
            # place: it evaluates them and phase 3 undoes it) or its live interactions, and their
            # spheres' data, into the buffers
            direct = live[ch] * DIRECT_DEN >= (k1 - k0) * DIRECT_NUM
            nl = 0
            for k in range(k0, k1):
                idx[nl] = k
                nl += direct | (state[k] != DEAD)
            for c in range(nl):
                # unsigned indices: numba adds no negative-index wrap-around to the loads they address
                k = np.uint64(idx[c])
                a = np.uint64(ia[k])
                b = np.uint64(ib[k])
                ra = radius[a]
                rb = radius[b]
                bra[c] = ra
                brb[c] = rb
                a3 = np.uint64(3) * a
                b3 = np.uint64(3) * b
                bdx[c] = pp[b3] - pp[a3]
                bdy[c] = pp[b3 + one] - pp[a3 + one]
                bdz[c] = pp[b3 + two] - pp[a3 + two]
                bvx[c] = vv[b3] - vv[a3]
                bvy[c] = vv[b3 + one] - vv[a3 + one]
                bvz[c] = vv[b3 + two] - vv[a3 + two]
                wa0 = ww[a3]
                wa1 = ww[a3 + one]
                wa2 = ww[a3 + two]
                wb0 = ww[b3]
                wb1 = ww[b3 + one]
                wb2 = ww[b3 + two]
                bwx[c] = wa0 + wb0
                bwy[c] = wa1 + wb1
                bwz[c] = wa2 + wb2
                bqx[c] = rb * wb0 + ra * wa0
                bqy[c] = rb * wb1 + ra * wa1
                bqz[c] = rb * wb2 + ra * wa2
            if direct:
                # (nearly) every slot live, the common chunk: phase 2 straight on the consecutive slots,
                # the old values kept in the buffers for the rare and the erased ones, which phase 3
                # puts back first
                sv = ss[3 * k0:3 * k1]
                ov = oo[3 * k0:3 * k1]
                stv = state[k0:k1]
                idv = init_d[k0:k1]
                fv = fn_out[k0:k1]
                pv = pen_out[k0:k1]
                for c in range(nl):
                    s0 = sv[3 * c]
                    s1 = sv[3 * c + 1]
                    s2 = sv[3 * c + 2]
                    o0 = ov[3 * c]
                    o1 = ov[3 * c + 1]
                    o2 = ov[3 * c + 2]
                    bs0[c] = s0
                    bs1[c] = s1
                    bs2[c] = s2
                    bo0[c] = o0
                    bo1[c] = o1
                    bo2[c] = o2
                    bfn[c] = fv[c]
                    bpen[c] = pv[c]
                    st = stv[c]
                    sx, sy, sz, nx, ny, nz, fn, pen, r = _common_case(
                        st, bra[c], brb[c], bdx[c], bdy[c], bdz[c], bvx[c], bvy[c], bvz[c], bwx[c], bwy[c],
                        bwz[c], bqx[c], bqy[c], bqz[c], s0, s1, s2, o0, o1, o2, idv[c], dt, mat)
                    rare[c] = r | (st == DEAD)
                    sv[3 * c] = sx
                    sv[3 * c + 1] = sy
                    sv[3 * c + 2] = sz
                    ov[3 * c] = nx
                    ov[3 * c + 1] = ny
                    ov[3 * c + 2] = nz
                    fv[c] = fn
                    pv[c] = pen
                n_rare = 0
                for c in range(nl):
                    n_rare += rare[c]
                if n_rare == 0:
                    continue
                for c in range(nl):
                    if rare[c] != 0:
                        k = k0 + c
                        u = np.uint64(k)
                        _put(u, shear, normal, fn_out, pen_out, bs0[c], bs1[c], bs2[c], bo0[c], bo1[c], bo2[c],
                             bfn[c], bpen[c])
                        if state[u] == DEAD:  # an erased slot: as it was
                            continue
                        law_one(k, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel, radius, dt,
                                 mat, step, n_bond_slots, bond_of, broken_mode, broken_step, fn_out, pen_out)
                        if k < n_bond_slots and broken_step[bond_of[k]] == step:
                            n_broken += 1
                            chunk_broke[ch] = 1
                continue
            # a sparser chunk: its live interactions' own state into the buffers, phase 2 there
            for c in range(nl):
                k = np.uint64(idx[c])
                k3 = np.uint64(3) * k
                bst[c] = state[k]
                bid[c] = init_d[k]
                bs0[c] = ss[k3]
                bs1[c] = ss[k3 + one]
                bs2[c] = ss[k3 + two]
                bo0[c] = oo[k3]
                bo1[c] = oo[k3 + one]
                bo2[c] = oo[k3 + two]
            for c in range(nl):
                sx, sy, sz, nx, ny, nz, fn, pen, r = _common_case(
                    bst[c], bra[c], brb[c], bdx[c], bdy[c], bdz[c], bvx[c], bvy[c], bvz[c], bwx[c], bwy[c],
                    bwz[c], bqx[c], bqy[c], bqz[c], bs0[c], bs1[c], bs2[c], bo0[c], bo1[c], bo2[c], bid[c], dt, mat)
                rare[c] = r
                bsx[c] = sx
                bsy[c] = sy
                bsz[c] = sz
                bnx[c] = nx
                bny[c] = ny
                bnz[c] = nz
                bfn[c] = fn
                bpen[c] = pen
            # phase 3 (scalar): results back into the interaction arrays; the rare ones by the whole law
            for c in range(nl):
                k = idx[c]
                if rare[c] != 0:
                    law_one(k, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel, radius, dt,
                             mat, step, n_bond_slots, bond_of, broken_mode, broken_step, fn_out, pen_out)
                    if k < n_bond_slots and broken_step[bond_of[k]] == step:
                        n_broken += 1
                        chunk_broke[ch] = 1
                    continue
                _put(np.uint64(k), shear, normal, fn_out, pen_out, bsx[c], bsy[c], bsz[c], bnx[c], bny[c], bnz[c],
                     bfn[c], bpen[c])
        broken[part] = n_broken
    return broken.sum()


@njit(**PAR_FLAGS)
def mark_new_contacts(cand_order, cand_a, cand_b, cand_link, state, pos, radius, flag):
    """Flag candidate pairs that touch (|xb-xa| < Ra+Rb) and have no live interaction.

    Returns the number flagged.  ``cand_link[c]`` is the interaction index of
    candidate ``c`` or -1.  The candidates are visited in ``cand_order``
    (:func:`jcfpm.core.integrate.candidate_order`: those linked to a live interaction at the last
    neighbour-list build first), each flag written at its candidate's own index.
    """
    n_new = 0
    for j in prange(cand_order.shape[0]):
        c = cand_order[j]
        flag[c] = 0
        k = cand_link[c]
        if k >= 0 and state[k] != DEAD:
            continue
        a = cand_a[c]
        b = cand_b[c]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        s = radius[a] + radius[b]
        if dx * dx + dy * dy + dz * dz < s * s:
            flag[c] = 1
            n_new += 1
    return n_new


@njit(**JIT_FLAGS)
def append_new_contacts(flag, need, cand_a, cand_b, cand_link, n_act, ia, ib, state,
                        init_d, dmax, shear, normal, pos, radius):
    """Append the ``need`` flagged candidates as frictional contacts (in candidate order).

    A new contact is stress-free at detection (``init_d`` = its penetration) and uses
    the residual friction angle, as Yade does.  Returns the new interaction count,
    or -1 if the capacity is exhausted (nothing appended then).  The flags are read eight at a
    time (one 64-bit word, passed over when 0): a step flags some tens of the candidates.
    """
    cap = ia.shape[0]
    if n_act + need > cap:
        return -1
    n_words = flag.shape[0] // 8
    words = flag[:8 * n_words].view(np.uint64)
    for w in range(n_words + 1):
        if w < n_words and words[w] == 0:
            continue
        for c in range(8 * w, min(8 * w + 8, flag.shape[0])):
            if flag[c] == 0:
                continue
            a = cand_a[c]
            b = cand_b[c]
            k = n_act
            n_act += 1
            cand_link[c] = k
            dx = pos[b, 0] - pos[a, 0]
            dy = pos[b, 1] - pos[a, 1]
            dz = pos[b, 2] - pos[a, 2]
            dist = np.sqrt(dx * dx + dy * dy + dz * dz)
            ia[k] = a
            ib[k] = b
            state[k] = FRICTIONAL
            init_d[k] = radius[a] + radius[b] - dist
            if dmax.shape[0] > 0:  # empty without softening (unused_arrays)
                dmax[k] = 0.0
            shear[k, 0] = 0.0
            shear[k, 1] = 0.0
            shear[k, 2] = 0.0
            normal[k, 0] = dx / dist
            normal[k, 1] = dy / dist
            normal[k, 2] = dz / dist
    return n_act


# ----------------------------------------------------------------------------- step loop
#: :func:`run_steps` asks for a neighbour-list rebuild once the two largest displacements add up to this
#: share of the Verlet margin (a hair under 1: round-off in the distances; the test of one sphere
#: against half the margin rebuilt as often for one sphere squeezed out of a loaded layer, at about
#: 1 m/s, as for the whole specimen)
REBUILD_SHARE = 1.0 - 1e-6
#: return codes of :func:`run_steps`
DONE = 0
REBUILD = 1
GROW = 2
GROW_CRACKS = 3


@njit(**JIT_FLAGS)
def run_steps(n_steps, step0, resume, n_act, n_bond_slots, n_csr,
              ia, ib, state, init_d, dmax, shear, normal, fn, pen,
              bond_of, broken_mode, broken_step, cracks, ptr, ent, cand_order, cand_a, cand_b, cand_link, flag,
              pos, vel, angvel, radius, mass, inertia, fixed, f_ext, has_ext, f, t, pos_ref,
              dt, damping, mat, rebuild_disp, walls, clumps):
    """Advance ``n_steps`` steps from step number ``step0`` without returning to Python.

    One step, in Yade's engine order: detect new contacts -> law on every interaction (and the
    records of the bonds it broke into the crack log ``cracks`` = ``(n_cracks (1,) int64, bond, a, b,
    point, normal, energy)``, :func:`record_cracks`) -> sum forces on spheres (core reduction) ->
    rigid walls' contacts, if the scene has walls (``walls``: :func:`jcfpm.core.walls.kernel_args`)
    -> leapfrog with damping and the scene's boundary (core integrator) -> the clumps as rigid bodies, if
    the scene has clumps (``clumps``: :func:`jcfpm.core.clumps.kernel_args`).  Returns
    ``(steps_done, code, n_act)``: ``DONE`` when the steps are done, ``REBUILD`` when the two largest
    displacements since the last neighbour-list build (of spheres, or walls: a wall counts as two) add
    up to more than ``rebuild_disp`` (the Verlet margin: no pair farther apart than that then can have
    closed its gap; after finishing that step), ``GROW`` when the interaction arrays are full (before the step, which is
    then redone), ``GROW_CRACKS`` when the crack log is full (after the law, before its records:
    the caller grows the log, records the step's cracks and calls again with ``resume`` set, which
    takes the first step up after the law).
    """
    n = pos.shape[0]
    has_walls = walls[0].shape[0] > 0
    has_clumps = clumps[0].shape[0] > 1
    n_cracks, crack_bond, crack_a, crack_b, crack_point, crack_normal, crack_energy = cracks
    chunk_broke = np.zeros((ia.shape[0] + CHUNK - 1) // CHUNK, dtype=np.uint8)  # the law's for the records
    for s in range(n_steps):
        if not (resume and s == 0):
            n_new = mark_new_contacts(cand_order, cand_a, cand_b, cand_link, state, pos, radius, flag)
            if n_new > 0:
                r = append_new_contacts(flag, n_new, cand_a, cand_b, cand_link, n_act, ia, ib, state,
                                        init_d, dmax, shear, normal, pos, radius)
                if r < 0:
                    return s, GROW, n_act
                n_act = r
            n_broken = interaction_forces(n_act, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel,
                                          radius, dt, mat, step0 + s, n_bond_slots, bond_of, broken_mode, broken_step,
                                          fn, pen, chunk_broke)
            if n_broken > 0:
                r = record_cracks(step0 + s, n_broken, n_bond_slots, bond_of, broken_step, ia, ib, state, init_d,
                                  shear, pos, radius, mat, n_cracks[0], crack_bond, crack_a, crack_b, crack_point,
                                  crack_normal, crack_energy, chunk_broke)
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
        if has_walls:  # a wall's shift as two displacements: a sphere-wall pair closes d_sphere + d_wall
            w2 = wall_shift2(step0 + s + 1, dt, walls)
            m1, m2 = keep_top_two(m1, m2, w2)
            m1, m2 = keep_top_two(m1, m2, w2)
        if np.sqrt(m1) + np.sqrt(m2) > rebuild_disp:
            return s + 1, REBUILD, n_act
    return n_steps, DONE, n_act


# ----------------------------------------------------------------------------- the core's view
#: per-interaction arrays: name -> (trailing shape, dtype); ``ia``, ``ib``, ``state``,
#: ``normal``, ``fn``, ``shear`` and ``pen`` are the ones every law has (the core reads them: the force on b
#: is ``fn normal + shear``)
INTER_ARRAYS = {"ia": ((), np.int32), "ib": ((), np.int32), "state": ((), np.int8),
                "init_d": ((), np.float64), "dmax": ((), np.float64), "pen": ((), np.float64),
                "shear": ((3,), np.float64), "normal": ((3,), np.float64), "fn": ((), np.float64)}


def unused_arrays(params):
    """Names of :data:`INTER_ARRAYS` that these parameters never read (the core keeps them empty,
    0 slots): ``dmax``, the largest opening, serves the softening branch only (``softening`` > 1)."""
    return () if float(params["softening"]) > 1.0 else ("dmax",)


def bond_range(params):
    """Bonds join pairs within ``gamma (Ra + Rb)`` at step 0 (thesis eq. 4.3) [-]."""
    return params["gamma"]


def make_bonds(sc, pairs):
    """Fill the first ``len(pairs)`` interaction slots of scene ``sc`` with stress-free bonds
    (``init_d`` = penetration at creation, negative across a gap)."""
    nb = len(pairs)
    sc.ia[:nb] = pairs[:, 0]
    sc.ib[:nb] = pairs[:, 1]
    sc.state[:nb] = BONDED
    chunk = 1 << 18  # temporaries in chunks: the peak memory is the arrays themselves
    for s in range(0, nb, chunk):
        e = min(s + chunk, nb)
        a, b = sc.ia[s:e], sc.ib[s:e]
        dvec = sc.pos[b] - sc.pos[a]
        dist = np.sqrt(np.sum(dvec ** 2, axis=1))
        sc.init_d[s:e] = sc.radius[a] + sc.radius[b] - dist
        sc.normal[s:e] = dvec / dist[:, None]


def _cracks(sc):
    return (sc.n_cracks, sc.crack_bond, sc.crack_a, sc.crack_b, sc.crack_point, sc.crack_normal, sc.crack_energy)


def record_step_cracks(sc, step, n_new=None):
    """Records of the ``n_new`` bonds broken at ``step`` (counted here if not given) into the crack log
    of ``sc`` (grown as needed)."""
    if n_new is None:
        n_new = int(np.count_nonzero(sc.broken_step[: sc.n_bonds] == step))
    while True:
        r = record_cracks(step, n_new, sc.n_bond_slots, sc.bond_of, sc.broken_step, sc.ia, sc.ib, sc.state,
                          sc.init_d, sc.shear, sc.pos, sc.radius, sc.mat, int(sc.n_cracks[0]), sc.crack_bond,
                          sc.crack_a, sc.crack_b, sc.crack_point, sc.crack_normal, sc.crack_energy,
                          all_chunks(sc.n_bond_slots))
        if r >= 0:
            sc.n_cracks[0] = r
            return
        sc.grow_crack_log(-r)


def advance(sc, n_steps, damping, resume=False):
    """One call of :func:`run_steps` on scene ``sc``: ``(steps_done, code, n_act)``."""
    return run_steps(n_steps, sc.step, resume, sc.n_act, sc.n_bond_slots, sc.n_csr,
                     sc.ia, sc.ib, sc.state, sc.init_d, sc.dmax, sc.shear, sc.normal,
                     sc.fn, sc.pen, sc.bond_of, sc.broken_mode, sc.broken_step, _cracks(sc), sc.ptr, sc.ent,
                     sc.cand_order, sc.cand_a, sc.cand_b, sc.cand_link, sc.flag,
                     sc.pos, sc.vel, sc.angvel, sc.radius, sc.mass, sc.inertia,
                     sc.fixed, sc.f_ext, sc.has_ext, sc.f, sc.t, sc.pos_ref,
                     sc.dt, damping, sc.mat, REBUILD_SHARE * sc.margin, _walls.kernel_args(sc),
                     _clumps.kernel_args(sc))


def compute_forces(sc, step=0):
    """The law on every interaction of ``sc`` (with the records of the bonds it breaks, at ``step``)
    and the sphere sums ``f``, ``t`` (with the walls' contacts, the walls where they stand at
    ``step``), without moving anything (updates the interactions' own state)."""
    n_broken = interaction_forces(sc.n_act, sc.ia, sc.ib, sc.state, sc.init_d, sc.dmax, sc.shear, sc.normal,
                                  sc.pos, sc.vel, sc.angvel, sc.radius, sc.dt, sc.mat, step, sc.n_bond_slots,
                                  sc.bond_of, sc.broken_mode, sc.broken_step, sc.fn, sc.pen, all_chunks(sc.n_act))
    if n_broken:
        record_step_cracks(sc, step, n_broken)
    gather_forces(sc.n, sc.ptr, sc.ent, sc.fn, sc.shear, sc.normal, sc.pen, sc.radius, sc.f, sc.t)
    if sc.n_act > sc.n_csr:
        add_tail_forces(sc.n_csr, sc.n_act, sc.ia, sc.ib, sc.fn, sc.shear, sc.normal, sc.pen, sc.radius, sc.f, sc.t)
    if _walls.n_walls(sc):
        wall_forces(step, sc.dt, _walls.kernel_args(sc), sc.pos, sc.vel, sc.angvel, sc.radius, sc.f, sc.t)


def elastic_energy(sc):
    """Elastic energy stored in the live interactions of ``sc``, normal + shear [J]."""
    return float(elastic_energy_kernel(sc.n_act, sc.ia, sc.ib, sc.state, sc.init_d, sc.shear, sc.pos,
                                       sc.radius, sc.mat))


def broken_counts(sc):
    """(tensile, shear) ruptures of the step-0 bonds so far."""
    bm = sc.broken_mode
    return int(np.count_nonzero(bm == MODE_TENSILE)), int(np.count_nonzero(bm == MODE_SHEAR))
