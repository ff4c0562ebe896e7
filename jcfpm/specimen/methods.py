"""The packing methods, by name: ``METHODS = {name: Method(generate, summary, ...)}``.

A method is one module with ``generate(radius, fuzz, rng, shape, lo, hi, vol) -> (positions, radii,
method attrs)``: the spheres inside the specimen, in the order they are to be stored (``radius`` [m]
and ``fuzz`` [-] validated, ``rng`` a ``numpy.random.Generator`` seeded by the caller, ``lo``, ``hi``
the specimen's bounding box and ``vol`` its volume, from
:func:`jcfpm.specimen.geometry.specimen_bounds`), and one line here.  ``jcfpm pack --method`` and
:func:`jcfpm.specimen.checks.check_arguments` take the names from here; the workflow's config schema
(workflow/schemas/config.schema.yaml) lists the methods a study may use by itself.

The registry has a module of its own, below :mod:`jcfpm.specimen.checks` (which checks the names
against it) and above the generators; :mod:`jcfpm.specimen` re-exports it.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

from . import hexagonal, random, relaxed, rsa


class Method(NamedTuple):
    """A registered packing method."""

    generate: Callable
    """``generate(radius, fuzz, rng, shape, lo, hi, vol) -> (positions, radii, method attrs)``."""
    summary: str
    """What it is, in a few words (``jcfpm pack --help``)."""
    one_radius: str = ""
    """Non-empty for a mono-disperse method: fuzz must be 0, and this says why."""
    graded: bool = False
    """The method takes a grading: ``generate(..., unit_radii=...)`` (:mod:`jcfpm.specimen.grading`)."""


METHODS = {
    "random": Method(random.generate, "Yade's randomDensePack (tiled periodic cell)", graded=True),
    "relaxed": Method(relaxed.generate, "one untiled periodic cell"),
    "hexagonal": Method(hexagonal.generate, "Yade's regularHexa", one_radius="a regular lattice has one radius"),
    "rsa": Method(rsa.generate, "random sequential addition"),
}


def get_method(name):
    """The packing method registered as ``name``."""
    try:
        return METHODS[name]
    except KeyError:
        raise KeyError(f"packing method {name!r}: not registered; registered: {', '.join(METHODS)}") from None
