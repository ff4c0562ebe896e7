"""Contact laws, by name.

A law is one module with the contract stated in :mod:`jcfpm.laws.jcfpm` (``PARAMS``,
``INTER_ARRAYS``, ``bond_range``, ``make_bonds``, ``material``, ``pair_stiffness``,
``advance``, ``compute_forces``, ``elastic_energy``, ``broken_counts``).  Adding one is that
module plus one line here; ``jcfpm simulate --param law=NAME`` then selects it.
"""
from . import jcfpm

LAWS = {
    "jcfpm": jcfpm,  # Jointed Cohesive Frictional Particle Model (Scholtes & Donze 2013; thesis 3.2.2)
}


def get_law(name):
    """The law module registered as ``name``."""
    try:
        return LAWS[name]
    except KeyError:
        raise KeyError(f"law {name!r}: not registered; registered: {', '.join(LAWS)}") from None
