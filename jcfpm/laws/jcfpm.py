"""JCFPM contact law: numba kernels only (no config, files or prints).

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
  becomes frictional (``fs_max = fn_max = 0``, ``tan(phi) -> tan(phi_c)``, eq. 3.14), or
  is erased if ``D < 0``;
- a frictional (broken or never bonded) contact is erased as soon as ``D < 0``;
- force on b ``f = Fn n + Fs``, on a ``-f``; torque on body k ``(Rk - pen/2) n x (-f)``.

One material (the thesis' case): stiffness, strengths and friction are derived from
the radii and the interaction state in the kernel, not stored per interaction.

Interaction ``state``: 0 erased, 1 cohesive bond, 2 frictional contact.
"""
import numpy as np
from numba import njit, prange

from ._jit import JIT_FLAGS, PAR_FLAGS

DEAD = 0
BONDED = 1
FRICTIONAL = 2

MODE_NONE = 0
MODE_TENSILE = 1
MODE_SHEAR = 2


@njit(**JIT_FLAGS)
def pair_stiffness(ra, rb, young_a, young_b, poisson_a, poisson_b):
    """kn, ks [N/m] of a pair (thesis eq. 4.4-4.5; Yade Ip2_JCFpmMat_JCFpmMat_JCFpmPhys)."""
    ea = young_a * ra
    eb = young_b * rb
    kn = 2.0 * ea * eb / (ea + eb)
    sa = ea * poisson_a
    sb = eb * poisson_b
    ks = 2.0 * sa * sb / (sa + sb)
    return kn, ks


@njit(**JIT_FLAGS)
def elastic_energy(n_act, ia, ib, state, init_d, shear, pos, radius, young, poisson):
    """Elastic energy [J] stored in the live interactions ``0..n_act-1``: ``1/2 kn D^2`` (eq. 3.8)
    plus ``1/2 |Fs|^2 / ks`` (eq. 3.12), kn and ks of eq. 4.4-4.5; summed in interaction order."""
    e = 0.0
    for k in range(n_act):
        if state[k] == DEAD:
            continue
        a = ia[k]
        b = ib[k]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        d = radius[a] + radius[b] - np.sqrt(dx * dx + dy * dy + dz * dz) - init_d[k]
        kn, ks = pair_stiffness(radius[a], radius[b], young, young, poisson, poisson)
        e += 0.5 * kn * d * d + 0.5 * (shear[k, 0] ** 2 + shear[k, 1] ** 2 + shear[k, 2] ** 2) / ks
    return e


@njit(**JIT_FLAGS)
def _zero(force, pen_out, k):
    force[k, 0] = 0.0
    force[k, 1] = 0.0
    force[k, 2] = 0.0
    pen_out[k] = 0.0


@njit(**PAR_FLAGS)
def interaction_forces(n_act, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel,
                       radius, dt, young, poisson, t_strength, cohesion, tan_b, tan_c,
                       zeta, step, n_bonds, broken_mode, broken_step, force, pen_out):
    """Evaluate the JCFPM law on interactions ``0..n_act-1`` (one step).

    One material: ``kn``, ``ks`` (eq. 4.4-4.5), ``fn_max = t A``, ``fs_max = c A`` and
    ``tan(phi)`` follow from the radii and the state (bond: ``tan_b``, frictional:
    ``tan_c``), so they are computed here rather than stored: the kernel is limited
    by memory traffic.  Updates each interaction's own state (``state``, ``shear``
    (m,3) [N], ``normal`` (m,3), ``dmax`` [m], breakage records of bonds
    ``k < n_bonds``) and writes its force on b, ``force`` (m,3) [N], and the
    penetration ``pen_out`` [m] (lever arm of sphere i: ``R_i - pen/2``).  Each
    iteration touches only its own interaction: no shared writes, so the result does
    not depend on thread scheduling.
    """
    for k in prange(n_act):
        st = state[k]
        if st == DEAD:
            continue
        a = ia[k]
        b = ib[k]
        ra = radius[a]
        rb = radius[b]
        dx = pos[b, 0] - pos[a, 0]
        dy = pos[b, 1] - pos[a, 1]
        dz = pos[b, 2] - pos[a, 2]
        dist = np.sqrt(dx * dx + dy * dy + dz * dz)
        inv = 1.0 / dist  # one division on the critical path instead of four
        nx = dx * inv
        ny = dy * inv
        nz = dz * inv
        pen = ra + rb - dist
        d = pen - init_d[k]
        knk = 2.0 * young * ra * rb / (ra + rb)
        if st == BONDED:
            rmin = min(ra, rb)
            area = np.pi * rmin * rmin
            fn_max = t_strength * area
            fs_max = cohesion * area
            tan_phi = tan_b
        else:
            fn_max = 0.0
            fs_max = 0.0
            tan_phi = tan_c
        if d < 0.0:
            if st != BONDED:
                state[k] = DEAD
                _zero(force, pen_out, k)
                continue
            if fn_max > 0.0 and -d > zeta * fn_max / knk:
                state[k] = DEAD
                if k < n_bonds:
                    broken_mode[k] = MODE_TENSILE
                    broken_step[k] = step
                _zero(force, pen_out, k)
                continue
        fn = knk * d
        if d < 0.0 and zeta > 1.0:
            # softening branch (eq. 3.11), with secant unloading from the largest opening
            dt_el = fn_max / knk
            u = -d
            if u > dmax[k]:
                dmax[k] = u
            um = dmax[k]
            if um > dt_el:
                env = fn_max * (zeta * dt_el - um) / ((zeta - 1.0) * dt_el)
                fn = -env * u / um

        # rotate the stored shear force into the current contact plane (ScGeom::rotate)
        ox = normal[k, 0]
        oy = normal[k, 1]
        oz = normal[k, 2]
        ax = oy * nz - oz * ny
        ay = oz * nx - ox * nz
        az = ox * ny - oy * nx
        sx = shear[k, 0]
        sy = shear[k, 1]
        sz = shear[k, 2]
        cx = sy * az - sz * ay
        cy = sz * ax - sx * az
        cz = sx * ay - sy * ax
        sx -= cx
        sy -= cy
        sz -= cz
        ang = 0.5 * dt * (ox * (angvel[a, 0] + angvel[b, 0]) + oy * (angvel[a, 1] + angvel[b, 1])
                          + oz * (angvel[a, 2] + angvel[b, 2]))
        tx = ang * ox
        ty = ang * oy
        tz = ang * oz
        cx = sy * tz - sz * ty
        cy = sz * tx - sx * tz
        cz = sx * ty - sy * tx
        sx -= cx
        sy -= cy
        sz -= cz

        # incremental shear displacement at the contact point (ScGeom::getIncidentVel)
        alpha = (ra + rb) * inv
        wa0 = angvel[a, 0]
        wa1 = angvel[a, 1]
        wa2 = angvel[a, 2]
        wb0 = angvel[b, 0]
        wb1 = angvel[b, 1]
        wb2 = angvel[b, 2]
        # wb x (-rb n) - wa x (ra n) = -(rb wb + ra wa) x n
        qx = rb * wb0 + ra * wa0
        qy = rb * wb1 + ra * wa1
        qz = rb * wb2 + ra * wa2
        rvx = alpha * (vel[b, 0] - vel[a, 0]) - (qy * nz - qz * ny)
        rvy = alpha * (vel[b, 1] - vel[a, 1]) - (qz * nx - qx * nz)
        rvz = alpha * (vel[b, 2] - vel[a, 2]) - (qx * ny - qy * nx)
        rn = rvx * nx + rvy * ny + rvz * nz
        ksdt = poisson * knk * dt
        sx -= ksdt * (rvx - rn * nx)
        sy -= ksdt * (rvy - rn * ny)
        sz -= ksdt * (rvz - rn * nz)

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
                if k < n_bonds:
                    broken_mode[k] = MODE_SHEAR
                    broken_step[k] = step
                if d < 0.0:
                    state[k] = DEAD
                    _zero(force, pen_out, k)
                    continue
                state[k] = FRICTIONAL

        shear[k, 0] = sx
        shear[k, 1] = sy
        shear[k, 2] = sz
        normal[k, 0] = nx
        normal[k, 1] = ny
        normal[k, 2] = nz
        force[k, 0] = fn * nx + sx
        force[k, 1] = fn * ny + sy
        force[k, 2] = fn * nz + sz
        pen_out[k] = pen


@njit(**PAR_FLAGS)
def mark_new_contacts(cand_a, cand_b, cand_link, state, pos, radius, flag):
    """Flag candidate pairs that touch (|xb-xa| < Ra+Rb) and have no live interaction.

    Returns the number flagged.  ``cand_link[c]`` is the interaction index of
    candidate ``c`` or -1.
    """
    n_new = 0
    for c in prange(cand_a.shape[0]):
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
def append_new_contacts(flag, cand_a, cand_b, cand_link, n_act, ia, ib, state,
                        init_d, dmax, shear, normal, pos, radius):
    """Append the flagged candidates as frictional contacts (in candidate order).

    A new contact is stress-free at detection (``init_d`` = its penetration) and uses
    the residual friction angle, as Yade does.  Returns the new interaction count,
    or -1 if the capacity is exhausted (nothing appended then).
    """
    cap = ia.shape[0]
    need = 0
    for c in range(flag.shape[0]):
        need += flag[c]
    if n_act + need > cap:
        return -1
    for c in range(flag.shape[0]):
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
        dmax[k] = 0.0
        shear[k, 0] = 0.0
        shear[k, 1] = 0.0
        shear[k, 2] = 0.0
        normal[k, 0] = dx / dist
        normal[k, 1] = dy / dist
        normal[k, 2] = dz / dist
    return n_act
