"""ParaView output (VTK XML, written with meshio): spheres and broken bonds as time series.

:class:`VtkWriter` is an ``on_sample(test)`` callback for
:meth:`jcfpm.scenes.base.LoadTest.run` and :func:`jcfpm.api.simulate`.  At the first
history sample, at the first sample at or past each multiple of ``every`` steps and at the
last sample, it writes two files in ``outdir``:

``PREFIX_particles_NNNNNN.vtu``
    one vertex cell per sphere, input order (point i is sphere i of the packing);
    point data ``radius`` (n,) [m], ``displacement`` (n, 3) [m] from the initial
    positions (step 0, also after a resume), ``velocity`` (n, 3) [m/s],
    ``broken_bonds`` (n,) [-] (bonds of that sphere broken so far), ``broken_tensile``,
    ``broken_shear`` (n,) [-] and ``damage`` (n,) [-] (broken / initial bonds, Yade's
    JCFpmState.damageIndex).
``PREFIX_cracks_NNNNNN.vtu``
    one vertex cell per broken bond, in the order of the run file's ``final/bond_*``
    arrays, at the contact point at rupture (Yade's ScGeom contact point, the middle of
    the overlap, or of the gap, between the two spheres, recorded by the law); point data
    ``mode`` (1 tensile, 2 shear), ``strain`` [-] at rupture (the rupture step interpolated
    on the history), ``step`` [-] of rupture, ``bond`` [-] (index into ``final/bond_ids``),
    ``sphere_a``, ``sphere_b`` [-] (input indices), ``normal`` (m, 3) (unit, at rupture),
    ``energy`` [J] (elastic energy held at rupture) and ``disc_radius`` [m] (``sqrt(A/pi)``
    of the bond area A: glyph them as discs oriented by ``normal``).
``PREFIX_discs_NNNNNN.vtu``
    the same cracks as oriented discs: one polygon cell (``DISC_SIDES`` sides) per crack,
    in the crack plane (normal ``normal``) with the bond's radius, centred on the contact
    point; cell data ``mode``, ``step``, ``energy`` [J].

NNNNNN is the step.  ``PREFIX_particles.pvd``, ``PREFIX_cracks.pvd`` and ``PREFIX_discs.pvd`` list the
frames with ``timestep`` = simulated time [s] (each ``DataSet`` also carries ``step``,
``strain`` and ``stress`` [Pa] attributes, which ParaView ignores); open one in
ParaView to play the test.  Every file is written atomically
(:func:`jcfpm.io.atomic_path`), the collections rewritten after each frame, so a
killed run leaves a playable series.  A resumed run starts a new series (collections
listing the frames written since).

meshio cannot read back a file without points (ParaView can): the crack files of the
frames before the first rupture have no points.

The end state of a finished run, from its run file alone (no re-run):

:func:`write_xdmf`
    ``RUN.xdmf`` (the spheres) and ``RUN.cracks.xdmf`` (the cracks) beside ``RUN.h5``: XDMF 3
    descriptions of the run file's own datasets, referenced as ``RUN.h5:/final/positions`` (no data
    copied; only the trivial vertex connectivity 0 .. n-1 is written inline), so that ParaView (and
    meshio) open the run file.  Two files because meshio reads one grid per file (a ``Domain``
    with one ``Grid``); no ``Function`` items (displacement = positions - positions0, disc radius
    sqrt(area / pi)), since meshio's reader cannot read them (it needs ``Format`` on every item):
    the spheres carry ``initial_position``, the cracks ``area``, and docs/visualisation.md gives the
    ParaView Calculator and Glyph recipe.  :func:`jcfpm.api.simulate` writes them after the run file.
:func:`export_final`
    the three VTK files of the final state (``PREFIX_particles``, ``_cracks``, ``_discs``
    ``_NNNNNN.vtu``, the fields above, from the run file's ``final`` and ``cracks`` groups) and a
    one-frame ``.pvd`` per kind (``jcfpm export-vtk``).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from ..io import atomic_path, read_run
from ..scenes.acoustic import sphere_damage, unit_rows
from ..scenes.analysis import strain_at_steps


def _vertex_mesh(points, point_data):
    n = len(points)
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(n, 1))]
    return meshio.Mesh(np.ascontiguousarray(points, dtype=np.float64), cells, point_data=point_data)


def write_vtu(path, points, point_data):
    """Write points (m, 3) [m] as vertex cells with ``point_data`` to a ``.vtu`` file, atomically."""
    mesh = _vertex_mesh(points, point_data)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


#: sides of the polygon that draws a crack disc
DISC_SIDES = 12


def disc_polygons(centres, normals, radii, sides=DISC_SIDES):
    """Oriented discs as polygons: ``(points (m*sides, 3), cells (m, sides))`` in the plane through
    each centre [m] normal to each unit normal, of radius ``radii`` [m]."""
    c = np.asarray(centres, float).reshape(-1, 3)
    nrm = np.asarray(normals, float).reshape(-1, 3)
    m = len(c)
    # a unit vector perpendicular to each normal, then the second in-plane axis
    helper = np.where(np.abs(nrm[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(nrm, helper)
    u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-300)
    v = np.cross(nrm, u)
    ang = 2.0 * np.pi * np.arange(sides) / sides
    r = np.asarray(radii, float).reshape(-1, 1, 1)
    pts = c[:, None, :] + r * (np.cos(ang)[None, :, None] * u[:, None, :] + np.sin(ang)[None, :, None] * v[:, None, :])
    return pts.reshape(-1, 3), np.arange(m * sides, dtype=np.int64).reshape(m, sides)


def write_discs(path, centres, normals, radii, cell_data):
    """Write cracks as oriented disc polygons with ``cell_data`` (one value per disc) to a ``.vtu``."""
    pts, cells = disc_polygons(centres, normals, radii)
    blocks = [("polygon", cells)] if len(cells) else [("vertex", np.zeros((0, 1), dtype=np.int64))]
    mesh = meshio.Mesh(pts, blocks, cell_data={k: [np.asarray(v)] for k, v in cell_data.items()})
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_pvd(path, frames):
    """Write a ParaView collection: ``frames`` = ``[(timestep, file name, {attr: value}), ...]``."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for t, name, extra in frames:
        attrs = "".join(f" {k}={quoteattr(str(v))}" for k, v in extra.items())
        lines.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file={quoteattr(str(name))}{attrs}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(lines))


def read_pvd(path):
    """The frames of a ``.pvd`` collection: ``[(timestep, file path), ...]`` (paths resolved beside it)."""
    path = Path(path)
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]


def sphere_fields(test, ref_pos):
    """Point data of the sphere file, input order: ``(positions (n,3) [m], dict)``."""
    sc, inv = test.sc, test.inv
    dmg = sphere_damage(sc, inv)  # input order
    pos = sc.pos[inv]
    return pos, {
        "radius": sc.radius[inv],
        "displacement": pos - ref_pos,
        "velocity": sc.vel[inv],
        "broken_bonds": (dmg["sphere_broken_tensile"] + dmg["sphere_broken_shear"]).astype(np.int32),
        "broken_tensile": dmg["sphere_broken_tensile"],
        "broken_shear": dmg["sphere_broken_shear"],
        "damage": dmg["sphere_damage"],
    }


def crack_fields(test):
    """Points at the contact of every broken bond and their point data: ``(points (m,3) [m], dict)``."""
    sc = test.sc
    bond, point, normal, energy = sc.crack_log()  # recorded by the law at rupture (single precision)
    srt = np.argsort(bond, kind="stable")  # in bond order
    k = bond[srt].astype(np.int64)
    crack_a, crack_b = sc.crack_spheres()
    a, b = crack_a[srt].astype(np.int64), crack_b[srt].astype(np.int64)
    pts = point[srt].astype(np.float64)
    rmin = np.minimum(sc.radius[a], sc.radius[b])
    steps = sc.broken_step[k]
    return pts, {
        "mode": sc.broken_mode[k].astype(np.int32),
        "strain": strain_at_steps(steps, test.hist),
        "step": steps.astype(np.int64),
        "bond": k.astype(np.int64),
        "sphere_a": sc.order[a].astype(np.int64),
        "sphere_b": sc.order[b].astype(np.int64),
        "normal": unit_rows(normal[srt]),
        "energy": energy[srt].astype(np.float64),
        "disc_radius": rmin,
    }


class VtkWriter:
    """``on_sample(test)`` callback writing ParaView files every ``every`` steps (module docstring).

    outdir : folder (created); prefix : file-name prefix; every : steps between frames
    (0 writes every history sample).
    """

    def __init__(self, outdir, prefix="run", every=500):
        self.outdir = Path(outdir)
        self.prefix = str(prefix)
        self.every = int(every)
        self.ref_pos = None
        self.last_step = None
        self.frames = {"particles": [], "cracks": [], "discs": []}
        self.written = []

    def __call__(self, test):
        step = int(test.sc.step)
        last = test.status is not None
        # the first sample, then the first sample at or past each multiple of ``every``
        due = self.last_step is None or self.every <= 0 or step // self.every > self.last_step // self.every
        if due or (last and step != self.last_step):
            self.write(test)

    def write(self, test):
        """Write one frame (both files) and rewrite the two collections."""
        sc = test.sc
        step = int(sc.step)
        if self.ref_pos is None:
            self.ref_pos = test.pos0
        pos, pdata = sphere_fields(test, self.ref_pos)
        cpts, cdata = crack_fields(test)
        h = test.hist
        extra = {"step": step}
        if h["strain"]:
            extra.update(strain=f"{float(h['strain'][-1]):.9g}", stress=f"{float(h['stress'][-1]):.9g}")
        t = step * float(sc.dt)
        for kind, pts, data in (("particles", pos, pdata), ("cracks", cpts, cdata)):
            name = f"{self.prefix}_{kind}_{step:06d}.vtu"
            write_vtu(self.outdir / name, pts, data)
            self.written.append(self.outdir / name)
            self.frames[kind].append((t, name, extra))
            write_pvd(self.pvd(kind), self.frames[kind])
        name = f"{self.prefix}_discs_{step:06d}.vtu"
        write_discs(self.outdir / name, cpts, cdata["normal"], cdata["disc_radius"],
                    {"mode": cdata["mode"], "step": cdata["step"], "energy": cdata["energy"]})
        self.written.append(self.outdir / name)
        self.frames["discs"].append((t, name, extra))
        write_pvd(self.pvd("discs"), self.frames["discs"])
        self.last_step = step

    def pvd(self, kind):
        """Path of the collection of ``kind`` ('particles', 'cracks' or 'discs')."""
        return self.outdir / f"{self.prefix}_{kind}.pvd"


# ----------------------------------------------------------------------------- the end state, from a run file
#: the spheres' attributes in ``RUN.xdmf``: (attribute name, dataset of the run file's ``final`` group)
XDMF_SPHERES = (("radius", "radii"), ("damage", "sphere_damage"), ("initial_position", "positions0"),
                ("velocity", "velocities"), ("broken_tensile", "sphere_broken_tensile"),
                ("broken_shear", "sphere_broken_shear"), ("bonds_initial", "sphere_bonds_initial"),
                ("clump", "clump_id"))
#: the cracks' attributes in ``RUN.cracks.xdmf``: (attribute name, dataset of the run file's ``cracks`` group)
XDMF_CRACKS = (("normal", "normal"), ("mode", "mode"), ("energy", "energy"), ("area", "area"), ("step", "step"),
               ("strain", "strain"), ("time", "time"), ("bond", "bond"), ("event", "event"))


def xdmf_paths(run_file):
    """``(RUN.xdmf, RUN.cracks.xdmf)``: the XDMF files of the spheres and of the cracks beside ``RUN.h5``."""
    run_file = Path(run_file)
    return run_file.with_suffix(".xdmf"), run_file.with_suffix(".cracks.xdmf")


def _number_type(dtype):
    """XDMF ``(DataType, Precision)`` of a numpy dtype (Char/Short/Int, UChar/UShort/UInt, Float)."""
    dt = np.dtype(dtype)
    if dt.kind == "f":
        return "Float", str(dt.itemsize)
    if dt.kind in "iub":
        base = {1: "Char", 2: "Short", 4: "Int", 8: "Int"}[dt.itemsize]
        return ("U" + base if dt.kind in "ub" else base), str(dt.itemsize)
    raise ValueError(f"no XDMF number type for {dt}")


def _data_item(parent, shape, dtype, text, fmt):
    kind, precision = _number_type(dtype)
    item = ET.SubElement(parent, "DataItem", Dimensions=" ".join(str(int(d)) for d in shape), DataType=kind,
                         Precision=precision, Format=fmt)
    item.text = text or " "  # an element with no text at all: meshio's reader fails on it
    return item


def _xdmf_grid(name, h5name, group, arrays, points, attributes):
    """An XDMF 3 document (ElementTree) of one Polyvertex grid: geometry ``group/points`` of the HDF5 file
    ``h5name``, and each ``(attribute, dataset)`` of ``attributes`` present in ``arrays`` (1-D: Scalar,
    (n, 3): Vector; others left out), all by reference; ``points`` None: an empty grid.  ``arrays``: a mapping
    (a run file's group as read, or :meth:`jcfpm.scenes.base.LoadTest.result`'s lazy one), each array read once."""
    root = ET.Element("Xdmf", Version="3.0")
    grid = ET.SubElement(ET.SubElement(root, "Domain"), "Grid", Name=name, GridType="Uniform")
    xyz = None if points is None else np.asarray(arrays[points])
    n = 0 if xyz is None else len(xyz)
    topo = ET.SubElement(grid, "Topology", TopologyType="Polyvertex", NumberOfElements=str(n), NodesPerElement="1")
    _data_item(topo, (n, 1), np.int64, " ".join(map(str, range(n))), "XML")  # vertex i is point i
    geo = ET.SubElement(grid, "Geometry", GeometryType="XYZ")
    if points is None:
        _data_item(geo, (0, 3), np.float64, "", "XML")
        return ET.ElementTree(root)
    _data_item(geo, xyz.shape, xyz.dtype, f"{h5name}:/{group}/{points}", "HDF")
    del xyz
    present = set(arrays)  # the names alone (a lazy mapping makes an array when it is looked up)
    for att, key in attributes:
        if key not in present:
            continue
        a = np.asarray(arrays[key])
        if len(a) != n or not (a.ndim == 1 or a.shape[1:] == (3,)):
            continue
        at = ET.SubElement(grid, "Attribute", Name=att, AttributeType="Scalar" if a.ndim == 1 else "Vector",
                           Center="Node")
        _data_item(at, a.shape, a.dtype, f"{h5name}:/{group}/{key}", "HDF")
    return ET.ElementTree(root)


def _write_xml(path, tree):
    ET.indent(tree)
    with atomic_path(path) as tmp:
        tree.write(tmp, encoding="utf-8", xml_declaration=True)


def write_xdmf(run_file, run=None):
    """Write ``RUN.xdmf`` (the spheres at the final state) and ``RUN.cracks.xdmf`` (one point per crack, at
    its contact point at rupture) beside the run file ``RUN.h5``, each atomically; returns the two paths.

    The datasets are referenced by the run file's name (``RUN.h5:/final/positions``), so the three files
    move together.  Spheres: point i is sphere i (packing order); attributes of :data:`XDMF_SPHERES` that the
    file holds (``radius`` [m], ``damage`` [-], ``initial_position`` [m] (displacement = coordinates -
    initial_position), ``velocity`` [m/s], ``broken_tensile``, ``broken_shear``, ``bonds_initial``, and in a
    run of clumps ``clump``, each member's clump, -1 for a sphere on its own: colour by it to see the grains).  Cracks:
    :data:`XDMF_CRACKS` (``normal`` (unit), ``mode`` (1 tensile, 2 shear), ``energy`` [J], ``area`` [m²]
    (disc radius sqrt(area / pi)), ``step``, ``strain``, ``time`` [s] of rupture, ``bond``, ``event``); a run
    without cracks gets an empty crack grid (ParaView's legacy "XDMF Reader" reports an error on an empty
    topology and shows nothing; "Xdmf3 Reader S" and meshio read it), as does a run file from before cracks
    were recorded (no ``cracks`` group: an empty grid written inline).
    ``run``: the run's groups when at hand, ``{"final": ..., "cracks": ...}`` (what :func:`jcfpm.io.write_run`
    wrote: :func:`jcfpm.api.simulate` passes the result, so that the end of a run reads nothing back); unset:
    :func:`jcfpm.io.read_run` ``(run_file, final=True)``.
    """
    run_file = Path(run_file)
    run = read_run(run_file, final=True) if run is None else run
    spheres, cracks = xdmf_paths(run_file)
    name = run_file.name
    _write_xml(spheres, _xdmf_grid("spheres", name, "final", run["final"], "positions", XDMF_SPHERES))
    cr = run.get("cracks") or {}  # no crack yet: the zero-row datasets (meshio, the Xdmf3 readers: an empty grid)
    _write_xml(cracks, _xdmf_grid("cracks", name, "cracks", cr, "position" if "position" in set(cr) else None,
                                  XDMF_CRACKS))
    return spheres, cracks


def final_sphere_fields(run):
    """The sphere file's point data at the final state of a run file (:func:`jcfpm.io.read_run` with
    ``final=True``), as :func:`sphere_fields` gives them during a run: ``(positions (n, 3) [m], dict)``.
    ``displacement`` needs ``final/positions0`` (run files from before it have none); the per-sphere
    counts come from the bond state where the file has no ``sphere_*`` datasets."""
    fin = run["final"]
    pos = np.asarray(fin["positions"], dtype=np.float64)
    n = len(pos)
    ids, mode = np.asarray(fin["bond_ids"]).reshape(-1, 2), np.asarray(fin["bond_mode"])
    bt = fin.get("sphere_broken_tensile")
    bt = np.bincount(ids[mode == 1].ravel(), minlength=n) if bt is None else bt
    bs = fin.get("sphere_broken_shear")
    bs = np.bincount(ids[mode == 2].ravel(), minlength=n) if bs is None else bs
    dmg = fin.get("sphere_damage")
    if dmg is None:
        dmg = (bt + bs) / np.maximum(np.bincount(ids.ravel(), minlength=n), 1)
    data = {"radius": np.asarray(fin["radii"], dtype=np.float64)}
    if "clump_id" in fin:  # a clump packing's members, each with its clump
        data["clump"] = np.asarray(fin["clump_id"], dtype=np.int32)
    if "positions0" in fin:
        data["displacement"] = pos - fin["positions0"]
    if "velocities" in fin:
        data["velocity"] = np.asarray(fin["velocities"], dtype=np.float64)
    data.update(broken_bonds=(bt + bs).astype(np.int32), broken_tensile=np.asarray(bt, dtype=np.int32),
                broken_shear=np.asarray(bs, dtype=np.int32), damage=np.asarray(dmg, dtype=np.float64))
    return pos, data


def final_crack_fields(run):
    """The crack file's points and point data from a run file's ``cracks`` group, in bond order, as
    :func:`crack_fields` gives them during a run: ``(points (m, 3) [m], dict)``; ``disc_radius`` [m] is
    ``sqrt(area / pi)`` (the bond radius ``min(Ra, Rb)``).  None for a run file without the group."""
    cr = run.get("cracks")
    if cr is None or "position" not in cr:
        return None
    srt = np.argsort(np.asarray(cr["bond"]), kind="stable")
    ab = np.asarray(cr["sphere_ids"]).reshape(-1, 2)[srt].astype(np.int64)
    return np.asarray(cr["position"], dtype=np.float64).reshape(-1, 3)[srt], {
        "mode": np.asarray(cr["mode"])[srt].astype(np.int32),
        "strain": np.asarray(cr["strain"], dtype=np.float64)[srt],
        "step": np.asarray(cr["step"])[srt].astype(np.int64),
        "bond": np.asarray(cr["bond"])[srt].astype(np.int64),
        "sphere_a": ab[:, 0],
        "sphere_b": ab[:, 1],
        "normal": np.asarray(cr["normal"], dtype=np.float64).reshape(-1, 3)[srt],
        "energy": np.asarray(cr["energy"], dtype=np.float64)[srt],
        "disc_radius": np.sqrt(np.asarray(cr["area"], dtype=np.float64)[srt] / np.pi),
    }


def export_final(run, outdir, prefix="run"):
    """Write the final state of a run file (:func:`jcfpm.io.read_run` with ``final=True``) to ``outdir``:
    ``PREFIX_particles_NNNNNN.vtu``, ``PREFIX_cracks_NNNNNN.vtu`` and ``PREFIX_discs_NNNNNN.vtu`` (NNNNNN the
    last step; the fields of the module docstring) and ``PREFIX_{particles,cracks,discs}.pvd``, one frame
    each at the final time [s].  A run file without a ``cracks`` group (written before cracks were
    recorded) gives the particles alone.  Returns ``{kind: [vtu, pvd]}``."""
    outdir = Path(outdir)
    h, at = run["history"], run["attrs"]
    step = int(h["step"][-1]) if len(h.get("step", ())) else int(at.get("steps", 0))
    t = float(h["time"][-1]) if len(h.get("time", ())) else step * float(at.get("dt", 0.0))
    extra = {"step": step}
    if len(h.get("strain", ())) and len(h.get("stress", ())):
        extra.update(strain=f"{float(h['strain'][-1]):.9g}", stress=f"{float(h['stress'][-1]):.9g}")
    written = {}

    def frame(kind, write):
        name = f"{prefix}_{kind}_{step:06d}.vtu"
        write(outdir / name)
        pvd = outdir / f"{prefix}_{kind}.pvd"
        write_pvd(pvd, [(t, name, extra)])
        written[kind] = [outdir / name, pvd]

    pos, pdata = final_sphere_fields(run)
    frame("particles", lambda p: write_vtu(p, pos, pdata))
    cracks = final_crack_fields(run)
    if cracks is not None:
        cpts, cdata = cracks
        frame("cracks", lambda p: write_vtu(p, cpts, cdata))
        frame("discs", lambda p: write_discs(p, cpts, cdata["normal"], cdata["disc_radius"],
                                             {"mode": cdata["mode"], "step": cdata["step"], "energy": cdata["energy"]}))
    return written
