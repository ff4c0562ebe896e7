"""ParaView output (VTK XML, written with meshio): spheres and broken bonds as time series.

:class:`VtkWriter` is an ``on_sample(test)`` callback for
:meth:`jcfpm.scenes.base.LoadTest.run` and :func:`jcfpm.api.simulate`.  At the first
history sample, at the first sample at or past each multiple of ``every`` steps and at the
last sample, it writes two files in ``outdir``:

``PREFIX_particles_NNNNNN.vtu``
    one vertex cell per sphere, input order (point i is sphere i of the packing);
    point data ``radius`` (n,) [m], ``displacement`` (n, 3) [m] from the initial
    positions (step 0, also after a resume), ``velocity`` (n, 3) [m/s],
    ``broken_bonds`` (n,) [-] (bonds of that sphere broken so far).
``PREFIX_cracks_NNNNNN.vtu``
    one vertex cell per broken bond, in the order of the run file's ``final/bond_*``
    arrays, at the contact point (middle of the overlap, or of the gap, between the
    two spheres on the line joining their centres); point data ``mode`` (1 tensile,
    2 shear), ``strain`` [-] at rupture (the rupture step interpolated on the
    history), ``step`` [-] of rupture, ``bond`` [-] (index into ``final/bond_ids``),
    ``sphere_a``, ``sphere_b`` [-] (input indices).

NNNNNN is the step.  ``PREFIX_particles.pvd`` and ``PREFIX_cracks.pvd`` list the
frames with ``timestep`` = simulated time [s] (each ``DataSet`` also carries ``step``,
``strain`` and ``stress`` [Pa] attributes, which ParaView ignores); open one in
ParaView to play the test.  Every file is written atomically
(:func:`jcfpm.io.atomic_path`), the collections rewritten after each frame, so a
killed run leaves a playable series.  A resumed run starts a new series (collections
listing the frames written since).

meshio cannot read back a file without points (ParaView can): the crack files of the
frames before the first rupture have no points.
"""
from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from .io import atomic_path


def _vertex_mesh(points, point_data):
    n = len(points)
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(n, 1))]
    return meshio.Mesh(np.ascontiguousarray(points, dtype=np.float64), cells, point_data=point_data)


def write_vtu(path, points, point_data):
    """Write points (m, 3) [m] as vertex cells with ``point_data`` to a ``.vtu`` file, atomically."""
    mesh = _vertex_mesh(points, point_data)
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
    import xml.etree.ElementTree as ET

    path = Path(path)
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]


def sphere_fields(test, ref_pos):
    """Point data of the sphere file, input order: ``(positions (n,3) [m], dict)``."""
    sc, inv = test.sc, test.inv
    nb = sc.n_bonds
    broken = sc.broken_mode != 0
    per_sphere = (np.bincount(sc.ia[:nb][broken], minlength=sc.n)
                  + np.bincount(sc.ib[:nb][broken], minlength=sc.n))  # stored order
    pos = sc.pos[inv]
    return pos, {
        "radius": sc.radius[inv],
        "displacement": pos - ref_pos,
        "velocity": sc.vel[inv],
        "broken_bonds": per_sphere[inv].astype(np.int32),
    }


def crack_fields(test):
    """Points at the contact of every broken bond and their point data: ``(points (m,3) [m], dict)``."""
    from .scenes.base import strain_at_steps as _strain_at_steps

    sc = test.sc
    k = np.flatnonzero(sc.broken_mode != 0)
    a, b = sc.ia[k], sc.ib[k]
    xa, xb = sc.pos[a], sc.pos[b]
    ra, rb = sc.radius[a], sc.radius[b]
    d = xb - xa
    dist = np.sqrt(np.sum(d * d, axis=1))
    # Yade's contact point: the middle of the overlap (or gap) along the centre line
    s = (ra + 0.5 * (dist - ra - rb)) / np.maximum(dist, 1e-300)
    pts = xa + s[:, None] * d
    steps = sc.broken_step[k]
    return pts, {
        "mode": sc.broken_mode[k].astype(np.int32),
        "strain": _strain_at_steps(steps, test.hist),
        "step": steps.astype(np.int64),
        "bond": k.astype(np.int64),
        "sphere_a": sc.order[a].astype(np.int64),
        "sphere_b": sc.order[b].astype(np.int64),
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
        self.frames = {"particles": [], "cracks": []}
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
        self.last_step = step

    def pvd(self, kind):
        """Path of the collection of ``kind`` ('particles' or 'cracks')."""
        return self.outdir / f"{self.prefix}_{kind}.pvd"
