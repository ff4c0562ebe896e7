"""Test scenes, by name: boundary conditions, measured quantities and stop rule of a test.

A scene is one module with a :class:`jcfpm.scenes.base.LoadTest` subclass and one line
here; ``jcfpm simulate --scene NAME`` (``--param scene=NAME``) then runs it.
"""
from ..core.paramtable import Param
from .base import PARAMS as _LOADING
from .brazilian import BrazilianSplitting
from .confined import ConfinedCompression
from .tension import DirectTension
from .uniaxial import UniaxialCompression

SCENES = {
    "uniaxial": UniaxialCompression,  # unconfined compression (thesis 4.4.2)
    "tension": DirectTension,  # direct tension: the loaded layers pulled apart
    "confined": ConfinedCompression,  # lateral pressure, then axial compression (thesis 6.2)
    "brazilian": BrazilianSplitting,  # splitting test (ASTM C496): the cylinder on its side between platens
}

#: the loading parameters: which scene, what the scenes share, then each scene's own (``cls.PARAMS``)
PARAMS = {"scene": Param("uniaxial", str, "-", "test scene", choices=tuple(SCENES)), **_LOADING,
          **{k: v for cls in SCENES.values() for k, v in getattr(cls, "PARAMS", {}).items()}}


def get_scene(name):
    """The test class registered as ``name``."""
    try:
        return SCENES[name]
    except KeyError:
        raise KeyError(f"scene {name!r}: not registered; registered: {', '.join(SCENES)}") from None


def run_test(positions, radii, params, attrs=None, progress=None, on_sample=None, clump_id=None):
    """Run the test ``params['scene']`` on a packing: ``dict(attrs, params, history, final)``
    (see :meth:`jcfpm.scenes.base.LoadTest.result`); ``clump_id``: the clump of each sphere of a clump
    packing (:func:`jcfpm.io.read_clumps`), None for spheres."""
    test = get_scene(params.get("scene", "uniaxial"))(positions, radii, params, attrs, clump_id=clump_id)
    return test.run(progress=progress, on_sample=on_sample)
