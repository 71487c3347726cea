"""The end of a vtdaf process: its objects left to the operating system instead of the garbage collector.

Why.  A process that has run numba's kernels holds some 165,000 objects the garbage collector tracks
(after a 400 km/h ``vtdaf scenario``: numba's type registries and compiled-function records, llvmlite's,
scipy's and pandas' modules).  When it ends, the interpreter clears its modules one by one and runs the
cyclic garbage collector over them as it goes: measured on the project's AMD EPYC machine, 0.46-0.77 s
(median 0.54 s) after that scenario, a quarter of the command, and 0.23-0.42 s after a workflow's dynamics
job, against 0.04-0.09 s with the objects frozen first (``docs/benchmarks.md``, "A process's end").

What it does.  :func:`freeze_objects_at_exit` registers :func:`gc.freeze` with :mod:`atexit`: when the
process ends, normally or by an exception, the handlers registered before it still run, then every object
alive moves to the collector's permanent generation, which its passes skip; the memory goes back with the
process.  Nothing else changes: the exit status, the traceback of an uncaught exception, the streams flushed
and closed by the interpreter, the results.  It does not reclaim reference cycles whose finalizers would
have run at the end (Python does not promise those to run at exit either): vtdaf closes every file it writes
before it returns (``vtdaf.io``'s atomic writes).

Called by the ``vtdaf`` command (:func:`vtdaf.cli.main`) and by every workflow script
(:func:`vtdaf.workflow_support.start_script`).
"""

from __future__ import annotations

import atexit
import gc

__all__ = ["freeze_objects_at_exit"]

_registered = False


def freeze_objects_at_exit() -> None:
    """Have :func:`gc.freeze` run when the process ends (module docstring); once per process however often
    it is called."""
    global _registered
    if not _registered:
        atexit.register(gc.freeze)
        _registered = True
