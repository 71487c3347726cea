"""What the workflow sets in Snakemake's scheduler on a run: the Snakefile's ``onstart`` handler calls
:func:`drop_default_rate_limiter`.  No workflow script imports this module, so an edit to it reruns no job
(:mod:`vtdaf.workflow_imports`).
"""

from __future__ import annotations

#: Snakemake's default job rate limit (``--max-jobs-per-timespan 100/1s``): jobs, seconds.
SNAKEMAKE_DEFAULT_RATE_LIMIT = (100, 1)


def drop_default_rate_limiter(workflow) -> bool:
    """On a local run, switch off Snakemake's job rate limiter while it holds Snakemake's default (100 jobs a
    second); called from the workflow's ``onstart`` handler, after the scheduler is built and before it runs.
    Returns whether the limiter was dropped.

    Why.  With a rate limiter, Snakemake (9.27) ends every scheduling round by starting a timer that wakes the
    scheduler again one timespan later, whether or not the limit held anything back, and the round that
    timer wakes starts the next timer.  Every finished job starts such a chain, so the rounds grow with the
    jobs finished: the paper's grid ran 21,000-22,000 rounds for 197 jobs (each resets and validates the ready
    jobs and stats their inputs), 61-72 s of the main process's CPU on two cores against 10-14 s without the
    limiter (AMD EPYC, 2026-12-25).  On one machine 100 jobs a second never binds, so dropping the limiter
    changes no job and no order of jobs; the rounds fall to one per finished job.  A limit the user chose (any
    other value), and every cluster run (``--executor``), keep theirs.
    """
    scheduler = getattr(workflow, "scheduler", None)
    limiter = getattr(scheduler, "job_rate_limiter", None)
    if limiter is None or not getattr(workflow, "local_exec", False):
        return False
    if (getattr(limiter, "max_jobs", None), getattr(limiter, "timespan", None)) != SNAKEMAKE_DEFAULT_RATE_LIMIT:
        return False
    scheduler.job_rate_limiter = None
    return True
