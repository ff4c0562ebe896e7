"""Clumps: rigid clusters of overlapping spheres, integrated as rigid bodies (numba kernels and their set-up).

A clump's members are ordinary spheres of the scene: the contact law, the neighbour list and the bonds see
them as spheres, except that two members of one clump never interact (:func:`exclude_pairs`: no bond, no
contact).  After the forces are summed on the spheres, :func:`clump_step` moves every clump as one rigid body,
as Yade 2023.02a's ``NewtonIntegrator`` does (``Clump::addForceTorqueFromMembers``, ``Clump::moveMembers``):

- force and torque on the clump: ``F = sum f_i``, ``T = sum (t_i + (q r_i) x f_i)`` over its members in
  member order (with ``f_ext`` added to ``f_i`` when the scene has external forces; ``q r_i`` is Yade's
  ``x_i - X`` up to round-off, and exactly 0 for a one-sphere clump);
- translation: the sphere's leapfrog with Cundall's damping per component (``cundallDamp2nd``);
- rotation of an aspherical clump (unequal principal moments, no rotation blocked): Yade's default
  ``exactAsphericalRot`` (Fincham 1992, ``leapfrogAsphericalRotate``): the torque damped to first order,
  ``T_i *= 1 - damping sign(T_i w_i)``, the angular momentum ``L`` integrated in the global frame and the
  orientation quaternion ``q`` advanced at mid-step; otherwise (equal moments, or a rotation blocked) the
  sphere's rule on ``w`` with ``I`` per principal axis and ``q`` turned by ``|w| dt`` about ``w``;
- members: ``x_i = X + q r_i``, ``v_i = V + w x (x_i - X)``, ``w_i = w`` (``r_i`` its position in the clump's
  principal frame).

Mass properties (:func:`mass_properties`, Yade's ``Clump::updateProperties``): a one-sphere clump has the
sphere's mass and inertia and the identity orientation (so it moves bit for bit as the sphere would); members
that overlap (by more than 0.001 of the smaller radius) are integrated on a regular grid of cell
``min(bounding box edge) / discretization`` (the union counted once); members that do not overlap are summed
with the parallel-axis theorem.  The principal axes come from the eigenvectors of the inertia tensor about
the centroid (a right-handed frame).

Boundary: the scene sets ``fixed`` and the velocities of spheres; a clump takes them from its members
(:func:`sync_boundary`, called before every call of the step loop): a degree of freedom blocked on any
member is blocked on the clump, and a velocity the scene gives a member (a change since the clumps last
moved it) is given to its clump: along a blocked degree of freedom as the member has it, along a free one as
the members' mass-weighted mean.

Scene arrays (all checkpointed with the scene; empty without clumps, :func:`no_clumps`): ``clump_of`` (n,)
int32 (the clump of each sphere, -1 for a sphere on its own), ``clump_ptr`` (nc+1,) int64 and ``clump_mem``
int32 (clump c's members, stored order, are ``clump_mem[clump_ptr[c]:clump_ptr[c+1]]``), ``clump_rel``
(members, 3) [m], ``clump_pos``, ``clump_vel`` [m/s], ``clump_angvel`` [rad/s], ``clump_angmom`` [kg m^2/s]
(nc, 3), ``clump_ori`` (nc, 4) (w, x, y, z), ``clump_mass`` (nc,) [kg], ``clump_inertia`` (nc, 3)
[kg m^2] (principal), ``clump_fixed`` (nc, 6) uint8 and ``clump_aspherical`` (nc,) uint8.
"""
import math

import numpy as np
from numba import njit, prange

from .integrate import damped_acceleration, keep_top_two, top_two
from .jit import JIT_FLAGS, PAR_FLAGS

CLUMP_ARRAYS = ("clump_of", "clump_ptr", "clump_mem", "clump_rel", "clump_pos", "clump_vel", "clump_angvel",
                "clump_angmom", "clump_ori", "clump_mass", "clump_inertia", "clump_fixed", "clump_aspherical",
                "clump_member_vel", "clump_member_angvel")

#: members overlapping by more than this share of the smaller radius make a clump "intersecting" (Yade's rule)
OVERLAP_SHARE = 0.001


def no_clumps(sc):
    """Give scene ``sc`` the (empty) clump arrays of a scene of spheres only."""
    sc.clump_of = np.full(sc.n, -1, dtype=np.int32)
    sc.clump_ptr = np.zeros(1, dtype=np.int64)
    sc.clump_mem = np.zeros(0, dtype=np.int32)
    sc.clump_rel = np.zeros((0, 3))
    sc.clump_member_vel = np.zeros((0, 3))
    sc.clump_member_angvel = np.zeros((0, 3))
    for name in ("clump_pos", "clump_vel", "clump_angvel", "clump_angmom"):
        setattr(sc, name, np.zeros((0, 3)))
    sc.clump_ori = np.zeros((0, 4))
    sc.clump_mass = np.zeros(0)
    sc.clump_inertia = np.zeros((0, 3))
    sc.clump_fixed = np.zeros((0, 6), dtype=np.uint8)
    sc.clump_aspherical = np.zeros(0, dtype=np.uint8)


def n_clumps(sc):
    return len(sc.clump_ptr) - 1


def check_clump_ids(clump_id, n):
    """``clump_id`` (n,) as int64, checked: -1 (a sphere on its own) or a clump number; raises ValueError."""
    ids = np.asarray(clump_id)
    if ids.shape != (n,):
        raise ValueError(f"clump_id: {ids.shape} values for {n} spheres")
    if not np.issubdtype(ids.dtype, np.integer):
        raise ValueError("clump_id: integers expected (-1: a sphere on its own)")
    if ids.size and ids.min() < -1:
        raise ValueError(f"clump_id: {int(ids.min())} is not a clump number (>= 0) or -1")
    return ids.astype(np.int64)


@njit(**JIT_FLAGS)
def grid_mass(pos, rad, rho, discretization):
    """Mass [kg], static moment [kg m] and inertia tensor about the origin [kg m^2] of the union of spheres
    ``pos`` (k, 3), ``rad`` (k,), on Yade's grid (``Clump::updateProperties``, cell centres, each cell
    counted once)."""
    lo = np.empty(3)
    hi = np.empty(3)
    for c in range(3):
        lo[c] = np.min(pos[:, c] - rad)
        hi[c] = np.max(pos[:, c] + rad)
    dx = min(hi[0] - lo[0], min(hi[1] - lo[1], hi[2] - lo[2])) / discretization
    dv = dx * dx * dx
    m_cell = rho * dv
    M = 0.0
    S = np.zeros(3)
    I = np.zeros((3, 3))
    x = lo[0] + dx / 2.0
    while x < hi[0]:
        y = lo[1] + dx / 2.0
        while y < hi[1]:
            z = lo[2] + dx / 2.0
            while z < hi[2]:
                for j in range(pos.shape[0]):
                    ddx = x - pos[j, 0]
                    ddy = y - pos[j, 1]
                    ddz = z - pos[j, 2]
                    if ddx * ddx + ddy * ddy + ddz * ddz < rad[j] * rad[j]:
                        M += m_cell
                        S[0] += m_cell * x
                        S[1] += m_cell * y
                        S[2] += m_cell * z
                        r2 = x * x + y * y + z * z
                        own = m_cell * dx * dx / 6.0  # the cell's own inertia (a cube of edge dx)
                        I[0, 0] += m_cell * (r2 - x * x) + own
                        I[1, 1] += m_cell * (r2 - y * y) + own
                        I[2, 2] += m_cell * (r2 - z * z) + own
                        I[0, 1] -= m_cell * x * y
                        I[0, 2] -= m_cell * x * z
                        I[1, 2] -= m_cell * y * z
                        break
                z += dx
            y += dx
        x += dx
    I[1, 0] = I[0, 1]
    I[2, 0] = I[0, 2]
    I[2, 1] = I[1, 2]
    return M, S, I


def _overlapping(pos, rad):
    for i in range(len(rad)):
        d = np.linalg.norm(pos[i + 1:] - pos[i], axis=1)
        if np.any(rad[i] + rad[i + 1:] - d > OVERLAP_SHARE * np.minimum(rad[i], rad[i + 1:])):
            return True
    return False


def quaternion_from_matrix(R):
    """Unit quaternion (w, x, y, z) of the proper rotation matrix ``R`` (columns: the body axes in world
    coordinates)."""
    t = np.trace(R)
    if t > 0.0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    return q / np.linalg.norm(q)


def mass_properties(pos, rad, rho, discretization):
    """``(mass [kg], centroid (3,) [m], principal moments (3,) [kg m^2], orientation (w, x, y, z), aspherical)``
    of a clump of spheres ``pos`` (k, 3) [m], ``rad`` (k,) [m] of density ``rho`` [kg/m^3] (module docstring:
    one sphere as itself; overlapping members on a grid of ``discretization`` cells across the smallest
    edge of their bounding box; others by the parallel-axis theorem)."""
    pos = np.asarray(pos, dtype=np.float64)
    rad = np.asarray(rad, dtype=np.float64)
    if len(rad) == 1:
        m = rho * 4.0 / 3.0 * math.pi * rad[0] ** 3
        i0 = 0.4 * m * rad[0] ** 2
        return m, pos[0].copy(), np.array([i0, i0, i0]), np.array([1.0, 0.0, 0.0, 0.0]), False
    if _overlapping(pos, rad):
        if discretization < 1:
            raise ValueError(f"clump_discretization = {discretization}: overlapping members need >= 1 "
                             "grid cells across the clump")
        M, S, Ig = grid_mass(pos, rad, rho, int(discretization))
    else:
        M, S, Ig = 0.0, np.zeros(3), np.zeros((3, 3))
        for x, r in zip(pos, rad):
            m = rho * 4.0 / 3.0 * math.pi * r ** 3
            M += m
            S += m * x
            Ig += 0.4 * m * r * r * np.eye(3) + m * (x @ x * np.eye(3) - np.outer(x, x))
    X = S / M
    Ic = Ig - M * (X @ X * np.eye(3) - np.outer(X, X))  # about the centroid (parallel axes back)
    Ic = 0.5 * (Ic + Ic.T)
    moments, axes = np.linalg.eigh(Ic)
    if np.linalg.det(axes) < 0:  # a right-handed frame: a quaternion describes proper rotations only
        axes[:, 2] = -axes[:, 2]
    q = quaternion_from_matrix(axes)
    aspherical = not (moments[0] == moments[1] == moments[2])
    return M, X, moments, q, aspherical


@njit(inline="always", **JIT_FLAGS)
def _rot(w, ux, uy, uz, v0, v1, v2):
    """The quaternion (w, ux, uy, uz) applied to the vector (v0, v1, v2), as Eigen computes it
    (``v + 2 w (u x v) + 2 u x (u x v)``: exact for a unit quaternion)."""
    tx = uy * v2 - uz * v1
    ty = uz * v0 - ux * v2
    tz = ux * v1 - uy * v0
    tx += tx
    ty += ty
    tz += tz
    return (v0 + w * tx + (uy * tz - uz * ty), v1 + w * ty + (uz * tx - ux * tz), v2 + w * tz + (ux * ty - uy * tx))


@njit(inline="always", **JIT_FLAGS)
def rotate(q, v0, v1, v2):
    """``q v`` for the quaternion ``q`` = (w, x, y, z) and the vector (v0, v1, v2) (:func:`_rot`)."""
    return _rot(q[0], q[1], q[2], q[3], v0, v1, v2)


@njit(inline="always", **JIT_FLAGS)
def rotate_back(q, v0, v1, v2):
    """``conj(q) v``: a global vector in the clump's principal frame."""
    return _rot(q[0], -q[1], -q[2], -q[3], v0, v1, v2)


@njit(**PAR_FLAGS)
def clump_step(ptr, mem, rel, cpos, cvel, cangvel, cangmom, cori, cmass, cinertia, cfixed, casph,
               f, t, f_ext, has_ext, pos, vel, angvel, pos_ref, dt, damping):
    """One leapfrog step of every clump from its members' forces ``f``, ``t`` (n, 3) (module docstring), the
    members then put where the clump carries them.  Returns the two largest squared displacements of a member
    since ``pos_ref`` (as :func:`jcfpm.core.integrate.leapfrog`).  Each clump is one thread's, its members
    summed in member order: the same bits at any thread count.  Scalars only inside the loop (no array is
    allocated per clump)."""
    nc = ptr.shape[0] - 1
    d_first = np.zeros(nc)
    d_second = np.zeros(nc)
    for c in prange(nc):
        X0 = cpos[c, 0]
        X1 = cpos[c, 1]
        X2 = cpos[c, 2]
        qw = cori[c, 0]  # the orientation as scalars (no array view per clump)
        qx = cori[c, 1]
        qy = cori[c, 2]
        qz = cori[c, 3]
        F0 = 0.0
        F1 = 0.0
        F2 = 0.0
        T0 = 0.0
        T1 = 0.0
        T2 = 0.0
        for e in range(ptr[c], ptr[c + 1]):
            i = mem[e]
            fx = f[i, 0]
            fy = f[i, 1]
            fz = f[i, 2]
            if has_ext:
                fx += f_ext[i, 0]
                fy += f_ext[i, 1]
                fz += f_ext[i, 2]
            # the member's arm where the clump put it (leapfrog has since moved the member as a free sphere)
            rx, ry, rz = _rot(qw, qx, qy, qz, rel[e, 0], rel[e, 1], rel[e, 2])
            F0 += fx
            F1 += fy
            F2 += fz
            T0 += t[i, 0] + (ry * fz - rz * fy)
            T1 += t[i, 1] + (rz * fx - rx * fz)
            T2 += t[i, 2] + (rx * fy - ry * fx)
        m = cmass[c]
        if cfixed[c, 0] == 0:  # translation: the sphere's rule
            cvel[c, 0] = cvel[c, 0] + dt * damped_acceleration(F0, m, cvel[c, 0], dt, damping)
        if cfixed[c, 1] == 0:
            cvel[c, 1] = cvel[c, 1] + dt * damped_acceleration(F1, m, cvel[c, 1], dt, damping)
        if cfixed[c, 2] == 0:
            cvel[c, 2] = cvel[c, 2] + dt * damped_acceleration(F2, m, cvel[c, 2], dt, damping)
        cpos[c, 0] = X0 + dt * cvel[c, 0]
        cpos[c, 1] = X1 + dt * cvel[c, 1]
        cpos[c, 2] = X2 + dt * cvel[c, 2]
        blocked = cfixed[c, 3] != 0 or cfixed[c, 4] != 0 or cfixed[c, 5] != 0
        if casph[c] != 0 and not blocked:  # Fincham 1992 (Yade's leapfrogAsphericalRotate)
            s = T0 * cangvel[c, 0]
            T0 *= 1.0 - damping if s > 0.0 else (1.0 + damping if s < 0.0 else 1.0)
            s = T1 * cangvel[c, 1]
            T1 *= 1.0 - damping if s > 0.0 else (1.0 + damping if s < 0.0 else 1.0)
            s = T2 * cangvel[c, 2]
            T2 *= 1.0 - damping if s > 0.0 else (1.0 + damping if s < 0.0 else 1.0)
            I0 = cinertia[c, 0]
            I1 = cinertia[c, 1]
            I2 = cinertia[c, 2]
            b0, b1, b2 = _rot(qw, -qx, -qy, -qz, cangmom[c, 0] + dt / 2.0 * T0, cangmom[c, 1] + dt / 2.0 * T1,
                              cangmom[c, 2] + dt / 2.0 * T2)
            v0 = b0 / I0
            v1 = b1 / I1
            v2 = b2 / I2
            d0 = (-qx * v0 - qy * v1 - qz * v2) / 2  # Yade's DotQ(angVel, Q)
            d1 = (qw * v0 - qz * v1 + qy * v2) / 2
            d2 = (qz * v0 + qw * v1 - qx * v2) / 2
            d3 = (-qy * v0 + qx * v1 + qw * v2) / 2
            qh0 = qw + dt / 2.0 * d0
            qh1 = qx + dt / 2.0 * d1
            qh2 = qy + dt / 2.0 * d2
            qh3 = qz + dt / 2.0 * d3
            cangmom[c, 0] += dt * T0
            cangmom[c, 1] += dt * T1
            cangmom[c, 2] += dt * T2
            h0, h1, h2 = _rot(qw, -qx, -qy, -qz, cangmom[c, 0], cangmom[c, 1], cangmom[c, 2])
            h0 /= I0
            h1 /= I1
            h2 /= I2
            # Yade's DotQ(angVel, Q_half)
            e0 = (-qh1 * h0 - qh2 * h1 - qh3 * h2) / 2
            e1 = (qh0 * h0 - qh3 * h1 + qh2 * h2) / 2
            e2 = (qh3 * h0 + qh0 * h1 - qh1 * h2) / 2
            e3 = (-qh2 * h0 + qh1 * h1 + qh0 * h2) / 2
            qw += dt * e0
            qx += dt * e1
            qy += dt * e2
            qz += dt * e3
            w0, w1, w2 = _rot(qw, qx, qy, qz, h0, h1, h2)
            cangvel[c, 0] = w0
            cangvel[c, 1] = w1
            cangvel[c, 2] = w2
        else:  # the sphere's rule (Yade: leapfrogSphericalRotate)
            if cfixed[c, 3] == 0:
                cangvel[c, 0] = cangvel[c, 0] + dt * damped_acceleration(T0, cinertia[c, 0], cangvel[c, 0], dt, damping)
            if cfixed[c, 4] == 0:
                cangvel[c, 1] = cangvel[c, 1] + dt * damped_acceleration(T1, cinertia[c, 1], cangvel[c, 1], dt, damping)
            if cfixed[c, 5] == 0:
                cangvel[c, 2] = cangvel[c, 2] + dt * damped_acceleration(T2, cinertia[c, 2], cangvel[c, 2], dt, damping)
            a2 = cangvel[c, 0] ** 2 + cangvel[c, 1] ** 2 + cangvel[c, 2] ** 2
            if a2 != 0.0:
                a = math.sqrt(a2)
                half = 0.5 * a * dt
                sn = math.sin(half) / a
                p0 = math.cos(half)
                p1 = sn * cangvel[c, 0]
                p2 = sn * cangvel[c, 1]
                p3 = sn * cangvel[c, 2]
                q0, q1, q2, q3 = qw, qx, qy, qz
                qw = p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3  # p * q
                qx = p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2
                qy = p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1
                qz = p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0
        nq = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        if nq != 1.0:
            qw /= nq
            qx /= nq
            qy /= nq
            qz /= nq
        cori[c, 0] = qw
        cori[c, 1] = qx
        cori[c, 2] = qy
        cori[c, 3] = qz
        # members (Yade's Clump::moveMembers)
        m1 = 0.0
        m2 = 0.0
        w0 = cangvel[c, 0]
        w1 = cangvel[c, 1]
        w2 = cangvel[c, 2]
        Y0 = cpos[c, 0]
        Y1 = cpos[c, 1]
        Y2 = cpos[c, 2]
        for e in range(ptr[c], ptr[c + 1]):
            i = mem[e]
            r0, r1, r2 = _rot(qw, qx, qy, qz, rel[e, 0], rel[e, 1], rel[e, 2])
            x0 = Y0 + r0
            x1 = Y1 + r1
            x2 = Y2 + r2
            pos[i, 0] = x0
            pos[i, 1] = x1
            pos[i, 2] = x2
            a0 = x0 - Y0
            a1 = x1 - Y1
            a2_ = x2 - Y2
            vel[i, 0] = cvel[c, 0] + (w1 * a2_ - w2 * a1)
            vel[i, 1] = cvel[c, 1] + (w2 * a0 - w0 * a2_)
            vel[i, 2] = cvel[c, 2] + (w0 * a1 - w1 * a0)
            angvel[i, 0] = w0
            angvel[i, 1] = w1
            angvel[i, 2] = w2
            dd0 = x0 - pos_ref[i, 0]
            dd1 = x1 - pos_ref[i, 1]
            dd2 = x2 - pos_ref[i, 2]
            m1, m2 = keep_top_two(m1, m2, dd0 * dd0 + dd1 * dd1 + dd2 * dd2)
        d_first[c] = m1
        d_second[c] = m2
    return top_two(d_first, d_second)


def kernel_args(sc):
    """The clump arrays of ``sc`` in :func:`clump_step`'s order (empty arrays without clumps)."""
    return (sc.clump_ptr, sc.clump_mem, sc.clump_rel, sc.clump_pos, sc.clump_vel, sc.clump_angvel,
            sc.clump_angmom, sc.clump_ori, sc.clump_mass, sc.clump_inertia, sc.clump_fixed, sc.clump_aspherical)


def set_clumps(sc, clump_of, discretization):
    """Make the clumps of scene ``sc`` from ``clump_of`` (n,) (stored order; -1: a sphere on its own): mass
    properties (:func:`mass_properties`, density ``sc.params['density']``), each member's position in its
    clump's frame, the clump at rest."""
    clump_of = np.asarray(clump_of, dtype=np.int64)
    ids = np.unique(clump_of[clump_of >= 0])
    if len(ids) == 0:
        no_clumps(sc)
        return
    dense = np.full(int(ids.max()) + 1, -1, dtype=np.int64)
    dense[ids] = np.arange(len(ids))
    of = np.where(clump_of >= 0, dense[np.maximum(clump_of, 0)], -1)
    members = np.flatnonzero(of >= 0)
    members = members[np.argsort(of[members], kind="stable")]  # grouped by clump, stored order within
    counts = np.bincount(of[members], minlength=len(ids))
    nc = len(ids)
    sc.clump_of = of.astype(np.int32)
    sc.clump_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    sc.clump_mem = members.astype(np.int32)
    sc.clump_rel = np.zeros((len(members), 3))
    sc.clump_member_vel = np.full((len(members), 3), np.nan)  # nothing synchronised yet
    sc.clump_member_angvel = np.full((len(members), 3), np.nan)
    sc.clump_pos = np.zeros((nc, 3))
    sc.clump_vel = np.zeros((nc, 3))
    sc.clump_angvel = np.zeros((nc, 3))
    sc.clump_angmom = np.zeros((nc, 3))
    sc.clump_ori = np.zeros((nc, 4))
    sc.clump_mass = np.zeros(nc)
    sc.clump_inertia = np.zeros((nc, 3))
    sc.clump_fixed = np.zeros((nc, 6), dtype=np.uint8)
    sc.clump_aspherical = np.zeros(nc, dtype=np.uint8)
    rho = float(sc.params["density"])
    for c in range(nc):
        lo, hi = sc.clump_ptr[c], sc.clump_ptr[c + 1]
        mem = sc.clump_mem[lo:hi]
        M, X, moments, q, asph = mass_properties(sc.pos[mem], sc.radius[mem], rho, discretization)
        sc.clump_mass[c], sc.clump_pos[c], sc.clump_inertia[c], sc.clump_ori[c] = M, X, moments, q
        sc.clump_aspherical[c] = asph
        if hi - lo == 1:  # the sphere's own mass and inertia, to the bit; relative position 0
            sc.clump_mass[c] = sc.mass[mem[0]]
            sc.clump_inertia[c] = sc.inertia[mem[0]]
            continue
        for e, i in zip(range(lo, hi), mem):
            sc.clump_rel[e] = rotate_back(q, *(sc.pos[i] - X))
        # the members where the clump puts them (a round-off move, so that positions and state agree)
        for e, i in zip(range(lo, hi), mem):
            sc.pos[i] = X + np.array(rotate(q, *sc.clump_rel[e]))


def sync_boundary(sc):
    """Each clump's blocked degrees of freedom from its members' (module docstring), and its velocity from
    what the scene has set on its members since the clumps last moved (:func:`snapshot`; at the first call
    everything counts as set): a clump with a member the scene gave a new velocity takes, along a blocked
    degree of freedom, that of its first blocked member, and along a free one its members' mass-weighted
    mean (a one-sphere clump its sphere's, to the bit); likewise the angular velocity (the members' mean).
    The members' velocities are then the clump's rigid motion."""
    nc = n_clumps(sc)
    if nc == 0:
        return
    ptr, mem = sc.clump_ptr, sc.clump_mem
    owner = np.repeat(np.arange(nc), np.diff(ptr))
    fixed = np.zeros((nc, 6), dtype=np.uint8)
    np.maximum.at(fixed, owner, sc.fixed[mem])
    sc.clump_fixed[:] = fixed
    single = np.diff(ptr) == 1
    m = sc.mass[mem]
    msum = np.bincount(owner, weights=m, minlength=nc)
    set_angvel = np.zeros(nc, dtype=bool)
    for mine, theirs, target, off in ((sc.vel[mem], sc.clump_member_vel, sc.clump_vel, 0),
                                      (sc.angvel[mem], sc.clump_member_angvel, sc.clump_angvel, 3)):
        changed = np.zeros(nc, dtype=bool)
        np.logical_or.at(changed, owner, np.any(mine != theirs, axis=1))  # NaN snapshot: all changed
        if not changed.any():
            continue
        mean = np.zeros((nc, 3))
        np.add.at(mean, owner, m[:, None] * mine)
        mean /= msum[:, None]
        mean[single] = mine[ptr[:-1][single]]
        target[changed] = mean[changed]
        if off == 3:
            set_angvel = changed
        for k in range(3):  # a blocked degree of freedom: the velocity of its first blocked member
            rows = np.flatnonzero(sc.fixed[mem, off + k] & changed[owner])
            if len(rows):
                c_of = owner[rows]
                _, first_row = np.unique(c_of, return_index=True)
                target[c_of[first_row], k] = mine[rows[first_row], k]
    _member_velocities(ptr, mem, sc.clump_pos, sc.clump_vel, sc.clump_angvel, sc.pos, sc.vel, sc.angvel)
    for c in np.flatnonzero(set_angvel & (sc.clump_aspherical != 0)):  # angular velocity set: L = R I R^T w
        wb = np.array(rotate_back(sc.clump_ori[c], *sc.clump_angvel[c]))
        sc.clump_angmom[c] = rotate(sc.clump_ori[c], *(sc.clump_inertia[c] * wb))
    snapshot(sc)


def snapshot(sc):
    """The members' velocities as the clumps left them (what :func:`sync_boundary` compares with)."""
    if n_clumps(sc):
        sc.clump_member_vel[:] = sc.vel[sc.clump_mem]
        sc.clump_member_angvel[:] = sc.angvel[sc.clump_mem]


@njit(**JIT_FLAGS)
def _member_velocities(ptr, mem, cpos, cvel, cangvel, pos, vel, angvel):
    for c in range(ptr.shape[0] - 1):
        w0 = cangvel[c, 0]
        w1 = cangvel[c, 1]
        w2 = cangvel[c, 2]
        for e in range(ptr[c], ptr[c + 1]):
            i = mem[e]
            a0 = pos[i, 0] - cpos[c, 0]
            a1 = pos[i, 1] - cpos[c, 1]
            a2 = pos[i, 2] - cpos[c, 2]
            vel[i, 0] = cvel[c, 0] + (w1 * a2 - w2 * a1)
            vel[i, 1] = cvel[c, 1] + (w2 * a0 - w0 * a2)
            vel[i, 2] = cvel[c, 2] + (w0 * a1 - w1 * a0)
            angvel[i, 0] = w0
            angvel[i, 1] = w1
            angvel[i, 2] = w2


def exclude_pairs(pairs, clump_of):
    """The rows of ``pairs`` (m, 2) whose spheres are not members of one clump (no bond, no contact
    between them)."""
    if len(clump_of) == 0 or clump_of.max(initial=-1) < 0 or len(pairs) == 0:
        return pairs
    ca, cb = clump_of[pairs[:, 0]], clump_of[pairs[:, 1]]
    keep = (ca < 0) | (ca != cb)
    return pairs if keep.all() else np.ascontiguousarray(pairs[keep])


def kinetic_energy(sc):
    """Translational + rotational kinetic energy [J]: the spheres on their own and in one-sphere clumps as
    spheres, the other clumps as rigid bodies (``0.5 M V^2 + 0.5 w . (R I R^T) w``)."""
    nc = n_clumps(sc)
    if nc == 0:
        sphere = np.ones(sc.n, dtype=bool)
    else:
        size = np.diff(sc.clump_ptr)
        sphere = (sc.clump_of < 0) | (size[np.maximum(sc.clump_of, 0)] == 1)
    if sphere.all():
        e = (0.5 * np.sum(sc.mass * np.sum(sc.vel ** 2, axis=1))
             + 0.5 * np.sum(sc.inertia * np.sum(sc.angvel ** 2, axis=1)))
        return float(e)
    e = (0.5 * np.sum(sc.mass[sphere] * np.sum(sc.vel[sphere] ** 2, axis=1))
         + 0.5 * np.sum(sc.inertia[sphere] * np.sum(sc.angvel[sphere] ** 2, axis=1)))
    rigid = np.flatnonzero(np.diff(sc.clump_ptr) > 1)
    for c in rigid:
        wb = np.array(rotate_back(sc.clump_ori[c], *sc.clump_angvel[c]))
        e += 0.5 * sc.clump_mass[c] * float(sc.clump_vel[c] @ sc.clump_vel[c])
        e += 0.5 * float(np.sum(sc.clump_inertia[c] * wb ** 2))
    return float(e)


@njit(**JIT_FLAGS)
def step_clumps(clumps, f, t, f_ext, has_ext, pos, vel, angvel, pos_ref, dt, damping):
    """:func:`clump_step` on the tuple of :func:`kernel_args` (what the laws' step loops call)."""
    ptr, mem, rel, cpos, cvel, cangvel, cangmom, cori, cmass, cinertia, cfixed, casph = clumps
    return clump_step(ptr, mem, rel, cpos, cvel, cangvel, cangmom, cori, cmass, cinertia, cfixed, casph,
                      f, t, f_ext, has_ext, pos, vel, angvel, pos_ref, dt, damping)
