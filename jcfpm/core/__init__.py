"""The time-stepping core: scene state (:mod:`.state`), neighbour search (:mod:`.neighbours`),
force reduction and integrator (:mod:`.integrate`), numerical parameters (:mod:`.numerics`).

Nothing here knows a contact law's physics or a test's boundary: the law comes from
:mod:`jcfpm.laws`, the boundary (a per-degree-of-freedom mask and external forces) from
the test scene (:mod:`jcfpm.scenes`)."""
