"""ParaView straight from a run file: the XDMF files beside it (jcfpm.reporting.vtk.write_xdmf, written by
jcfpm.api.simulate) read back with meshio, and ``jcfpm export-vtk`` (the final state as VTK files) against the
last frame of the ``--vtk-every`` series of the same run.

One short run of a tiny jittered lattice (128 spheres, weak bonds: hundreds of cracks within about 1000 steps).
"""
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np
import pytest

from jcfpm import api, cli
from jcfpm.io import checkpoint_path, read_run, write_packing
from jcfpm.reporting.vtk import DISC_SIDES, read_pvd, write_xdmf, xdmf_paths

R = 1e-3
PARAMS = {"threads": 1, "gamma": 1.5, "tensile_strength": 1e6, "cohesion": 3e6, "strain_rate": 5,
          "record_every": 50, "max_strain": 0.004}


def _lattice(nx=4, ny=4, nz=8, r=R, gap=1.05, jitter=0.02, seed=1):
    idx = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1).reshape(-1, 3)
    pos = idx * 2 * r * gap + 2 * r + np.random.default_rng(seed).uniform(-jitter * r, jitter * r, (len(idx), 3))
    perm = np.random.default_rng(seed + 1).permutation(len(pos))  # input order unlike the solver's spatial order
    return pos[perm], np.full(len(pos), r) * (1 + 0.01 * np.random.default_rng(seed + 2).uniform(-1, 1, len(pos)))


def _simulate(d, name, params, extra=()):
    args = ["simulate", "--packing", str(d / "pack.h5"), "--out", str(d / name), "--quiet", "--shape", "box", *extra]
    for k, v in params.items():
        args += ["--param", f"{k}={v}"]
    assert cli.main(args) == 0
    return d / name


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("xdmf")
    write_packing(d / "pack.h5", *_lattice(), {})
    return _simulate(d, "run.h5", PARAMS, ["--vtk-every", "400"])  # the series, to compare the export with


def _hdf_refs(path):
    """``[(FILE:/DATASET, attributes)]`` of the HDF data items of an XDMF file, and the number of inline (XML) ones."""
    items = list(ET.parse(path).getroot().iter("DataItem"))
    return ([(i.text.strip(), i.attrib) for i in items if i.get("Format") == "HDF"],
            sum(i.get("Format") == "XML" for i in items))


def test_simulate_writes_xdmf_beside_the_run_file_that_meshio_reads(run, capsys):
    spheres, cracks = xdmf_paths(run)
    assert (spheres.name, cracks.name) == ("run.xdmf", "run.cracks.xdmf")
    r = read_run(run, final=True)
    fin, cr = r["final"], r["cracks"]
    n, m = len(fin["radii"]), len(cr["position"])
    assert m > 100  # bonds broke

    mesh = meshio.read(spheres)  # one grid per file: what meshio reads
    assert mesh.points.shape == (n, 3)
    np.testing.assert_array_equal(mesh.points, fin["positions"])
    np.testing.assert_array_equal(mesh.point_data["radius"], fin["radii"])
    np.testing.assert_array_equal(mesh.point_data["damage"], fin["sphere_damage"])
    np.testing.assert_array_equal(mesh.point_data["initial_position"], fin["positions0"])
    np.testing.assert_array_equal(mesh.point_data["velocity"], fin["velocities"])
    assert [(c.type, c.data.ravel().tolist()) for c in mesh.cells] == [("vertex", list(range(n)))]
    assert np.abs(mesh.points - mesh.point_data["initial_position"])[:, 2].max() > 1e-6  # the platens moved

    c = meshio.read(cracks)
    np.testing.assert_array_equal(c.points, cr["position"])
    for k in ("normal", "mode", "energy", "area", "step", "strain", "bond"):
        np.testing.assert_array_equal(c.point_data[k], cr[k])
    assert set(np.unique(c.point_data["mode"])) <= {1, 2}

    # the data stay in the run file, referenced by its name (relative): only the connectivity is inline; each
    # item states the dataset's shape and number type (ParaView reads by them; meshio takes the dataset as it is)
    kinds = {"f": "Float", "i": {1: "Char", 2: "Short", 4: "Int", 8: "Int"}}
    with h5py.File(run) as f:
        for path, group in ((spheres, "final"), (cracks, "cracks")):
            refs, inline = _hdf_refs(path)
            assert inline == 1 and len(refs) >= 8 and all(t.startswith(f"run.h5:/{group}/") for t, _ in refs), path
            for text, item in refs:
                d = f[text.split(":", 1)[1]]
                kind = kinds[d.dtype.kind] if d.dtype.kind == "f" else kinds["i"][d.dtype.itemsize]
                assert (item["Dimensions"], item["DataType"], item["Precision"]) == (
                    " ".join(map(str, d.shape)), kind, str(d.dtype.itemsize)), text
            assert "<Function" not in path.read_text() and "ItemType" not in path.read_text()
    assert not list(run.parent.glob(".*part-*"))
    # the CLI names them
    d = run.parent
    _simulate(d, "again.h5", {**PARAMS, "max_steps": 100})
    assert "again.xdmf (spheres)" in capsys.readouterr().out and (d / "again.cracks.xdmf").exists()


def test_xdmf_of_a_run_without_cracks_and_of_an_older_run_file(run, tmp_path):
    write_packing(tmp_path / "pack.h5", *_lattice(), {})
    out = _simulate(tmp_path, "early.h5", {"threads": 1, "max_steps": 20, "record_every": 10})
    spheres, cracks = xdmf_paths(out)
    r = read_run(out, final=True)
    assert len(r["cracks"]["position"]) == 0
    np.testing.assert_array_equal(meshio.read(spheres).points, r["final"]["positions"])
    empty = meshio.read(cracks)  # an empty grid: no points, the attributes named
    assert empty.points.shape == (0, 3) and "normal" in empty.point_data
    # a run file from before cracks and positions0 were recorded: the spheres, an empty crack grid
    old = tmp_path / "old.h5"
    old.write_bytes(run.read_bytes())
    with h5py.File(old, "a") as f:
        del f["cracks"], f["events"], f["final/positions0"]
    assert write_xdmf(old) == xdmf_paths(old)
    mesh = meshio.read(tmp_path / "old.xdmf")
    assert "initial_position" not in mesh.point_data and "radius" in mesh.point_data
    assert meshio.read(tmp_path / "old.cracks.xdmf").points.shape == (0, 3)


def test_xdmf_after_the_run_file_and_before_the_checkpoint_goes_and_on_resume(tmp_path, monkeypatch):
    write_packing(tmp_path / "pack.h5", *_lattice(3, 3, 6), {})
    out = tmp_path / "r.h5"
    params = {"threads": 1, "max_strain": 0.0005, "strain_rate": 5, "record_every": 50}
    spec = {"shape": "box"}

    def killed(path, run=None):
        raise KeyboardInterrupt  # killed once the run file is written

    monkeypatch.setattr(api, "write_xdmf", killed)
    with pytest.raises(KeyboardInterrupt):
        api.simulate(tmp_path / "pack.h5", params, out, checkpoint_every_s=1e-9, specimen=spec, log=lambda s: None)
    assert out.exists() and checkpoint_path(out).exists()  # the checkpoint stays until the XDMF is there
    assert not any(p.exists() for p in xdmf_paths(out))
    monkeypatch.undo()
    lines = []
    api.simulate(tmp_path / "pack.h5", params, out, resume=True, specimen=spec, log=lines.append)
    assert any(s.startswith("resuming") for s in lines), lines
    assert not checkpoint_path(out).exists()
    np.testing.assert_array_equal(meshio.read(xdmf_paths(out)[0]).points, read_run(out, final=True)["final"]["positions"])


def _frame(pvd):
    (t, path), = read_pvd(pvd)
    return t, path


def test_export_vtk_writes_the_final_state_as_the_series_last_frame(run, tmp_path, capsys):
    d = run.parent
    series = {k: read_pvd(d / "run_vtk" / f"run_{k}.pvd") for k in ("particles", "cracks", "discs")}
    assert len(series["particles"]) >= 3
    assert cli.main(["export-vtk", str(run), "-o", str(tmp_path / "out"), "--prefix", "end"]) == 0
    text = capsys.readouterr().out
    r = read_run(run, final=True)
    step, t_end = int(r["history"]["step"][-1]), float(r["history"]["time"][-1])
    for kind in ("particles", "cracks", "discs"):
        t, path = _frame(tmp_path / "out" / f"end_{kind}.pvd")
        assert path.name == f"end_{kind}_{step:06d}.vtu" and path.exists() and str(path.name) in text
        assert t == pytest.approx(t_end, rel=1e-9)
        mine, theirs = meshio.read(path), meshio.read(series[kind][-1][1])  # the series' last frame: the end state
        assert sorted(mine.point_data) == sorted(theirs.point_data) and sorted(mine.cell_data) == sorted(theirs.cell_data)
        np.testing.assert_allclose(mine.points, theirs.points, rtol=0, atol=1e-12 * R)
        for k in mine.point_data:
            np.testing.assert_allclose(mine.point_data[k], theirs.point_data[k], rtol=1e-6, atol=1e-15, err_msg=k)
        for k in mine.cell_data:
            np.testing.assert_allclose(mine.cell_data[k][0], theirs.cell_data[k][0], rtol=1e-6, err_msg=k)
    parts = meshio.read(tmp_path / "out" / f"end_particles_{step:06d}.vtu")
    np.testing.assert_array_equal(parts.points, r["final"]["positions"])
    np.testing.assert_array_equal(parts.point_data["radius"], r["final"]["radii"])
    np.testing.assert_array_equal(parts.point_data["displacement"], r["final"]["positions"] - r["final"]["positions0"])
    discs = meshio.read(tmp_path / "out" / f"end_discs_{step:06d}.vtu")
    assert [(b.type, b.data.shape) for b in discs.cells] == [("polygon", (len(r["cracks"]["bond"]), DISC_SIDES))]

    # defaults: RUN_vtk beside the run file, prefix RUN_final; the series there is kept
    assert cli.main(["export-vtk", str(run)]) == 0
    assert (d / "run_vtk" / f"run_final_particles_{step:06d}.vtu").exists()
    assert read_pvd(d / "run_vtk" / "run_particles.pvd") == series["particles"]


def test_export_vtk_refuses_what_is_not_a_run_file(run, tmp_path, capsys):
    write_packing(tmp_path / "pack.h5", *_lattice(2, 2, 2), {})
    (tmp_path / "pack.txt").write_text("0 0 0 0.001\n")
    cases = [(tmp_path / "pack.h5", [], "pack.h5: not a jcfpm run file (a packing)"),
             (tmp_path / "pack.txt", [], "pack.txt: not a jcfpm run file (not an HDF5 file)"),
             (tmp_path / "none.h5", [], "none.h5: not found"),
             (run, ["--prefix", "a/b"], "--prefix 'a/b'"),
             (run, ["-o", str(tmp_path / "pack.txt")], f"-o {tmp_path / 'pack.txt'}: a file, not a folder")]
    for path, extra, message in cases:
        assert cli.main(["export-vtk", str(path), "-o", str(tmp_path / "o"), *extra]) == 2, message
        err = capsys.readouterr().err
        assert err.startswith("jcfpm export-vtk: error: ") and message in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


def test_export_vtk_help_is_listed_with_an_example(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    assert "export-vtk" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["export-vtk", "--help"])
    text = capsys.readouterr().out
    assert "examples:" in text and "jcfpm export-vtk run.h5" in text and "--prefix" in text
