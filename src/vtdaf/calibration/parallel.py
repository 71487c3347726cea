"""The passages of a calibration on worker processes (``vtdaf calibrate --jobs N``).

A model evaluation runs every target's passages (:func:`vtdaf.calibration.predictions.passages`), each
independent of the others; a finite-difference Jacobian is one evaluation per free key.  :class:`PassagePool`
runs the passages of a batch of evaluations (one point of the optimiser, or every column of a Jacobian, or
the seed sets at the estimate) on N worker processes at once, so that every core is busy even when there are
fewer points than workers.

* **The same numbers.**  A worker runs :func:`~vtdaf.calibration.predictions.run_passage` on the config the
  parent made (sent as :meth:`~vtdaf.model.params.ModelConfig.to_dict`, read back by ``from_dict``), and the
  parent puts the results together by the passages' places, never in the order they finish
  (:func:`~vtdaf.calibration.predictions.assemble`, the serial code's own sums): the predictions are bit for
  bit the serial run's.
* **One BLAS thread, always.**  The model's eigen-solutions differ in their last bits with the number of BLAS
  threads, so a calibration runs every passage with one, on workers or in this process
  (:func:`one_blas_thread`): its results do not depend on ``--jobs`` nor on the machine's cores.  The slabs'
  and bases' modes, which a process keeps for later models (:func:`vtdaf.model.track.free_free_modes`), are
  solved on one thread whoever asks, so a model built before the calibration does not change its bits.
* **One BLAS thread a worker.**  The workers are started by "spawn" (a fresh interpreter: numba and a
  forked BLAS thread pool do not mix), and with ``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS`` and
  ``MKL_NUM_THREADS`` at 1 in the environment they start with: a spawned worker imports the parent's main
  module, and with it numpy, before any initializer runs.  The pool sets them for as long as it lives (its
  workers start when first needed) and puts the parent's values back after.
* **Paid once a worker.**  The workers live as long as the pool (one pool for the whole calibration), so
  imports, numba's compiled kernels and the measured records are loaded once per worker; each keeps the
  models of the last :data:`KEEP_MODELS` configs it ran.  Each worker sticks to one evaluation while that has
  passages left, and the workers spread over the evaluations of a batch, so that a batch of as many
  evaluations as workers builds each model once; the slowest passages go first, so that the last to finish
  are short.

The main module of a program that calibrates with N > 1 must guard its work (``if __name__ ==
"__main__":``): a spawned worker imports it again.
"""

from __future__ import annotations

import os
import time
from collections import OrderedDict
from contextlib import contextmanager

__all__ = ["BLAS_VARS", "KEEP_MODELS", "check_jobs", "one_blas_thread", "PassagePool"]

#: The environment variables that set the BLAS libraries' threads, 1 in every worker.
BLAS_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: Models a worker keeps (each 20-30 MB on the paper's track): a batch of as many evaluations as workers has
#: each worker on one or two configs.
KEEP_MODELS = 2


def check_jobs(jobs, name: str = "jobs") -> int:
    """``jobs`` as the number of worker processes, an integer >= 1; ValueError naming ``name`` otherwise."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"{name} must be a whole number >= 1 (worker processes; 1: one after another), "
                         f"got {jobs!r}")
    return jobs


@contextmanager
def one_blas_thread():
    """Every BLAS library loaded in this process (numpy's and scipy's OpenBLAS) on one thread while the block
    runs, their threads as before after it (threadpoolctl)."""
    import scipy.linalg  # noqa: F401  (scipy's own BLAS loaded now, so that the limit reaches it too)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield


# --- in the workers ------------------------------------------------------------------------------------

_PREPARED: OrderedDict = OrderedDict()
_RECORDS = None


def _start_worker() -> None:
    # the environment the worker started with already says 1 (numpy is loaded by now); anything that reads
    # these later, in this process or one it starts, reads the same
    for var in BLAS_VARS:
        os.environ[var] = "1"


def _run(key: str, cfg_dict: dict, needs_daf: bool, targets: list, passage) -> tuple[list, float]:
    """One passage in a worker (:func:`vtdaf.calibration.predictions.run_passage`), on the model of the
    config ``cfg_dict`` (``key``: its hash), built here the first time."""
    global _RECORDS
    from vtdaf.calibration import predictions
    from vtdaf.model.params import from_dict

    entry = _PREPARED.pop((key, needs_daf), None)
    if entry is None:
        cfg = from_dict(cfg_dict)
        entry = (cfg, predictions.prepare(cfg, needs_daf))
    _PREPARED[(key, needs_daf)] = entry  # the latest last, the oldest dropped first
    while len(_PREPARED) > KEEP_MODELS:
        _PREPARED.popitem(last=False)
    if _RECORDS is None:
        _RECORDS = predictions.RecordCache()
    cfg, prep = entry
    return predictions.run_passage(cfg, prep, targets, passage, _RECORDS)


# --- in the parent -------------------------------------------------------------------------------------


class PassagePool:
    """``jobs`` worker processes for the passages of a calibration (module docstring); a context manager
    (the workers end with it).  :meth:`predict` runs a batch of evaluations."""

    def __init__(self, jobs: int):
        self.jobs = check_jobs(jobs)
        self._workers: list = []
        self._saved_env: dict = {}

    def __enter__(self) -> PassagePool:
        from concurrent.futures import ProcessPoolExecutor
        from multiprocessing import get_context

        self._saved_env = {var: os.environ.get(var) for var in BLAS_VARS}
        os.environ.update({var: "1" for var in BLAS_VARS})
        ctx = get_context("spawn")
        # one executor of one process per worker: the parent chooses which worker runs what (its models)
        self._workers = [ProcessPoolExecutor(max_workers=1, mp_context=ctx, initializer=_start_worker)
                         for _ in range(self.jobs)]
        return self

    def __exit__(self, *exc) -> None:
        for w in self._workers:
            w.shutdown(wait=True, cancel_futures=True)
        self._workers = []
        for var, value in self._saved_env.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value

    def predict(self, points: list[tuple]) -> list[tuple]:
        """The predictions of every point ``(cfg, targets, seeds)`` of a batch, each with the time [s] from
        the batch's start until its last passage was in: a list of (Predictions, seconds), in the points'
        order."""
        from concurrent.futures import FIRST_COMPLETED, wait

        from vtdaf.calibration import predictions
        from vtdaf.model.params import from_dict

        t0 = time.perf_counter()
        jobs, todo = [], []
        for i, (cfg, targets, seeds) in enumerate(points):
            d = cfg.to_dict()
            if from_dict(d) != cfg:  # a worker rebuilds the config from its values: it must be this one
                raise RuntimeError(f"config {cfg.config_hash()} does not read back from its values")
            needs = predictions.needs_daf(targets)
            done = predictions.passages(targets, [int(s) for s in seeds])
            jobs.append((d, cfg.config_hash(), needs, list(targets), done))
            # the slowest first: a passage at a lower speed runs longer over the same run length
            order = sorted(range(len(done)), key=lambda n: done[n].scenario[0])
            todo.append([(i, n) for n in order])
        results = [[None] * len(j[4]) for j in jobs]
        left = [len(j[4]) for j in jobs]
        finished = [0.0] * len(jobs)
        on = [None] * len(self._workers)     # the point each worker last ran
        busy = {}                            # future -> (worker, point, passage)

        def give(w: int) -> None:
            i = on[w]
            if i is None or not todo[i]:
                others = [sum(1 for v in busy.values() if v[1] == p) for p in range(len(jobs))]
                ranked = [p for p in range(len(jobs)) if todo[p]]
                if not ranked:
                    return
                # the most passages left per worker already on it: the workers spread over the points
                i = max(ranked, key=lambda p: (len(todo[p]) / (1 + others[p]), -p))
            _, n = todo[i].pop(0)
            d, key, needs, targets, done = jobs[i]
            on[w] = i
            busy[self._workers[w].submit(_run, key, d, needs, targets, done[n])] = (w, i, n)

        for w in range(len(self._workers)):
            give(w)
        try:
            while busy:
                ready, _ = wait(list(busy), return_when=FIRST_COMPLETED)
                # the finished ones in the order they were given, whatever the order they finished in
                for fut in sorted(ready, key=lambda f: (busy[f][1], busy[f][2])):
                    w, i, n = busy.pop(fut)
                    results[i][n] = fut.result()
                    left[i] -= 1
                    if not left[i]:
                        finished[i] = time.perf_counter() - t0
                    give(w)
        except BaseException:
            for fut in busy:
                fut.cancel()
            raise
        return [(predictions.assemble(targets, [int(s) for s in seeds], jobs[i][4], results[i]), finished[i])
                for i, (cfg, targets, seeds) in enumerate(points)]
