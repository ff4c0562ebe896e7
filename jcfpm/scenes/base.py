"""What every test scene shares: the run loop, history sampling, divergence watch, stop rule,
result and checkpoint (:class:`LoadTest`), and the loading parameters.

A scene subclasses :class:`LoadTest` (or :class:`jcfpm.scenes.platens.PlatenTest`) and
supplies its boundary (:meth:`LoadTest.setup`: the scene's ``fixed`` mask, ``f_ext`` and
initial velocities), its measured quantities (:meth:`LoadTest.stress`,
:meth:`LoadTest.strain`, both positive in the scene's own loading sense) and the names of
its result (``PEAK_NAME``: ``ucs``, ``uts``, ...).  Every scene writes ``peak_stress`` [Pa]
and ``strain_at_peak`` [-].

History (one row every ``record_every`` steps): ``step``, ``time`` [s], ``strain`` [-],
``stress`` [Pa], ``broken_tensile``, ``broken_shear``, ``kinetic_energy`` [J], ``work``
[J] (of the loading, trapezoids of ``A h0 sigma d eps``), ``elastic_energy`` [J] and
``n_interactions``, plus what a scene adds (``EXTRA_HISTORY``).
"""
from __future__ import annotations

import math
import time
from collections.abc import Mapping

import numba
import numpy as np

from .. import __version__
from ..core.numerics import set_threads
from ..core.paramtable import Param
from ..core.state import Scene
from ..laws import get_law
from .acoustic import run_records
from .analysis import curve_summary, strain_at_steps

class LazyArrays(Mapping):
    """``name -> array``, each made when it is read and not kept: a run's ``final`` group, so that
    writing it (one array at a time) adds no more than its largest array to the peak memory.  Built
    from functions of no argument (``LazyArrays(name=fn, ...)``); :meth:`update` adds arrays as they are."""

    def __init__(self, **makers):
        self._make = dict(makers)

    def update(self, arrays):
        for k, v in arrays.items():
            self._make[k] = (lambda v=v: v)

    def __getitem__(self, k):
        return self._make[k]()

    def __iter__(self):
        return iter(self._make)

    def __len__(self):
        return len(self._make)


#: loading parameters shared by the scenes (``scene`` itself is added by :mod:`jcfpm.scenes`)
PARAMS = {
    "strain_rate": Param(None, float, "1/s",
                         "strain rate (total platen speed / initial length); default: the scene's "
                         "(uniaxial 0.5, tension 0.05)", 0.0, True, 1000.0, False),
    "stop_fraction": Param(0.5, float, "-", "stop once the stress falls below this fraction of the peak",
                           0.0, False, 1.0, True),
    "max_strain": Param(0.01, float, "-", "stop at this strain (in the scene's loading sense)", 0.0, True, 0.5, False),
    "yade_compat": Param(False, bool, "-",
                         "Yade's conventions where jcfpm differs: stress area (approxSectionArea), gauge length "
                         "L0, and a bond broken in shear keeps the bond friction angle"),
}


HISTORY_KEYS = ("step", "time", "strain", "stress", "broken_tensile", "broken_shear", "kinetic_energy",
                "work", "elastic_energy", "n_interactions")

#: a sphere this many specimen sizes from the specimen's centre means the run has blown up
ESCAPE_FACTOR = 2.0


class LoadTest:
    """One test on one packing: set-up, run loop, checkpoint state and result.

    positions (n,3) [m], radii (n,) [m] (input order), params: a dict from
    :func:`jcfpm.params.validate_params`, attrs: packing attributes (shape, size).
    Subclasses set ``NAME``, ``PEAK_NAME``, ``DEFAULT_STRAIN_RATE`` [1/s] and implement
    :meth:`setup`, :meth:`stress`, :meth:`strain`.
    """

    NAME = ""
    PEAK_NAME = "peak_stress"
    #: how summaries name the peak, the strain and the secant slope (None: the slope is not reported)
    PEAK_LABEL = "peak stress"
    STRAIN_LABEL = "strain"
    MODULUS_LABEL = "Young's modulus"
    PARAMS = {}  # the scene's own parameters (merged into jcfpm.params.PARAMS)
    DEFAULT_STRAIN_RATE = 0.5
    EXTRA_HISTORY = ()
    #: units (CF) of the scene's own history columns; a column not named here is dimensionless ('1')
    HISTORY_UNITS = {}
    #: the scene's own scalars and arrays that a checkpoint must hold
    SCENE_SCALARS = ()
    SCENE_ARRAYS = ()

    def __init__(self, positions, radii, params, attrs=None, clump_id=None):
        self.params = dict(params)
        self.attrs = dict(attrs or {})
        set_threads(params["threads"], len(radii))
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        radii = np.ascontiguousarray(radii, dtype=np.float64)
        self.pos0 = positions.copy()  # initial positions (n, 3) [m], input order
        t_setup = time.time()
        self.compat = bool(params["yade_compat"])
        #: (n,) the clump of each sphere, input order (-1: on its own), or None: spheres only (jcfpm.core.clumps)
        self.clump_id = None if clump_id is None else np.asarray(clump_id, dtype=np.int64)
        sc = self.sc = Scene(positions, radii, params, get_law(params["law"]), clump_id=self.clump_id,
                             clump_discretization=int(self.attrs.get("clump_discretization", 0)))
        self.inv = np.empty(sc.n, dtype=np.int64)
        self.inv[sc.order] = np.arange(sc.n)
        self.setup(positions, radii)
        sc.prepare(params["verlet_margin"] * float(sc.radius.min()))
        self.setup_s = time.time() - t_setup
        # divergence watch: energy balance and escaping spheres
        self.ke0 = sc.kinetic_energy()
        self.work = 0.0
        self.work_ext = 0.0  # work of external forces (f_ext) a scene applies [J]
        self.centre = 0.5 * (positions.min(axis=0) + positions.max(axis=0))
        self.size = float(np.max(np.ptp(positions, axis=0)))
        self.hist = {k: [] for k in HISTORY_KEYS + self.EXTRA_HISTORY}
        self.next_rec = params["record_every"]
        self.peak = 0.0
        self.status = None
        self.wall_s = 0.0
        self.jit_s = 0.0
        self.resumed_at = -1

    # ------------------------------------------------------------------ the scene's part
    @property
    def strain_rate(self):
        """The loading rate of this run [1/s] (the parameter, or the scene's default)."""
        r = self.params.get("strain_rate")
        return self.DEFAULT_STRAIN_RATE if r is None else r

    def setup(self, positions, radii):
        """Boundary and initial velocities on ``self.sc``; ``self.area`` [m^2], ``self.h0`` [m]."""
        raise NotImplementedError

    def stress(self):
        """The measured stress [Pa], positive in the scene's loading sense."""
        raise NotImplementedError

    def strain(self):
        """The measured strain [-], positive in the scene's loading sense."""
        raise NotImplementedError

    def sample_extra(self):
        """Values of ``EXTRA_HISTORY`` at a sample (dict)."""
        return {}

    def before_chunk(self):
        """Called before every chunk of ``record_every`` steps (a scene's boundary updates)."""

    def result_attrs(self):
        """The scene's own run attributes."""
        return {}

    def final_arrays(self):
        """The scene's own arrays in ``final``."""
        return {}

    # ------------------------------------------------------------------ run loop
    def run(self, progress=None, on_sample=None, checkpoint=None, checkpoint_every_s=300.0):
        """Run until a stop rule fires.  ``on_sample(test)`` is called after every history
        sample; ``checkpoint(test)`` every ``checkpoint_every_s`` seconds of wall time."""
        sc, p = self.sc, self.params
        set_threads(p["threads"], sc.n)
        t0 = time.time()
        sc.warm_up()
        self.jit_s += time.time() - t0
        rec = p["record_every"]
        t_run = t_last = time.time()
        wall0, step0 = self.wall_s, sc.step
        while self.status is None:
            self.before_chunk()
            sc.advance(self.next_rec - sc.step)
            self.next_rec += rec
            self._sample()
            if on_sample is not None:
                on_sample(self)
            if progress is not None:
                progress(sc.step, self.hist["strain"][-1], self.hist["stress"][-1], self.peak,
                         (sc.step - step0) / max(time.time() - t_run, 1e-9))
            if checkpoint is not None and time.time() - t_last >= checkpoint_every_s and self.status is None:
                self.wall_s = wall0 + time.time() - t_run
                checkpoint(self)
                t_last = time.time()
        self.wall_s = wall0 + time.time() - t_run
        if progress is not None:
            progress(sc.step, self.hist["strain"][-1], self.hist["stress"][-1], self.peak,
                     (sc.step - step0) / max(time.time() - t_run, 1e-9), final=True)
        sc.release_neighbour_list()  # the output's arrays take their place
        return self.result()

    def _sample(self):
        sc, p, h = self.sc, self.params, self.hist
        sig, eps, ke = self.stress(), self.strain(), sc.kinetic_energy()
        bt, bs = sc.broken_counts()
        # work of the loading [J]: A h0 * integral of sigma d(eps), trapezoids between samples
        s0, e0 = (h["stress"][-1], h["strain"][-1]) if h["stress"] else (0.0, 0.0)
        self.work += self.area * self.h0 * 0.5 * (s0 + sig) * (eps - e0)
        row = {"step": sc.step, "time": sc.step * sc.dt, "strain": eps, "stress": sig,
               "broken_tensile": bt, "broken_shear": bs, "kinetic_energy": ke, "work": self.work,
               "elastic_energy": sc.elastic_energy(),
               "n_interactions": int(np.count_nonzero(sc.state[: sc.n_act]))}
        row.update(self.sample_extra())
        for k in h:
            h[k].append(row[k])
        cause = self._divergence(sig, ke)
        if cause:
            zmax = int(np.max(sc.bond_counts()[0])) if sc.n_bonds else 0
            self.status = (f"diverged at step {sc.step}: {cause}; time step too large for this coordination "
                           f"({sc.coordination():.1f} bonds per sphere, up to {zmax}): "
                           f"try dt_safety <= {0.5 * p['dt_safety']:g}")
            return
        self.peak = max(self.peak, sig)
        self.status = self.stop_reason(sig, eps)

    def stop_reason(self, sig, eps):
        """Status once the run should stop, else None: ``ok`` after the post-peak drop below
        ``stop_fraction`` of the peak, ``max_strain``, ``max_steps``."""
        p = self.params
        if len(self.hist["stress"]) > 20 and self.peak > 0 and sig < p["stop_fraction"] * self.peak:
            return "ok"
        if eps >= p["max_strain"]:
            return "max_strain"
        if self.sc.step >= p["max_steps"]:
            return "max_steps"
        return None

    def _divergence(self, sig, ke):
        """Why the run has blown up, or '' (checked at every history sample)."""
        if not (math.isfinite(sig) and math.isfinite(ke)):
            return "non-finite stress or kinetic energy"
        # energy conservation: kinetic energy can never exceed the initial one plus the loading's work
        # (healthy runs stay below 2 % of it; an explicit-integration instability exceeds it at once)
        put_in = self.ke0 + max(self.work, 0.0) + max(self.work_ext, 0.0)
        if ke > put_in and ke > 1e-12:
            return f"kinetic energy {ke:.3g} J exceeds the work put in, {put_in:.3g} J"
        sc = self.sc
        far = np.abs(sc.pos - self.centre).max(axis=1)
        d = far.max()
        if not math.isfinite(d):
            return "a sphere has a non-finite position"
        if d > ESCAPE_FACTOR * self.size:
            # a sphere the specimen has shed (no interaction left: debris flying off a broken
            # specimen at a finite speed) is not a blow-up; an attached one this far away is
            attached = sc.attached()
            da = far[attached].max() if attached.any() else 0.0
            if da > ESCAPE_FACTOR * self.size:
                return f"a sphere is {da / self.size:.1f} specimen sizes from the centre"
            self.shed = int(np.count_nonzero(~attached & (far > ESCAPE_FACTOR * self.size)))
        return ""

    # ------------------------------------------------------------------ output
    def result(self):
        """``dict(attrs, params, history, final)`` for :func:`jcfpm.io.write_run`."""
        sc, hist = self.sc, self.hist
        summ = curve_summary(hist["strain"], hist["stress"])
        bt, bs = sc.broken_counts()
        wall = self.wall_s
        out_attrs = {self.PEAK_NAME: summ["ucs"]}
        out_attrs.update(
            scene=self.NAME, peak_stress=summ["ucs"], strain_at_peak=summ["strain_at_peak"],
            young_modulus=summ["young_modulus"], strain_rate=self.strain_rate,
            n_particles=sc.n, n_bonds_initial=sc.n_bonds, coordination=sc.coordination(),
            steps=sc.step, dt=sc.dt, wall_time_s=wall, setup_time_s=self.setup_s, jit_load_time_s=self.jit_s,
            particle_steps_per_s=sc.n * sc.step / max(wall, 1e-12), status=self.status or "running",
            broken_tensile=bt, broken_shear=bs, stress_area=self.area, stress_area_method=self.area_note,
            gauge_length=self.h0, threads=numba.get_num_threads(),
            resumed_at_step=self.resumed_at, kinetic_energy_initial=self.ke0, jcfpm_version=__version__,
            spheres_shed=int(getattr(self, "shed", 0)), n_clumps=len(sc.clump_ptr) - 1,
        )
        out_attrs.update(self.result_attrs())
        inv = self.inv

        def bond_ids():  # in the input order, int32 all the way (no int64 temporaries of every bond)
            order = sc.order.astype(np.int32)
            a, b = sc.bond_pairs()
            a_in, b_in = order[a], order[b]
            del a, b
            ids = np.empty((sc.n_bonds, 2), dtype=np.int32)
            np.minimum(a_in, b_in, out=ids[:, 0])
            np.maximum(a_in, b_in, out=ids[:, 1])
            return ids

        final = LazyArrays(
            positions=lambda: sc.pos[inv], velocities=lambda: sc.vel[inv], radii=lambda: sc.radius[inv],
            bond_ids=bond_ids, bond_broken=lambda: (sc.broken_mode != 0).astype(np.int8),
            bond_mode=lambda: sc.broken_mode.copy(), bond_break_step=lambda: sc.broken_step.copy(),
            bond_break_strain=lambda: strain_at_steps(sc.broken_step, hist), positions0=lambda: self.pos0,
        )
        final.update(self.final_arrays())
        if len(sc.clump_ptr) > 1:  # the clump of each sphere (input order; -1: on its own), and the clumps' state
            final.update(dict(clump_id=sc.clump_of[inv].astype(np.int32), clump_positions=sc.clump_pos.copy(),
                              clump_orientations=sc.clump_ori.copy()))
        cracks, events, events_attrs, per_sphere = run_records(self)
        final.update(per_sphere)
        out_attrs.update(n_cracks=len(cracks["step"]), n_events=len(events["step"]))
        history = {k: np.asarray(v) for k, v in hist.items()}
        return dict(attrs=out_attrs, params=dict(self.params), history=history, final=final, cracks=cracks,
                    events=events, events_attrs=events_attrs, history_units=dict(self.HISTORY_UNITS))

    # ------------------------------------------------------------------ checkpoints
    STATE_SCALARS = ("compat", "area", "area_note", "h0", "next_rec", "peak", "wall_s", "setup_s", "jit_s",
                     "ke0", "work", "work_ext", "size")
    STATE_ARRAYS = ("inv", "centre", "pos0")

    def checkpoint_state(self):
        """Everything needed to continue the run bit for bit: ``(arrays, scalars)``."""
        arrays = {f"test/{k}": getattr(self, k) for k in self.STATE_ARRAYS + self.SCENE_ARRAYS}
        arrays.update({f"hist/{k}": np.asarray(v) for k, v in self.hist.items()})
        sc_arrays, sc_scalars = self.sc.checkpoint_state()
        arrays.update({f"scene/{k}": v for k, v in sc_arrays.items()})
        scalars = {k: getattr(self, k) for k in self.STATE_SCALARS + self.SCENE_SCALARS}
        scalars.update({f"scene.{k}": v for k, v in sc_scalars.items()})
        return arrays, scalars

    @classmethod
    def from_checkpoint_state(cls, arrays, scalars, params, attrs):
        """Rebuild a test from :meth:`checkpoint_state` (read back by :func:`jcfpm.io.read_checkpoint`)."""
        self = cls.__new__(cls)
        self.params, self.attrs = dict(params), dict(attrs)
        for k in cls.STATE_ARRAYS + cls.SCENE_ARRAYS:
            setattr(self, k, arrays[f"test/{k}"])
        for k in cls.STATE_SCALARS + cls.SCENE_SCALARS:
            setattr(self, k, scalars[k])
        self.hist = {k: list(arrays[f"hist/{k}"]) for k in HISTORY_KEYS + cls.EXTRA_HISTORY}
        self.sc = Scene.from_checkpoint_state({k[6:]: v for k, v in arrays.items() if k.startswith("scene/")},
                                              {k[6:]: v for k, v in scalars.items() if k.startswith("scene.")},
                                              params, get_law(params["law"]))
        self.clump_id = self.sc.clump_of[self.inv].astype(np.int64) if len(self.sc.clump_ptr) > 1 else None
        self.peak = float(self.peak)
        self.status = None
        self.resumed_at = int(self.sc.step)
        self.restore()
        return self

    def restore(self):
        """Rebuild what the scene derives from its state (measurement helpers) after a resume."""
