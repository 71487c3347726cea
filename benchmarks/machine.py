"""The machine a benchmark ran on, as every benchmark prints it: the CPU model (``/proc/cpuinfo``'s "model name";
``platform.processor()`` where there is none), the cores, the Python and the date.  The project's machines
differ about 2x in speed, so a figure without its CPU says little."""

from __future__ import annotations

import datetime as dt
import os
import platform
from pathlib import Path


def cpu_model() -> str:
    """The CPU's model name, e.g. ``AMD EPYC`` or ``Intel(R) Xeon(R) Platinum 8375C CPU @ 2.90GHz``."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_line() -> str:
    """One line: CPU model, cores, architecture, Python, date."""
    return (f"machine: {cpu_model()} ({os.cpu_count()} cores, {platform.machine()}), Python "
            f"{platform.python_version()}; {dt.date.today().isoformat()}")
