"""benchmarks/machine.py: every benchmark names its CPU.  Checked against ``lscpu``, which reads the CPU's
model name its own way (the cpuid/sysfs of util-linux), where the machine has it."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import machine  # noqa: E402


@pytest.mark.skipif(shutil.which("lscpu") is None, reason="no lscpu on this machine")
def test_the_cpu_model_is_lscpus():
    out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True, env={"LC_ALL": "C"}).stdout
    names = [line.split(":", 1)[1].strip() for line in out.splitlines() if line.startswith("Model name")]
    assert names and machine.cpu_model() == names[0]
    line = machine.machine_line()
    assert line.startswith(f"machine: {names[0]} (") and "cores" in line and "Python 3." in line
