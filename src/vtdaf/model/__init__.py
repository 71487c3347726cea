"""The physics: parameters, irregularity spectra and samples, the vehicle, the track, the coupled system,
the numba kernels that step it, and one scenario's run from a profile to the peaks under every fastener.

May import: :mod:`vtdaf.paper` and :mod:`vtdaf.io`.  Nothing here imports :mod:`vtdaf.stats`,
:mod:`vtdaf.inspection`, :mod:`vtdaf.figures` or the workflow glue.
"""
