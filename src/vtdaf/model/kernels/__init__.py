"""The time-stepping kernels of the vehicle-track coupled model: numba, arrays in, preallocated arrays out.

Two integrators and what they share, one module each (import a name from the module that defines it; this
package re-exports nothing):

* :mod:`~vtdaf.model.kernels.layout`: the indices and counts of the kernels' arrays (``Z_*``, ``VEH_*``,
  ``TP_*``, ``N_*``, ``HIST_*``, ``RD_*``), the modes and status codes, the argument groups (``Run``,
  ``Track``, ``State``, ``Outputs``, ``Work``, ``LowSpeedRun``, ``LowSpeedTables``), ``output_arrays`` and
  ``FASTMATH``.  Pure Python: a caller that only builds arguments or reads outputs loads no numba;
* :mod:`~vtdaf.model.kernels.explicit`: the explicit kernel, the car and the modal track stepped together
  by Zhai's method (``run_kernel``, the reference, and ``work_arrays``, ``accelerations_once``);
* :mod:`~vtdaf.model.kernels.quasi_static_track`: the low-speed kernel, the car alone on a track that
  answers at once (``run_low_speed_kernel``).  It is not :mod:`vtdaf.model.low_speed`: that module, outside
  this package, builds the quasi-static track's tables this kernel reads, with scipy;
* :mod:`~vtdaf.model.kernels.car` and :mod:`~vtdaf.model.kernels.records`: the jitted pieces both kernels
  call, the half car's accelerations and the irregularity under a wheel, and what is recorded each step;
* :mod:`~vtdaf.model.kernels.cache`: ``cached_njit``, numba's ``njit(cache=True)`` with the on-disk cache
  keyed on every file of this package;
* :mod:`~vtdaf.model.kernels.native_fft`: rocket-fft's C library (the sine transforms) loaded for code from
  that cache, without rocket-fft's Python side and the scipy.fft it imports.

The cache.  numba keys a cached function on its own file alone, but the layout's constants and the helpers
of :mod:`~vtdaf.model.kernels.car` and :mod:`~vtdaf.model.kernels.records` are compiled into the kernels
of the other files.  So every jitted function here is cached under a stamp of all the package's sources
(:func:`vtdaf.model.kernels.cache.package_stamp`, through numba's cache locators): an edit to any file
recompiles them all on their next call, and ``tests/test_kernels_cache.py`` proves it on a copy of the
package.  Keep jitted code and the values it reads inside this package; a value it read from elsewhere
would again be frozen into the cache unseen.
"""
