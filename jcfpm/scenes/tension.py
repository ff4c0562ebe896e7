"""Direct (uniaxial) tension of the specimen: the loaded layers pulled apart.

The same two loaded layers as the compression test (:mod:`jcfpm.scenes.platens`, within
2.2 R of each end) move apart at the strain rate, free laterally and in rotation, the
interior started on the matching velocity profile; stress
``(|sum F_top| + |sum F_bottom|) / (2 A)`` and strain ``h / h0 - 1``, both tension
positive; the peak stress is the uniaxial tensile strength (``uts`` [Pa]).  The run stops
after the post-peak drop (below ``stop_fraction`` of the peak).  It is Yade's
``UniaxialStrainer`` with a positive strain rate (reference:
../shared/reference/yade/yade_uniax_signed.py ``sign=1``).  Default rate 0.05 /s, the
rate of the Yade reference.
"""
from .platens import PlatenTest


class DirectTension(PlatenTest):
    NAME = "tension"
    PEAK_NAME = "uts"
    PEAK_LABEL = "UTS"
    SENSE = -1.0
    DEFAULT_STRAIN_RATE = 0.05
