"""Calibration 2: every target's measured value with its sd against the calibrated and the uncalibrated model,
each divided by the measured value (vtdaf.figures.calibration.fig_calibration)."""
from vtdaf import workflow_support as ws

ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.calibration import fig_calibration

meta = io.read_metadata(snakemake.input.residuals)["calibration"]
fig_calibration(io.read_table(snakemake.input.residuals, tables.CALIBRATION_RESIDUALS),
                        ws.figure_paths(snakemake),
                        estimates=io.read_table(snakemake.input.estimates, tables.CALIBRATION_ESTIMATES),
                        chi2=meta["chi2"], dof=meta["dof"], seeds=meta["seeds"], targets=meta["targets"])
