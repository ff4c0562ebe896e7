"""Clumps (jcfpm.core.clumps, jcfpm.specimen.clumps): rigid-body motion against analytic cases, the
one-sphere clump against the sphere bit for bit, no interaction inside a clump, clump packings, resume."""
import math

import numba
import numpy as np
import pytest

from jcfpm import io
from jcfpm.api import pack, simulate
from jcfpm.core import clumps, walls
from jcfpm.core.state import Scene
from jcfpm.errors import InputError
from jcfpm.laws import jcfpm as jcfpm_law
from jcfpm.params import validate_params
from jcfpm.scenes import get_scene
from jcfpm.specimen import check_packing, make_clump_packing, make_packing
from jcfpm.specimen.clumps import read_template, template_volume

R = 1e-3
RHO = 2500.0
#: a small box specimen (about 150 spheres of 1 mm) for the scene-level tests
BOX = dict(shape="box", box=(0.01, 0.01, 0.02))


def _lens(r, d):
    """Volume of the overlap of two spheres of radius r whose centres are d apart."""
    return math.pi * (4 * r + d) * (2 * r - d) ** 2 / 12


def test_mass_properties_of_one_sphere_of_apart_spheres_and_of_an_overlapping_dimer():
    m1, x1, i1, q1, asph1 = clumps.mass_properties([[1e-3, 2e-3, 3e-3]], [R], RHO, 15)
    m_sph = RHO * 4 / 3 * math.pi * R ** 3
    assert m1 == pytest.approx(m_sph, rel=1e-15) and np.array_equal(x1, [1e-3, 2e-3, 3e-3])
    assert np.allclose(i1, 0.4 * m_sph * R ** 2, rtol=1e-15) and np.array_equal(q1, [1, 0, 0, 0]) and not asph1
    # two spheres just touching: parallel axes, exactly
    m2, x2, i2, _, asph2 = clumps.mass_properties([[0, 0, 0], [2 * R, 0, 0]], [R, R], RHO, 15)
    assert m2 == pytest.approx(2 * m_sph) and np.allclose(x2, [R, 0, 0])
    i_axis, i_perp = 2 * 0.4 * m_sph * R ** 2, 2 * (0.4 * m_sph * R ** 2 + m_sph * R ** 2)
    assert np.allclose(np.sort(i2), [i_axis, i_perp, i_perp], rtol=1e-12) and asph2
    # overlapping (one radius apart): the union on the grid, against the lens formula; 1 % at 40 cells
    m3, x3, i3, q3, _ = clumps.mass_properties([[0, 0, 0], [R, 0, 0]], [R, R], RHO, 40)
    v_union = 2 * 4 / 3 * math.pi * R ** 3 - _lens(R, R)
    assert m3 == pytest.approx(RHO * v_union, rel=0.01)
    assert np.allclose(x3, [R / 2, 0, 0], atol=0.01 * R)
    assert abs(np.linalg.norm(q3) - 1) < 1e-14
    # the long axis (x) carries the smallest moment
    axes = np.array([clumps.rotate(q3, *e) for e in np.eye(3)])
    assert abs(abs(axes[int(np.argmin(i3))][0]) - 1) < 1e-9


def test_template_volume_and_a_template_file(tmp_path):
    p, r, name = read_template("dimer")
    v, c = template_volume(p, r)
    assert name == "dimer" and v == pytest.approx(2 * 4 / 3 * math.pi - _lens(1.0, 1.0), rel=2e-3)
    assert np.allclose(c, 0, atol=1e-9)
    f = tmp_path / "two.txt"
    f.write_text("# x y z r\n0 0 0 1\n0.8 0 0 0.5\n")
    p2, r2, name2 = read_template(f)
    assert name2 == "two" and p2.shape == (2, 3) and np.array_equal(r2, [1.0, 0.5])
    (tmp_path / "bad.txt").write_text("0 0 0 1\n0 0 1\n")
    with pytest.raises(InputError, match=r"bad.txt:2: a clump member is 4 numbers"):
        read_template(tmp_path / "bad.txt")
    (tmp_path / "apart.txt").write_text("0 0 0 1\n5 0 0 1\n")
    with pytest.raises(InputError, match="one connected body"):
        read_template(tmp_path / "apart.txt")
    with pytest.raises(InputError, match="neither a template"):
        read_template("pentamer")


def _free_clump():
    p = validate_params(dict(damping=0.0, dt_safety=0.1))
    pos = np.array([[0, 0, 0], [1.2 * R, 0, 0], [0.3 * R, 0.9 * R, 0.2 * R]])
    sc = Scene(pos, np.array([R, 0.8 * R, 0.6 * R]), p, jcfpm_law, spatial_sort=False,
               clump_id=np.zeros(3, dtype=int), clump_discretization=30)
    sc.prepare(0.2 * R)
    return sc


def test_a_free_asymmetric_clump_keeps_its_angular_momentum_its_energy_and_its_shape():
    """Torque-free rotation about a non-principal axis (Euler's equations: the angular velocity precesses):
    the angular momentum stays exactly as it was, the kinetic energy within 1e-6 over 40 000 steps (Fincham's
    scheme is second order; its drift here is 3e-7), and the members keep their distances."""
    sc = _free_clump()
    assert sc.n_bonds == 0 and sc.clump_aspherical[0] == 1
    w = np.array([300.0, -200.0, 500.0])  # rad/s
    q = sc.clump_ori[0]
    L = np.array(clumps.rotate(q, *(sc.clump_inertia[0] * np.array(clumps.rotate_back(q, *w)))))
    sc.vel[:] = 0.0
    sc.angvel[:] = w  # what a scene would set: the clump takes it (sync_boundary), L = R I R^T w
    d = [np.linalg.norm(sc.pos[i] - sc.pos[j]) for i, j in ((0, 1), (0, 2), (1, 2))]
    sc.advance(1)
    assert np.allclose(sc.clump_angmom[0], L, rtol=1e-12)
    e0 = sc.kinetic_energy()
    assert e0 == pytest.approx(0.5 * float(w @ L), rel=1e-6)
    sc.advance(40000)
    assert np.allclose(sc.clump_angmom[0], L, rtol=1e-14, atol=0)
    assert abs(sc.kinetic_energy() / e0 - 1) < 1e-6
    assert not np.allclose(sc.clump_angvel[0], w, rtol=0.01)  # it precessed
    for (i, j), d0 in zip(((0, 1), (0, 2), (1, 2)), d):
        assert abs(np.linalg.norm(sc.pos[i] - sc.pos[j]) / d0 - 1) < 1e-12
    # the members move as the rigid body: v_i = V + w x (x_i - X)
    X, V, W = sc.clump_pos[0], sc.clump_vel[0], sc.clump_angvel[0]
    assert np.allclose(sc.vel, V + np.cross(W, sc.pos - X), rtol=0, atol=1e-12)


def test_members_of_one_clump_neither_bond_nor_touch_each_other():
    p = validate_params({})
    pos = np.array([[0, 0, 0], [R, 0, 0], [0, 2 * R, 0], [R, 2 * R, 0]])  # two overlapping dimers side by side
    sc = Scene(pos, np.full(4, R), p, jcfpm_law, spatial_sort=False, clump_id=np.array([0, 0, 1, 1]),
               clump_discretization=20)
    pairs = {(int(a), int(b)) for a, b in zip(sc.ia[:sc.n_bonds], sc.ib[:sc.n_bonds])}
    assert pairs == {(0, 2), (0, 3), (1, 2), (1, 3)}  # across the clumps, within gamma (R + R)
    sc.prepare(0.2 * R)
    assert not np.any(sc.clump_of[sc.cand_a] == sc.clump_of[sc.cand_b])
    sc.advance(50)
    live = sc.state[:sc.n_act] != 0
    assert not np.any(sc.clump_of[sc.ia[:sc.n_act][live]] == sc.clump_of[sc.ib[:sc.n_act][live]])


def test_a_tilted_dimer_pressed_on_a_wall_settles_on_both_members_with_the_load_balanced():
    """A dimer tilted above a rigid wall (z = 0), pushed down by the same force on each member (as gravity
    would): it lands on its lower member, turns onto the other and, damped, comes to rest on both, the wall
    carrying the whole load, nothing turning."""
    p = validate_params(dict(damping=0.4))
    pos = np.array([[0, 0, 1.0001 * R], [R, 0, 1.3 * R]])
    sc = Scene(pos, np.full(2, R), p, jcfpm_law, spatial_sort=False, clump_id=np.array([0, 0]),
               clump_discretization=20)
    walls.set_walls(sc, [[0, 0, 1]], [[0, 0, 0]], [[0, 0, 0]], 30.0)
    sc.prepare(0.2 * R)
    sc.enable_external_forces()
    load = 0.5  # N in all
    sc.f_ext[:, 2] = -load / 2
    sc.advance(100000)
    assert sc.n_act == 0  # no interaction inside the clump
    assert sc.wall_touching[0] == 2
    assert sc.wall_force[0, 2] == pytest.approx(-load, rel=1e-6)
    assert np.abs(sc.clump_angvel[0]).max() < 1e-6 and np.abs(sc.clump_vel[0]).max() < 1e-9
    assert abs(sc.pos[0, 2] - sc.pos[1, 2]) < 1e-6 * R  # level: both members sink in alike


def _box_packing(tmp_path, name, clump=None):
    out = tmp_path / f"{name}.h5"
    pack(out, "random", 1e-3, seed=1, clump=clump, **BOX)
    return out


def test_one_sphere_clumps_give_the_sphere_run_bit_for_bit(tmp_path):
    """Every sphere its own clump (template ``sphere``): the clump integrator's arithmetic is the sphere's,
    so the uniaxial run is the same to the last bit."""
    spheres = _box_packing(tmp_path, "spheres")
    ones = _box_packing(tmp_path, "ones", clump="sphere")
    assert np.array_equal(io.read_clumps(ones), np.arange(len(io.read_packing(ones)[1])))
    params = {"record_every": 20, "threads": 1}
    simulate(spheres, params, tmp_path / "a.h5", checkpoint_every_s=0)
    simulate(ones, params, tmp_path / "b.h5", checkpoint_every_s=0)
    a, b = io.read_run(tmp_path / "a.h5", final=True), io.read_run(tmp_path / "b.h5", final=True)
    assert b["attrs"]["n_clumps"] == len(b["final"]["radii"]) and a["attrs"]["n_clumps"] == 0
    assert a["attrs"]["status"] == "ok"
    for k in a["history"]:
        assert np.array_equal(a["history"][k], b["history"][k]), k
    assert np.array_equal(a["final"]["positions"], b["final"]["positions"])


def test_clump_packing_keeps_the_volume_has_no_overlap_and_is_reproducible():
    pos0, rad0, at0 = make_packing("random", 1e-3, seed=1, **BOX)
    pos, rad, cid, at = make_clump_packing("random", 1e-3, "dimer", 15, seed=1, **BOX)
    assert at["n_clumps"] == len(rad0) and len(rad) == 2 * len(rad0) and at["clump_template"] == "dimer"
    # each clump has the volume of the sphere it replaced (the dimer's member radius 0.840 R)
    assert np.allclose(rad[0::2] / rad0, (4 / 3 * math.pi / template_volume(*read_template("dimer")[:2])[0]) ** (1 / 3))
    assert at["solid_fraction"] == at0["solid_fraction"]
    check_packing(pos, rad, at, "clumps", cid)  # no clump overlaps another by more than MAX_OVERLAP
    lx, ly, lz = BOX["box"]
    assert np.all(pos - rad[:, None] > -1e-9) and np.all(pos + rad[:, None] < np.array([lx, ly, lz]) + 1e-9)
    with pytest.raises(InputError, match="overlap"):  # the members of a clump overlap: only as a clump
        check_packing(pos, rad, at, "clumps", None)
    pos2, rad2, cid2, _ = make_clump_packing("random", 1e-3, "dimer", 15, seed=1, **BOX)
    assert np.array_equal(pos, pos2) and np.array_equal(cid, cid2)
    with pytest.raises(InputError, match="clump_discretization"):
        make_clump_packing("random", 1e-3, "dimer", 0, seed=1, **BOX)


def test_dimer_run_writes_its_clumps_and_resumes_bit_for_bit(tmp_path):
    dimers = _box_packing(tmp_path, "dimers", clump="dimer")
    pos, rad, attrs = io.read_packing(dimers)
    cid = io.read_clumps(dimers)
    assert attrs["clump_discretization"] == 15
    p = validate_params({"record_every": 20, "threads": 1})
    U = get_scene("uniaxial")
    ref = U(pos, rad, p, attrs, clump_id=cid)
    res = ref.run()
    assert ref.status == "ok" and res["attrs"]["n_clumps"] == len(rad) // 2
    assert np.array_equal(res["final"]["clump_id"], cid)
    t = U(pos, rad, p, attrs, clump_id=cid)
    t.sc.warm_up()
    for _ in range(15):
        t.before_chunk()
        t.sc.advance(t.next_rec - t.sc.step)
        t.next_rec += p["record_every"]
        t._sample()
    arrays, scalars = t.checkpoint_state()
    t2 = U.from_checkpoint_state(arrays, scalars, p, attrs)
    t2.run()
    for k in ref.hist:
        assert np.array_equal(np.asarray(ref.hist[k]), np.asarray(t2.hist[k])), k
    assert np.array_equal(ref.sc.pos, t2.sc.pos)


def test_a_text_packing_with_clumps_needs_its_discretization(tmp_path):
    pos, rad, cid, at = make_clump_packing("random", 1e-3, "dimer", 15, seed=1, **BOX)
    txt = tmp_path / "dimers.txt"
    io.write_yade_text(txt, pos, rad, cid)
    assert np.array_equal(io.read_clumps(txt), cid)
    spec = {"shape": "box"}
    with pytest.raises(InputError, match="clump-discretization"):
        simulate(txt, {"max_steps": 10}, tmp_path / "r.h5", specimen=spec, checkpoint_every_s=0)
    at = simulate(txt, {"max_steps": 10}, tmp_path / "r.h5", specimen=dict(spec, clump_discretization=15),
                  checkpoint_every_s=0)
    assert at["n_clumps"] == len(rad) // 2


def test_cli_packs_clumps_and_a_grading_and_inspect_counts_no_bond_inside_a_clump(tmp_path, capsys):
    from jcfpm import cli

    box = ["--shape", "box", "--box", "0.01", "0.01", "0.02"]
    out = tmp_path / "d.h5"
    assert cli.main(["pack", "--radius", "1e-3", *box, "--clump", "dimer", "--out", str(out)]) == 0
    assert "clumps (dimer" in capsys.readouterr().out
    assert cli.main(["inspect", str(out)]) == 0
    text = capsys.readouterr().out
    pos, rad, _ = io.read_packing(out)
    cid = io.read_clumps(out)
    from jcfpm.core.neighbours import pairs_within

    across = clumps.exclude_pairs(pairs_within(pos, rad, 1.45), cid)
    assert f"({len(across)} bonds)" in text and "clumps               " in text
    assert cli.main(["pack", "--fuller", "0.5", "--d-max", "3e-3", "--d-min", "1.5e-3", *box,
                     "--out", str(tmp_path / "g.h5")]) == 0
    assert cli.main(["pack", *box, "--out", str(tmp_path / "x.h5")]) == 2  # neither a radius nor a grading
    assert "--radius [m] is required" in capsys.readouterr().err


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_a_clump_run_is_bitwise_independent_of_the_thread_count():
    pos, rad, cid, at = make_clump_packing("random", 1e-3, "trimer", 15, seed=2, **BOX)
    U = get_scene("uniaxial")
    runs = []
    for k in (1, 2):
        t = U(pos, rad, validate_params({"threads": k, "max_strain": 1e-3, "record_every": 20}), at, clump_id=cid)
        runs.append(t.run())
    assert runs[1]["attrs"]["threads"] == 2
    for key in ("stress", "strain", "kinetic_energy", "broken_tensile", "broken_shear"):
        assert np.array_equal(runs[0]["history"][key], runs[1]["history"][key]), key
    assert np.array_equal(runs[0]["final"]["positions"], runs[1]["final"]["positions"])
