"""Calibration 3: the paper's grid under the calibrated overlay, by a nested Snakemake of this workflow in its
own working directory (results/calibration/grid; its log is this rule's): the config as it stands written
there with its file paths made absolute, the overlay put over it."""
from vtdaf import workflow_support as ws
from vtdaf import config as vc
ws.start_script(snakemake)
import shlex
import subprocess
import sys
from pathlib import Path

import yaml

from vtdaf import io

directory = Path(snakemake.params.directory)
directory.mkdir(parents=True, exist_ok=True)
grid_config = directory / "grid_config.yaml"
text = ("# The workflow config of `snakemake calibrated_grid` (the config as it stands, file paths absolute);\n"
        f"# the nested run puts {snakemake.input.overlay} over it.\n"
        + yaml.safe_dump(snakemake.params.config, sort_keys=True))
io.atomic_write(grid_config, lambda tmp: Path(tmp).write_text(text))
cmd = vc.calibrated_grid_command(snakemake.params.snakefile, directory, [grid_config, snakemake.input.overlay],
                                 snakemake.threads)
print(f"vtdaf: the calibrated grid: {shlex.join(cmd)}", file=sys.stderr, flush=True)
sys.exit(subprocess.run(cmd, stdout=sys.stderr, stderr=subprocess.STDOUT).returncode)
