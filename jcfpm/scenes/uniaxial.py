"""Uniaxial (unconfined) compression of the specimen: thesis 4.4.2, Fig. 5.1, eq. 5.1-5.2.

The loaded layers (:mod:`jcfpm.scenes.platens`) approach each other at the strain rate;
compression is positive; the peak stress is the UCS (``ucs`` [Pa]).  Default rate 0.5 /s
(the thesis' 0.05 mm/ms on the 100 mm cylinder; the stability study puts its bias at
+2.6 % against 0.05 /s, docs/stability.md).
"""
from .platens import PlatenTest


class UniaxialCompression(PlatenTest):
    NAME = "uniaxial"
    PEAK_NAME = "ucs"
    PEAK_LABEL = "UCS"
    SENSE = 1.0
    DEFAULT_STRAIN_RATE = 0.5
