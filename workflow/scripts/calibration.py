"""Calibration 1: the free keys of config `calibration.free` fitted to the targets (vtdaf.calibration.fit.calibrate,
a line per model evaluation in the log), written as a config overlay, a residual table and an estimate table."""
# Its passages run on the rule's threads as worker processes (vtdaf.calibration.parallel), which are spawned and
# import this script again: the work is done only where it is run, not where it is imported.
from vtdaf import workflow_support as ws
from vtdaf import config as vc


def main():
    cfg = ws.start_script(snakemake)
    import sys
    from pathlib import Path

    from vtdaf import io, tables
    from vtdaf.calibration import fit, predictions, targets as tg
    from vtdaf.model.simulate import build_model

    cal = snakemake.params.calibration
    path = snakemake.input.targets
    make_cfg = vc.calibration_make_cfg(cfg)
    free = vc.calibration_free(cal["free"], make_cfg)
    # every row checked again, now with the stretch the car passes whole (the model built once)
    targets = tg.read_targets(path, predictions.daf_stretch_m(build_model(cfg)))
    base = fit.config_values(cfg, [f.key for f in free])
    seeds = range(int(cal["seeds"]))
    print(f"vtdaf: calibrating {', '.join(f.key for f in free)} on {len(targets)} targets of {cal['targets']}, "
          f"seeds 0-{seeds[-1]}, at most {cal['max_evaluations']} evaluations of the optimiser", file=sys.stderr)
    result = fit.calibrate(make_cfg, targets, free, seeds, seed_sets=int(cal["seed_sets"]), base_values=base,
                           max_evaluations=int(cal["max_evaluations"]), log=sys.stderr, jobs=int(snakemake.threads))
    for w in result.warnings:
        print(f"vtdaf: warning: {w}", file=sys.stderr)
    digest = tg.targets_hash(path)
    # the targets named as configured (not as resolved), so that the same config gives the same bytes anywhere
    text = fit.overlay_text(result, cal["targets"], digest, origin="snakemake calibration")
    io.atomic_write(snakemake.output.overlay, lambda tmp: Path(tmp).write_text(text))
    residuals, r_units, estimates, e_units = ws.calibration_tables(result, targets, base, path)
    calibrated = make_cfg(result.estimates)
    extra = {"calibration": ws.calibration_metadata(result, cal, digest, calibrated.config_hash())}
    io.write_table(residuals, snakemake.output.residuals, tables.CALIBRATION_RESIDUALS, config=cfg,
                   extra=extra)
    io.write_csv(residuals, snakemake.output.residuals_csv)
    io.write_table(estimates, snakemake.output.estimates, tables.CALIBRATION_ESTIMATES, config=cfg,
                   extra=extra)
    print(f"vtdaf: chi2 = {result.chi2:.6g} on {result.dof} degrees of freedom; {result.evaluations} evaluations, "
          f"{result.runs} passages, {result.wall_s:.0f} s ({result.converged}); "
          + "; ".join(f"{k} = {v:.6g} +- {result.se_total[k]:.3g}" for k, v in result.estimates.items()), file=sys.stderr)


if __name__ == "__main__":
    main()
