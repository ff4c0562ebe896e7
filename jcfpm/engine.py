"""The time-step loop: chains the kernels for many steps without returning to Python.

One step, in Yade's engine order: detect new contacts -> JCFPM law on every
interaction -> sum forces on spheres -> leapfrog with damping.  The loop returns to
Python when the requested steps are done (``DONE``), when a sphere has moved more than
half the Verlet margin since the last neighbour-list build (``REBUILD``, after
finishing that step), or when the interaction arrays are full (``GROW``, before the
step, which is then redone).
"""
from numba import njit

from ._jit import JIT_FLAGS
from .contact import append_new_contacts, interaction_forces, mark_new_contacts
from .integrate import add_tail_forces, gather_forces, leapfrog

DONE = 0
REBUILD = 1
GROW = 2


@njit(**JIT_FLAGS)
def run_steps(n_steps, step0, n_act, n_bonds, n_csr,
              ia, ib, state, init_d, dmax, shear, normal, force, pen,
              broken_mode, broken_step, ptr, ent, cand_a, cand_b, cand_link, flag,
              pos, vel, angvel, radius, mass, inertia, fixed_z, f, t, pos_ref, disp2,
              dt, damping, young, poisson, t_strength, cohesion, tan_b, tan_c, zeta, rebuild_disp2):
    """Advance ``n_steps`` steps from step number ``step0``.

    Returns ``(steps_done, code, n_act)``; see the module docstring for ``code``.
    """
    n = pos.shape[0]
    for s in range(n_steps):
        n_new = mark_new_contacts(cand_a, cand_b, cand_link, state, pos, radius, flag)
        if n_new > 0:
            r = append_new_contacts(flag, cand_a, cand_b, cand_link, n_act, ia, ib, state,
                                    init_d, dmax, shear, normal, pos, radius)
            if r < 0:
                return s, GROW, n_act
            n_act = r
        interaction_forces(n_act, ia, ib, state, init_d, dmax, shear, normal, pos, vel, angvel,
                           radius, dt, young, poisson, t_strength, cohesion, tan_b, tan_c,
                           zeta, step0 + s, n_bonds, broken_mode, broken_step, force, pen)
        gather_forces(n, ptr, ent, force, normal, pen, radius, f, t)
        if n_act > n_csr:
            add_tail_forces(n_csr, n_act, ia, ib, force, normal, pen, radius, f, t)
        mx = leapfrog(n, f, t, pos, vel, angvel, mass, inertia, fixed_z, dt, damping, pos_ref, disp2)
        if mx > rebuild_disp2:
            return s + 1, REBUILD, n_act
    return n_steps, DONE, n_act
