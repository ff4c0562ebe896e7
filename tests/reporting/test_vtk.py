"""ParaView output (jcfpm.reporting.vtk) read back with meshio, and the crack figures (jcfpm.reporting.cracks).

One short run of a tiny jittered lattice (128 spheres, weak bonds so that many break
within about 1000 steps) through ``jcfpm simulate --vtk-every``, shared by the tests.
"""
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np
import pytest

from jcfpm import cli
from jcfpm.io import read_run, write_packing
from jcfpm.reporting.vtk import read_pvd

R = 1e-3
EVERY = 400
PARAMS = ["threads=1", "gamma=1.5", "tensile_strength=1e6", "cohesion=3e6", "strain_rate=5",
          "record_every=50", "max_strain=0.004"]


def _lattice(nx=4, ny=4, nz=8, r=R, gap=1.05, jitter=0.02, seed=1):
    idx = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1).reshape(-1, 3)
    pos = idx * 2 * r * gap + 2 * r
    pos = pos + np.random.default_rng(seed).uniform(-jitter * r, jitter * r, pos.shape)
    # input order deliberately unlike the solver's spatial order
    perm = np.random.default_rng(seed + 1).permutation(len(pos))
    return pos[perm], np.full(len(pos), r) * (1 + 0.01 * np.random.default_rng(seed + 2).uniform(-1, 1, len(pos)))


@pytest.fixture(scope="module")
def vtk_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("vtk")
    pos, rad = _lattice()
    write_packing(d / "pack.h5", pos, rad, {})
    out = d / "run.h5"
    args = ["simulate", "--packing", str(d / "pack.h5"), "--out", str(out), "--quiet", "--vtk-every", str(EVERY),
            "--shape", "box"]  # a lattice block; its size from the sphere extent
    for p in PARAMS:
        args += ["--param", p]
    assert cli.main(args) == 0
    return d, out, pos, rad


def _n_points(path):
    """Point count from the XML header (meshio cannot read a file without points)."""
    return int(ET.parse(path).getroot().find("UnstructuredGrid/Piece").get("NumberOfPoints"))


def _read(path):
    return meshio.read(path) if _n_points(path) else None


def test_vtk_series_fields_and_collections(vtk_run):
    d, out, pos, rad = vtk_run
    vdir = d / "run_vtk"  # the default: OUT without .h5 + _vtk
    run = read_run(out, final=True)
    steps = run["history"]["step"]
    parts, cracks = read_pvd(vdir / "run_particles.pvd"), read_pvd(vdir / "run_cracks.pvd")
    discs = read_pvd(vdir / "run_discs.pvd")
    # the .pvd lists every file, in time order, and nothing else is there
    on_disk = {p.name for p in vdir.glob("*.vtu")}
    assert {p.name for _, p in parts} | {p.name for _, p in cracks} | {p.name for _, p in discs} == on_disk
    assert len(parts) == len(cracks) == len(discs) >= 3
    times = [t for t, _ in parts]
    assert times == sorted(times) and len(set(times)) == len(times)
    # frames: the first sample, every multiple of EVERY (a multiple of record_every here), the last sample
    expect = [int(steps[0])] + [int(s) for s in steps if s % EVERY == 0]
    if expect[-1] != int(steps[-1]):
        expect.append(int(steps[-1]))
    assert [p.name for _, p in parts] == [f"run_particles_{s:06d}.vtu" for s in expect]
    assert np.allclose(times, np.array(expect) * run["attrs"]["dt"])

    n = len(rad)
    first = meshio.read(parts[0][1])
    last = meshio.read(parts[-1][1])
    for m in (first, last):
        assert m.points.shape == (n, 3)
        assert [(c.type, c.data.shape) for c in m.cells] == [("vertex", (n, 1))]
        assert sorted(m.point_data) == ["broken_bonds", "broken_shear", "broken_tensile", "damage", "displacement",
                                        "radius", "velocity"]
        assert m.point_data["displacement"].shape == (n, 3) and m.point_data["velocity"].shape == (n, 3)
        assert m.point_data["broken_bonds"].shape == (n,)
        np.testing.assert_array_equal(m.point_data["radius"], rad)  # input order
    # displacement from the initial (input) positions, step 0
    np.testing.assert_allclose(first.point_data["displacement"], first.points - pos, rtol=0, atol=1e-15)
    assert np.abs(first.point_data["displacement"]).max() < 1e-3 * R
    # the last frame is the final state of the run file
    np.testing.assert_allclose(last.points, run["final"]["positions"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(last.point_data["velocity"], run["final"]["velocities"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(last.point_data["displacement"], last.points - pos, atol=1e-15)
    assert np.abs(last.point_data["displacement"][:, 2]).max() > 1e-6  # the platens moved

    # cracks: one point per broken bond, matching the run file
    fin = run["final"]
    broken = np.flatnonzero(fin["bond_mode"] != 0)
    assert len(broken) > 10
    per_sphere = np.bincount(fin["bond_ids"][broken].ravel(), minlength=n)
    np.testing.assert_array_equal(last.point_data["broken_bonds"], per_sphere)
    np.testing.assert_allclose(last.point_data["damage"], fin["sphere_damage"])
    np.testing.assert_array_equal(last.point_data["broken_tensile"], fin["sphere_broken_tensile"])
    c = _read(cracks[-1][1])
    assert sorted(c.point_data) == ["bond", "disc_radius", "energy", "mode", "normal", "sphere_a", "sphere_b",
                                    "step", "strain"]
    # the crack points and normals are the run file's rupture records
    cr = run["cracks"]
    rows = np.argsort(cr["bond"])
    np.testing.assert_array_equal(c.points, cr["position"][rows])
    np.testing.assert_array_equal(c.point_data["normal"], cr["normal"][rows])
    np.testing.assert_array_equal(c.point_data["energy"], cr["energy"][rows])
    dsc = meshio.read(discs[-1][1])
    from jcfpm.reporting.vtk import DISC_SIDES
    assert [(b.type, b.data.shape) for b in dsc.cells] == [("polygon", (len(broken), DISC_SIDES))]
    np.testing.assert_array_equal(dsc.cell_data["mode"][0], fin["bond_mode"][broken])
    # each disc lies in its crack's plane, at the bond radius from the contact point
    ring = dsc.points.reshape(len(broken), DISC_SIDES, 3) - c.points[:, None, :]
    assert np.abs(np.einsum("mkj,mj->mk", ring, c.point_data["normal"])).max() < 1e-12
    np.testing.assert_allclose(np.linalg.norm(ring, axis=2), np.repeat(c.point_data["disc_radius"][:, None],
                                                                        DISC_SIDES, 1), rtol=1e-12)
    assert c.points.shape == (len(broken), 3)
    np.testing.assert_array_equal(c.point_data["bond"], broken)
    np.testing.assert_array_equal(c.point_data["mode"], fin["bond_mode"][broken])
    np.testing.assert_array_equal(c.point_data["step"], fin["bond_break_step"][broken])
    np.testing.assert_allclose(c.point_data["strain"], fin["bond_break_strain"][broken])
    ab = np.sort(np.stack([c.point_data["sphere_a"], c.point_data["sphere_b"]], 1), axis=1)
    np.testing.assert_array_equal(ab, fin["bond_ids"][broken])
    # the contact point lies on the segment between the two centres, about one radius from each
    xa, xb = fin["positions"][ab[:, 0]], fin["positions"][ab[:, 1]]
    s = np.sum((c.points - xa) * (xb - xa), 1) / np.sum((xb - xa) ** 2, 1)
    assert np.all((s > 0.3) & (s < 0.7))
    # the crack count never decreases; each frame's count is that of bonds broken by its step
    counts = [_n_points(p) for _, p in cracks]
    assert counts == sorted(counts) and counts[-1] == len(broken)
    for (_, p), step in zip(cracks, expect):
        assert _n_points(p) == np.count_nonzero((fin["bond_break_step"] >= 0) & (fin["bond_break_step"] < step))


def test_vtk_dir_option_and_bad_value(tmp_path, capsys):
    pos, rad = _lattice(3, 3, 6)
    write_packing(tmp_path / "p.h5", pos, rad, {})
    args = ["simulate", "--packing", str(tmp_path / "p.h5"), "--out", str(tmp_path / "r.h5"), "--quiet",
            "--shape", "box", "--param", "threads=1", "--param", "max_strain=0.0003", "--param", "strain_rate=5"]
    assert cli.main(args + ["--vtk-every", "-5"]) == 2
    assert "--vtk-every -5" in capsys.readouterr().err and not (tmp_path / "r.h5").exists()
    assert cli.main(args + ["--vtk-every", "100", "--vtk-dir", str(tmp_path / "v")]) == 0
    assert all((tmp_path / "v" / f"r_{k}.pvd").exists() for k in ("particles", "cracks", "discs"))
    assert not (tmp_path / "r_vtk").exists()


def test_run_file_has_initial_positions(vtk_run):
    d, out, pos, rad = vtk_run
    with h5py.File(out) as f:
        np.testing.assert_array_equal(f["final/positions0"][...], pos)
        assert f["final/positions0"].attrs["units"] == "m"


def test_crack_figures_from_run_file(vtk_run, tmp_path, capsys):
    from jcfpm.reporting.cracks import crack_figures

    d, out, pos, rad = vtk_run
    pngs = crack_figures(out, tmp_path / "fig", "cracks_test")
    assert [p.name for p in pngs] == [f"cracks_test_{n}.png" for n in ("map", "curve", "slice", "events",
                                                                        "gutenberg_richter", "density_modes",
                                                                        "orientation", "snapshot")]
    for p in pngs:
        assert p.stat().st_size > 5000 and p.with_suffix(".pdf").stat().st_size > 1000
    # through the CLI, beside the run file by default
    assert cli.main(["inspect", str(out), "--cracks"]) == 0
    text = capsys.readouterr().out
    for name in ("run_cracks_map.png", "run_cracks_curve.png", "run_cracks_slice.png"):
        assert (d / name).exists() and name in text
    # the peak panels count the bonds broken by the peak sample, as the history does
    from jcfpm.reporting.cracks import peak_step
    run = read_run(out, final=True)
    h, fin = run["history"], run["final"]
    k = int(np.argmax(h["stress"]))
    before = (fin["bond_break_step"] >= 0) & (fin["bond_break_step"] < peak_step(h))
    assert np.count_nonzero(before & (fin["bond_mode"] == 1)) == h["broken_tensile"][k]
    assert np.count_nonzero(before & (fin["bond_mode"] == 2)) == h["broken_shear"][k]
    # run files from before positions0: map and curve, no slice
    old = tmp_path / "old.h5"
    old.write_bytes(out.read_bytes())
    with h5py.File(old, "a") as f:
        del f["final/positions0"]
        del f["cracks"], f["events"]
    assert [p.name for p in crack_figures(old, tmp_path / "fig", "old")] == ["old_map.png", "old_curve.png"]
