"""The ``vtdaf`` command line: run one scenario, inspect a table, predict a design DAF.

Bad input ends with one line on stderr and exit status 2; nothing is written then.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from vtdaf import tables

EXIT_USAGE = 2

#: The example at the end of each --help text.
EXAMPLES = {
    "vtdaf": "example:\n  vtdaf scenario --speed 400 --lam 0.632 --seed 0\n"
             "  vtdaf predict --speed 350 --lam 0.9 --p 0.95 --coefficients paper",
    "scenario": "example:\n  vtdaf scenario --speed 400 --lam 0.632 --seed 0 --out out/ "
                "--set solver.dt_s=5e-5",
    "inspect": "example:\n  vtdaf inspect results/tables/fits.parquet --rows 3",
    "predict": "examples:\n  vtdaf predict --speed 350 --lam 0.9 --p 0.95 --coefficients paper\n"
               "  vtdaf predict --speed 300 --speed 350 --management mco10=4\n"
               "  vtdaf predict --profile examples/site/example_record.csv --speed 350 --p 0.95",
    "calibrate": "example:\n  vtdaf calibrate examples/calibration/targets.csv --free subgrade.stiffness_N_m2=1e8:3e8 "
                 "--free fastener.stiffness_N_m=2e7:6e7 --seeds 3 --out calibrated.yaml",
    "profile": "examples:\n  vtdaf profile examples/site/example_record.csv\n"
               "  vtdaf profile line.parquet --z-column left_mm --second-z-column right_mm --band 1.5 120 --json\n"
               "  vtdaf profile line.csv --unit m --out line_report/",
}

# Where the workflow writes the tables ``vtdaf predict`` reads, and the folders of ``--out``: vtdaf.tables.


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"vtdaf: error: {message}\n")


def _config(args):
    """The command's config and the file it came from (:func:`vtdaf.config.layered_config`)."""
    from vtdaf.config import layered_config

    return layered_config(args.config, args.configfile, args.set)


def _config_source(cfg, path, args) -> dict:
    """The ``config`` entry of a command's JSON (:func:`vtdaf.config.config_source`)."""
    from vtdaf.config import config_source

    return config_source(cfg, path, args.configfile or (), args.set or ())


def _say_config(cfg, path, args, log=sys.stderr) -> dict:
    """Say on ``log`` which config the command uses (the file, its overlays and overrides, its hash and the
    reading of the paper it is); returns the ``config`` entry of the command's JSON.  Commands say it once
    their input is checked, so that a bad option still gets a one-line message."""
    source = _config_source(cfg, path, args)
    over = "".join(f" + {o}" for o in source["overlays"]) + "".join(f" --set {s}" for s in source["set"])
    print(f"vtdaf: config {path or '(built-in defaults)'}{over} [{source['hash']}]", file=log)
    print(f"vtdaf: reading of the paper: {source['reading']}", file=log)
    return source


def _add_config_options(p) -> None:
    """``--config``, ``--configfile`` and ``--set``: the same in every command that builds the model."""
    p.add_argument("--config", help="YAML config (default: ./config.yaml if present, else built-in defaults)")
    p.add_argument("--configfile", action="append", metavar="OVERLAY",
                   help="YAML overlay put over the config, in order (e.g. overlays/band_2_200m.yaml)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one config value")


def _add_record_options(p, *, positional: bool) -> None:
    """The options that say how a measured record is read (vtdaf.inspection.records.read_record)."""
    if positional:
        p.add_argument("file", help="the record: CSV or Parquet, a position column [m] and a vertical profile column")
    p.add_argument("--x-column", default="position_m", help="position column [m] (default position_m)")
    p.add_argument("--z-column", default="profile_mm", help="vertical-profile column (default profile_mm)")
    p.add_argument("--unit", choices=("mm", "m"), default="mm", help="unit of the profile column(s) (default mm)")
    p.add_argument("--second-z-column", metavar="COLUMN", help="the other rail's profile column, if recorded")
    p.add_argument("--rails", choices=("average", "first", "second"), default="average",
                   help="with two rails: their average, the centre line the one-rail model carries (default), "
                        "or one rail alone (run each in turn for a per-rail answer)")
    p.add_argument("--band", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   help="wavelength band the record carries [m], e.g. 1.5 120; lambda is fitted inside it and the "
                        "spectrum's band (default: the spectrum's band)")
    p.add_argument("--no-filter", action="store_true",
                   help="use the record as read (no detrending, no band-limiting filter)")
    p.add_argument("--recording-filter", default="none", metavar="none|butterworth:N",
                   help="what the recording car's own filter did inside --band: none (flat; default) or a zero-phase "
                        "Butterworth band-pass of order N at the band's edges")
    p.add_argument("--max-gap-m", type=float, default=1.0, help="longest gap bridged [m] (default 1)")
    p.add_argument("--spacing-tolerance", type=float, default=0.01,
                   help="allowed relative deviation of the spacing from its median (default 0.01)")


def _add_level_option(p) -> None:
    p.add_argument("--level", default="octave", metavar="octave|whole|LAMBDA",
                   help="the level of the short waves a record lacks, for lambda at a speed: its shortest "
                        "octave's (default), its whole band's, or a lambda in [0, 1)")


def _check_level(args) -> None:
    """A bad ``--level`` fails before the record is read or a model built."""
    from vtdaf.inspection.effective_lambda import LEVELS, unmeasured_level

    if args.level not in LEVELS:
        try:
            unmeasured_level(args.level, None, None)
        except ValueError as exc:
            raise ValueError(f"--level: {exc}") from None


def _effective(args, spec, cfg, speeds):
    """λ for the DAF of the record at each speed (:func:`vtdaf.inspection.effective_lambda.record_effective_lambdas`)."""
    from vtdaf.inspection.effective_lambda import record_effective_lambdas
    from vtdaf.inspection.lambda_fit import CONFIDENCE

    return record_effective_lambdas(spec, cfg, speeds, level=args.level,
                                    confidence=getattr(args, "confidence", CONFIDENCE))


def _add_completion_options(p) -> None:
    p.add_argument("--complete", action="store_true",
                   help="with --profile: add the short waves the record's band lacks (a random part of the power "
                        "the band-limiting filter took away, at --level; or --short-record)")
    p.add_argument("--short-record", metavar="FILE",
                   help="with --complete: a measured record of the short waves (rail-roughness trolley, 0.01-1.5 m; "
                        "same columns and unit as the record) used instead of the random part")
    p.add_argument("--short-band", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   help="the band the short-wave record measured [m] (default: four of its samples to the "
                        "record's band)")


def _short_waves(args):
    """The completion asked for (:class:`vtdaf.inspection.short_waves.ShortWaves`), or None; bad options fail
    before the record is read or a model built."""
    from vtdaf.inspection.short_waves import ShortWaves

    if not getattr(args, "complete", False):
        if getattr(args, "short_record", None) or getattr(args, "short_band", None):
            raise ValueError("--short-record and --short-band need --complete")
        return None
    if args.profile is None:
        raise ValueError("--complete needs --profile (a generated profile has every wave)")
    _check_level(args)
    return ShortWaves(level=args.level, realisations=1, seed=args.seed, record=args.short_record,
                      record_band_m=tuple(args.short_band) if args.short_band else None,
                      z_column=args.z_column, x_column=args.x_column, unit=args.unit)


def _read_short_record(args, path):
    """The short-wave record of ``--short-record``, read with the record's columns and unit."""
    from vtdaf.inspection.records import read_record

    return read_record(path, x_column=args.x_column, z_column=args.z_column, unit=args.unit,
                       spacing_tolerance=args.spacing_tolerance, max_gap_m=args.max_gap_m)


def _completion_words(c) -> str:
    if c.source != "random":
        return f"the short-wave record {c.source}"
    return f"a random part at lambda {c.level_lam:.4g} ({c.level}), generator seed {c.seed}"


def _record(args, cfg, path, *, fitted: bool):
    """The record of ``path`` read as ``args`` say, made ready for the fit
    (:func:`vtdaf.inspection.line_profile.load_record`).  ``fitted``: λ is fitted over the record's band, which
    needs a record of twice its longest wavelength."""
    from vtdaf.inspection.line_profile import load_record

    return load_record(path, cfg, tuple(args.band) if args.band else None, filtered=not args.no_filter,
                       fitted=fitted, recording_filter=args.recording_filter, x_column=args.x_column,
                       z_column=args.z_column, unit=args.unit, second_z_column=args.second_z_column, rails=args.rails,
                       spacing_tolerance=args.spacing_tolerance, max_gap_m=args.max_gap_m)


def _say_notes(spec, log) -> None:
    rec = spec.record
    how = "band-limited" if spec.filtered else "as read (--no-filter)"
    print(f"vtdaf: record {rec.path}: {rec.length_m:g} m every {rec.dx_m:g} m, {how}; band "
          f"{spec.band_m[0]:g}-{spec.band_m[1]:g} m", file=log)
    for note in rec.notes:
        print(f"vtdaf: note: {note}", file=log)


def _scenario_model(cfg, v_kmh: float, no_cache: bool, log):
    """The model a generated-profile scenario runs on, and its sigma_0 reference (None: computed by the run):
    the prepared model and reference of :mod:`vtdaf.model.model_cache` where the config runs this speed by
    the explicit method (a second of the start saved, the same bits), else the built model."""
    from vtdaf.model import prepared as prep_mod

    if no_cache or prep_mod.run_method(cfg, v_kmh) != "explicit":
        from vtdaf.model.simulate import build_model

        return build_model(cfg), None
    from vtdaf.model.model_cache import cached_model
    from vtdaf.model.scenario import Reference

    entry = cached_model(cfg, log=log)
    ref = None
    if entry.sigma0_bogie_peaks_Pa is not None:
        ref = Reference("quasi_static", entry.sigma0_bogie_peaks_Pa, 0.0, False)
    return entry.prepared, ref


def _cmd_scenario(args) -> int:
    from vtdaf import io
    from vtdaf.model.physical_checks import check_physical
    from vtdaf.config import reading_summary
    from vtdaf.model.scenario import scenario_id
    from vtdaf.model.naming import check_scenario
    from vtdaf.stats.scenario_fit import run_scenario

    if args.profile is None and args.lam is None:
        raise ValueError("give --lam (a generated profile) or --profile FILE (a measured record)")
    if args.profile is not None and args.lam is not None:
        raise ValueError("--lam and --profile exclude each other: a record has its own lambda")
    if args.profile is None and args.from_m is not None:
        raise ValueError("--from-m needs --profile")
    short_waves = _short_waves(args)
    v, lam, seed = check_scenario(args.speed, 0.0 if args.lam is None else args.lam, args.seed)
    cfg, path = _config(args)
    log = sys.stderr
    source = _say_config(cfg, path, args, log)
    for c in check_physical(cfg):
        print(f"vtdaf: {c.level}: {c.key}: {c.message}", file=log)
    spec = None
    if args.profile is not None:
        spec = _record(args, cfg, args.profile, fitted=False)
        _say_notes(spec, log)
    if spec is None:
        model, ref = _scenario_model(cfg, v, args.no_cache, log)
        sid = scenario_id(v, lam, seed)
        print(f"vtdaf: running {sid} ({cfg.solver.run_length_m:g} m at {v:g} km/h, "
              f"dt = {cfg.solver.dt_s:g} s, reference: {cfg.daf.reference})", file=log)
        res = run_scenario(model, v, lam, seed, ref=ref)
        scen = {"v_kmh": v, "lam": lam, "seed": seed}
    else:
        from vtdaf.inspection.record_stretch import record_stretch
        from vtdaf.model.simulate import build_model
        from vtdaf.stats.scenario_fit import run_on_profile

        model = build_model(cfg)
        short = None
        if short_waves is not None and short_waves.record is not None:
            short = _read_short_record(args, short_waves.record)
        stretch = record_stretch(spec, cfg, model.track.length_m, args.from_m, short_waves=short_waves,
                                 short_record=short)
        for w in stretch.warnings:
            print(f"vtdaf: warning: {w}", file=log)
        sid, est, length = stretch.label(v), stretch.estimate, stretch.length_m
        if stretch.completion is not None:
            print(f"vtdaf: completed below {spec.band_m[0]:g} m: {_completion_words(stretch.completion)}", file=log)
        print(f"vtdaf: running {sid}: the record from {stretch.from_m:g} m under the {length:g} m track "
              f"({cfg.solver.run_length_m:g} m at {v:g} km/h, dt = {cfg.solver.dt_s:g} s, reference: "
              f"{cfg.daf.reference}); its lambda around the stretch {est.lam:.4g} [{est.lam_low:.4g}, "
              f"{est.lam_high:.4g}]", file=log)
        res = run_on_profile(model, v, stretch.eta_m, label=sid, lam=est.lam)
        lam, seed = res.lam, res.seed
        scen = stretch.scenario(v)
    summary = res.summary()
    if spec is not None:
        summary.update({"record": spec.record.path, "from_m": scen["from_m"], "lam_ci": scen["lam_ci"]})
        if "completion" in scen:
            summary["completion"] = scen["completion"]
    summary["reading"] = reading_summary(cfg)
    summary["config"] = source
    if args.out:
        out = Path(args.out)
        # the workflow's folders (vtdaf.tables), one file per scenario
        written = [(out / t.folder / f"{sid}.parquet", df, t) for t, df in res.tables(model)]
        if spec is not None:  # the profile the car ran over: the record's part and what completion added
            import pandas as pd

            prof = pd.DataFrame(stretch.profile_columns(cfg.irregularity.dx_m))
            written.append((out / "profiles" / f"{sid}.parquet", prof, tables.SITE_PROFILES))
        for p, df, table in written:
            io.write_table(df, p, table, config=cfg, scenario=scen)
            print(f"vtdaf: wrote {p}", file=log)
    if args.json:
        print(json.dumps(summary, sort_keys=False))
    else:
        width = max(map(len, summary))
        for k, val in summary.items():
            print(f"{k:<{width}}  {val:.6g}" if isinstance(val, float) else f"{k:<{width}}  {val}")
    return 0


def _cmd_profile(args) -> int:
    from vtdaf import io
    from vtdaf.inspection.line_profile import WINDOW_M, profile_report, report_tables

    _check_level(args)
    cfg, path = _config(args)
    log = sys.stderr
    source = _config_source(cfg, path, args)
    spec = _record(args, cfg, args.file, fitted=True)
    _say_notes(spec, log)
    report = profile_report(spec, cfg, window_m=WINDOW_M if args.window_m is None else args.window_m,
                            step_m=args.step_m, confidence=args.confidence)
    for w in report.warnings:
        print(f"vtdaf: warning: {w}", file=log)
    effective = _effective(args, spec, cfg, args.speed) if args.speed else []
    widened = _widened(spec, report)
    as_json = {**report.as_json(), "lam_ci_widened": list(widened[:2]), "lam_ci_method": widened[3],
               "effective": [e.as_dict() for e in effective], "config": source}
    text = json.dumps(as_json, allow_nan=False) if args.json else None  # before any file is written
    _say_config(cfg, path, args, log)
    if args.out:
        out = Path(args.out)
        stem = Path(spec.record.path).stem
        meta = {"record": spec.record.path, "band_m": list(spec.band_m), "filtered": spec.filtered,
                "lam": report.whole.lam, "lam_ci": [report.whole.lam_low, report.whole.lam_high],
                "shape_p_value": report.shape.p_value, "notes": report.notes}
        for name, (cols, _) in report_tables(report).items():
            p = io.write_columns(cols, out / f"{stem}_{name}.parquet", tables.of_kind(f"record_{name}"),
                                 config=cfg, extra={"record": meta})
            print(f"vtdaf: wrote {p}", file=log)
        from vtdaf.figures.record import fig_record_profile

        print(f"vtdaf: wrote {fig_record_profile(report, out / f'{stem}_profile.png')}", file=log)
    if text is not None:
        print(text)
        return 0
    _print_profile(report, cfg, widened, effective)
    return 0


def _widened(spec, report):
    """The whole band's interval widened for the shape's misfit (the report's periodogram's taper inflation)."""
    from vtdaf.inspection.effective_lambda import widened_whole_band
    from vtdaf.inspection.lambda_fit import TAPER, tukey_inflation

    return widened_whole_band(tukey_inflation(spec.z_m.size, TAPER), report.whole, report.bands, report.shape)


def _print_profile(report, cfg, widened, effective) -> None:
    from vtdaf.inspection.lambda_fit import MIN_BAND_ORDINATES

    w, sh = report.whole, report.shape
    pct = f"{100 * w.confidence:g} %"
    print(f"# record {report.path}: {report.length_m:g} m every {report.dx_m:g} m, "
          f"{'band-limited' if report.filtered else 'as read'}, band {w.wavelength_min_m:g}-{w.wavelength_max_m:g} m")
    print(f"lambda  {w.lam:.4f}  ({pct} interval {w.lam_low:.4f} - {w.lam_high:.4f}; {w.n_ordinates} ordinates)")
    if widened[3] != "exact chi-square":
        print(f"        widened for the shape's misfit: {widened[0]:.4f} - {widened[1]:.4f} ({widened[3]})")
    for e in effective:
        print(f"lambda for the DAF at {e.v_kmh:g} km/h  {e.lam:.4f}  ({pct} interval {e.lam_low:.4f} - "
              f"{e.lam_high:.4f}, {e.method}); the record carries {100 * e.weight_measured:.0f} % of the dynamic "
              f"stress variance, {100 * e.weight_unmeasured_short:.0f} % lies in short waves it lacks (taken at "
              f"lambda {e.level_lam:.4f}, {e.level}), {100 * e.weight_unmeasured_long:.1f} % in long ones")
    if sh.dof == 0:
        print(f"shape   not tested: fewer than two octave bands with {MIN_BAND_ORDINATES} ordinates or more")
    else:
        print(f"shape   {'consistent with' if sh.p_value >= 0.05 else 'NOT the shape of'} the config's mean "
              f"spectrum ({cfg.irregularity.spectrum}): likelihood-ratio chi2 = {sh.statistic:.3g} on {sh.dof} dof, "
              f"p = {sh.p_value:.3g}")
    print(f"\n{'octave band [m]':>16}  {'lambda':>7}  {pct + ' interval':>17}  {'ordinates':>9}")
    for b in report.bands:
        print(f"{b.wavelength_min_m:>7.4g} - {b.wavelength_max_m:<6.4g}  {b.lam:>7.4f}  {b.lam_low:>7.4f} - "
              f"{b.lam_high:<7.4f}  {b.n_ordinates:>9d}")
    win = report.windows
    print(f"\nlambda along the line ({win['end_m'][0] - win['start_m'][0]:g} m windows, {win['lam'].size} of them): "
          f"min {win['lam'].min():.4f}, median {np.median(win['lam']):.4f}, max {win['lam'].max():.4f} "
          f"(window at {win['centre_m'][np.argmax(win['lam'])]:g} m)")
    print(f"\n{'Table 7 row':<46} {'value':>7} {'worst':>7}  stretches meeting")
    for row in report.classes:
        label = f"{row['measure']} {row['level']}"
        print(f"{label:<46} {row['value_mm']:>5g}mm {row['worst_mm']:>5.2f}mm  {row['stretches_meeting']}/"
              f"{row['stretches']}{'  (all)' if row['meets'] else ''}")


def _cmd_inspect(args) -> int:
    from vtdaf.io import describe_table

    for p in args.files:
        if not Path(p).exists():
            raise ValueError(f"no such file: {p}")
        print(describe_table(p, args.rows))
    return 0


def _parse_management(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` of ``--management`` (VALUE in mm)."""
    name, sep, value = text.partition("=")
    if not sep:
        raise ValueError(f"--management expects MEASURE=VALUE_MM (e.g. mco10=4), got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise ValueError(f"--management {name}: value must be a number in mm, got {value!r}") from None


def _cmd_predict(args) -> int:
    from vtdaf.model.critical_speed import track_critical_speed
    from vtdaf.config import reading_summary
    from vtdaf.inspection.design import (
        check_lam,
        check_lam_range,
        check_p,
        check_speeds,
        design_daf,
        load_coefficients,
    )

    # Check the cheap things first, so that a bad option fails before any file is read.
    speeds = check_speeds(args.speed)
    p = check_p(args.p)
    lam_range = check_lam_range(*args.lam_range) if args.lam_range else None
    lam = check_lam(args.lam) if args.lam is not None else None
    coef = load_coefficients(args.coefficients, tables.PREDICTOR_COEFFICIENTS.under(args.results))
    cfg, path = _config(args)
    source = _config_source(cfg, path, args)
    if args.profile is not None:
        return _predict_profile(args, speeds, p, coef, cfg, path, source)
    management = None
    if args.management:
        from vtdaf.inspection.management import lambda_of_management_value

        name, value = _parse_management(args.management)
        management = lambda_of_management_value(name, value, cfg, tables.TABLE7_MANAGEMENT.under(args.results))
        lam = management.lam
    critical = track_critical_speed(cfg)
    answer = design_daf(speeds, p, coef, lam=lam, lam_range=lam_range, critical=critical)
    _say_config(cfg, path, args)
    for w in answer.warnings:
        print(f"vtdaf: warning: {w}", file=sys.stderr)
    for rec in answer.records:
        rec["reading"] = reading_summary(cfg)
        rec["config"] = source
        if management is not None:
            rec["management"] = management.as_dict()
    if args.json:
        for rec in answer.records:
            print(json.dumps(rec))
        return 0
    print(f"# coefficients: {coef.source}")
    print(f"# reading of the paper (config): {reading_summary(cfg)}")
    print(f"# track critical speed: {critical.kmh:.0f} km/h ({critical.governing} level; rail on pads "
          f"{critical.rail_kmh:.0f} km/h, track on subgrade {critical.track_kmh:.0f} km/h; config "
          f"{path or '(built-in defaults)'})")
    if management is not None:
        print(f"# {management.describe()}")
    quality = "lam" if lam_range is None else "lam_range"
    print(f"{'speed_kmh':>9}  {quality:>10}  {'p':>5}  {'phi':>6}")
    for rec in answer.records:
        q = f"{rec['lam']:.6g}" if lam_range is None else f"[{lam_range[0]:g}, {lam_range[1]:g})"
        print(f"{rec['speed']:>9g}  {q:>10}  {rec['p']:>5g}  {rec['phi']:>6.3f}")
    return 0


def _predict_profile(args, speeds, p, coef, cfg, path, source) -> int:
    """``vtdaf predict --profile``: φ at the record's λ and at both ends of its interval, per speed: λ for the
    DAF at that speed (default) or the whole band's, the other printed beside it."""
    from vtdaf.inspection.design import design_on_record
    from vtdaf.model.critical_speed import track_critical_speed
    from vtdaf.config import reading_summary

    _check_level(args)
    spec = _record(args, cfg, args.profile, fitted=True)
    _say_notes(spec, sys.stderr)
    effective = _effective(args, spec, cfg, speeds) if args.lambda_reading == "effective" else []
    critical = track_critical_speed(cfg)
    line = design_on_record(spec, speeds, p, coef, effective=effective, critical=critical)
    est, (whole_lo, whole_hi, whole_method), records, warnings = line.whole, line.widened, line.records, line.warnings
    for rec in records:
        rec.update(reading=reading_summary(cfg), config=source)
    _say_config(cfg, path, args)
    for w in warnings:
        print(f"vtdaf: warning: {w}", file=sys.stderr)
    for rec in records:
        rec["warnings"] = warnings
    if args.json:
        for rec in records:
            print(json.dumps(rec))
        return 0
    print(f"# coefficients: {coef.source}")
    print(f"# record {spec.record.path}: whole-band lambda {est.lam:.4f}, {100 * est.confidence:g} % interval "
          f"{whole_lo:.4f} - {whole_hi:.4f} ({whole_method}; band {spec.band_m[0]:g}-{spec.band_m[1]:g} m)")
    if effective:
        print("# lambda at each speed: the record's scales weighted as the dynamic stress weighs the wavelengths; "
              "the short waves the record lacks taken at its shortest octave's level unless --level says otherwise")
    print(f"# track critical speed: {critical.kmh:.0f} km/h (config {path or '(built-in defaults)'})")
    print(f"{'speed_kmh':>9}  {'lam':>7}  {'p':>5}  {'phi':>6}  {'phi at the interval ends':>24}  {'phi, whole band':>15}")
    for rec in records:
        lo, hi = rec["phi_ci"]
        print(f"{rec['speed']:>9g}  {rec['lam']:>7.4f}  {rec['p']:>5g}  {rec['phi']:>6.3f}  {lo:>11.3f} - "
              f"{hi:<10.3f}  {rec['phi_whole']:>15.3f}")
    return 0


def calibration_config(args):
    """``make_cfg(values)`` for a calibration (:func:`vtdaf.config.config_maker`), the config itself and
    its path."""
    from vtdaf.config import config_maker

    cfg, path = _config(args)
    return config_maker(path, args.configfile, args.set), cfg, path


def _cmd_calibrate(args) -> int:
    from vtdaf import io
    from vtdaf.calibration.fit import calibrate, config_values, overlay_text, parse_free
    from vtdaf.calibration.parallel import check_jobs
    from vtdaf.calibration.predictions import daf_stretch_m
    from vtdaf.calibration.targets import read_targets, targets_hash
    from vtdaf.model.simulate import build_model

    if args.seeds < 1:
        raise ValueError(f"--seeds must be >= 1, got {args.seeds}")
    if args.seed_sets < 0:
        raise ValueError(f"--seed-sets must be >= 0, got {args.seed_sets}")
    check_jobs(args.jobs, "--jobs")
    make_cfg, cfg, path = calibration_config(args)
    log = sys.stderr
    source = _say_config(cfg, path, args, log)
    free = [parse_free(text, make_cfg) for text in args.free or []]
    if not free:
        raise ValueError("nothing to calibrate: give at least one --free SECTION.KEY=LOW:HIGH")
    targets = read_targets(args.targets, daf_stretch_m(build_model(cfg)))
    base = config_values(cfg, [f.key for f in free])
    print(f"vtdaf: calibrating {', '.join(f.key for f in free)} on {len(targets)} targets of {args.targets}, "
          f"seeds 0-{args.seeds - 1}", file=log)
    result = calibrate(make_cfg, targets, free, range(args.seeds), seed_sets=args.seed_sets, base_values=base,
                       max_evaluations=args.max_evaluations, log=log, jobs=args.jobs)
    for w in result.warnings:
        print(f"vtdaf: warning: {w}", file=log)
    digest = targets_hash(args.targets)
    if args.out:
        text = overlay_text(result, str(args.targets), digest)
        io.atomic_write(args.out, lambda tmp: Path(tmp).write_text(text))
        print(f"vtdaf: wrote {args.out} (put it over the config with --configfile {args.out})", file=log)
    if args.json:
        print(json.dumps({**result.as_json(), "targets": str(args.targets), "targets_hash": digest, "config": source},
                         allow_nan=False))
        return 0
    print(f"# {len(targets)} targets ({args.targets}, sha256 {digest}), seeds {result.seeds}; "
          f"{result.evaluations} evaluations, {result.runs} passages, {result.wall_s:.0f} s ({result.converged})")
    print(f"# chi2 = {result.chi2:.4g} on {result.dof} degrees of freedom")
    print(f"{'key':<32} {'estimate':>12} {'se':>10} {'se seeds':>10} {'se total':>10}  bounds")
    for f in result.free:
        k = f.key
        print(f"{k:<32} {result.estimates[k]:>12.6g} {result.se[k]:>10.3g} {result.se_seeds[k]:>10.3g} "
              f"{result.se_total[k]:>10.3g}  {f.low:g}-{f.high:g}")
    if len(result.free) > 1:
        print("correlations: " + "; ".join(f"{a} ~ {b}: {result.correlation[a][b]:+.3f}"
                                           for i, a in enumerate(result.correlation)
                                           for b in list(result.correlation)[i + 1:]))
    print(f"\n{'row':>4}  {'target':<52} {'value':>10} {'sd':>8} {'model':>10} {'before':>10} {'resid/sd':>8}")
    for r in result.residuals:
        print(f"{r['row']:>4}  {r['target']:<52} {r['value']:>10.4g} {r['sd']:>8.3g} {r['model']:>10.4g} "
              f"{r['model_uncalibrated']:>10.4g} {r['residual_sd']:>+8.2f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from vtdaf import __version__

    raw = argparse.RawDescriptionHelpFormatter
    p = _Parser(prog="vtdaf", description="Dynamic amplification factors of slab-track foundation stress.",
                epilog=EXAMPLES["vtdaf"], formatter_class=raw)
    p.add_argument("--version", action="version", version=f"vtdaf {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("scenario", help="run one scenario (speed, lambda, seed) and print its DAF summary",
                       description="Run one scenario (speed, lambda, seed) of the configured model and print its "
                                   "DAF summary.", epilog=EXAMPLES["scenario"], formatter_class=raw)
    s.add_argument("--speed", type=float, required=True, help="train speed [km/h]")
    s.add_argument("--lam", type=float, help="track-spectrum cumulative probability, in [0, 1) (a generated profile)")
    s.add_argument("--seed", type=int, default=0,
                   help="irregularity realisation (default 0); with --profile --complete, the added part's seed")
    s.add_argument("--profile", metavar="FILE", help="run over a measured record instead of a generated profile")
    s.add_argument("--from-m", type=float, help="with --profile: the record position [m] where the model's track "
                                                "starts (default: the record's start)")
    _add_config_options(s)
    s.add_argument("--out", help="directory for the Parquet artifacts (runs/, daf/, histories/)")
    s.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    s.add_argument("--no-cache", action="store_true",
                   help="build the model afresh instead of reading its prepared parts and sigma_0 reference from "
                        "the cache ($VTDAF_CACHE_DIR, default ~/.cache/vtdaf; a generated profile only)")
    _add_record_options(s, positional=False)
    _add_completion_options(s)
    _add_level_option(s)
    s.set_defaults(func=_cmd_scenario)
    r = sub.add_parser("profile", help="what a measured track record says: its lambda, spectrum and Table 7 measures",
                       description="Read a measured vertical-profile record and report its PSD against the Eq. 7 "
                                   "family, its lambda (maximum likelihood, with a confidence interval; whole band, "
                                   "octave bands, sliding windows), a test of its spectrum's shape, and the Table 7 "
                                   "measures per km with the management classes the line meets.",
                       epilog=EXAMPLES["profile"], formatter_class=raw)
    _add_record_options(r, positional=True)
    r.add_argument("--window-m", type=float, help="length of the sliding windows of lambda [m] (default 1000)")
    r.add_argument("--step-m", type=float, help="step of the sliding windows [m] (default: the window)")
    r.add_argument("--confidence", type=float, default=0.95, help="confidence level of the intervals (default 0.95)")
    r.add_argument("--speed", type=float, action="append",
                   help="also give lambda for the DAF at this speed [km/h] (the record's scales weighted as the "
                        "dynamic stress weighs the wavelengths; builds the config's model, about 23 s on the "
                        "paper's track); repeat for several speeds")
    _add_level_option(r)
    _add_config_options(r)
    r.add_argument("--out", help="directory for the Parquet tables and the figure")
    r.add_argument("--json", action="store_true", help="print the report as one JSON object")
    r.set_defaults(func=_cmd_profile)
    c = sub.add_parser("calibrate", help="fit config keys to a site's measured statistics, with standard errors",
                       description="Weighted least squares of measured statistics (a targets CSV: speed_kmh, lam "
                                   "or profile, quantity, position_m, value, sd) over free config keys within "
                                   "their bounds, on fixed seeds (common random numbers); prints each estimate "
                                   "with its standard errors, their correlations and every target's residual, "
                                   "and writes the fitted values as a config overlay with --out.",
                       epilog=EXAMPLES["calibrate"], formatter_class=raw)
    c.add_argument("targets", help="CSV of measured statistics, one row each (vtdaf.calibration.targets)")
    c.add_argument("--free", action="append", metavar="SECTION.KEY=LOW:HIGH",
                   help="a config key to fit within its bounds; repeat for each key")
    c.add_argument("--seeds", type=int, default=3, help="passages (irregularity seeds 0 ... N-1) per target (default 3)")
    c.add_argument("--seed-sets", type=int, default=0,
                   help="further disjoint seed sets run at the estimate to show the seeds' share (default 0)")
    c.add_argument("--max-evaluations", type=int, default=60,
                   help="most steps of the optimiser (default 60); each finite-difference Jacobian adds one model "
                        "evaluation per free key on top")
    c.add_argument("-j", "--jobs", type=int, default=1, metavar="N",
                   help="worker processes for the passages and the Jacobian's points (default 1: one after "
                        "another); the results are the same bit for bit")
    _add_config_options(c)
    c.add_argument("--out", help="write the fitted values as a config overlay (YAML) to this file")
    c.add_argument("--json", action="store_true", help="print the result as one JSON object")
    c.set_defaults(func=_cmd_calibrate)
    i = sub.add_parser("inspect", help="print a table's metadata, units and first rows",
                       description="Print a vtdaf table's metadata (how it was made: version, config values, "
                                   "scenario), its column units and its first rows.",
                       epilog=EXAMPLES["inspect"], formatter_class=raw)
    i.add_argument("files", nargs="+", help="Parquet tables written by vtdaf")
    i.add_argument("--rows", type=int, default=5, help="rows to print (default 5)")
    i.set_defaults(func=_cmd_inspect)
    d = sub.add_parser("predict", help="design DAF for a speed and a track quality (paper Eqs. 25-27)",
                       description="Design DAF phi for a speed and a track quality: a point lambda (Eq. 25), an "
                                   "interval of lambda (Eq. 27) or a management value of Table 7.",
                       epilog=EXAMPLES["predict"], formatter_class=raw)
    d.add_argument("--speed", type=float, action="append", required=True,
                   help="train speed [km/h]; repeat for a table over several speeds")
    q = d.add_mutually_exclusive_group(required=True)
    q.add_argument("--lam", type=float, help="track-spectrum cumulative probability, in [0, 1) (Eq. 25)")
    q.add_argument("--lam-range", type=float, nargs=2, metavar=("A", "B"),
                   help="interval [A, B) of lambda, 0 <= A < B <= 1: the conditional DAF of Eq. 27 "
                        "(0 1: the total probability of Eq. 26)")
    q.add_argument("--management", metavar="MEASURE=MM",
                   help="a management value of Table 7 converted to lambda first, e.g. mco10=4 "
                        "(measures: mco10, mcr5_30, mcr150_300, bp1.5_42, bp1.5_120)")
    q.add_argument("--profile", metavar="FILE",
                   help="a measured record: its lambda (with its confidence interval) from the record first")
    d.add_argument("--p", type=float, default=0.95,
                   help="non-exceedance probability of the DAF, in (0, 1) (default 0.95)")
    d.add_argument("--coefficients", default=None, metavar="paper|FILE",
                   help="'paper' for the paper's printed coefficients, or a coefficients file (.parquet of the "
                        "workflow, or .json); default: the workflow's fit, " + tables.PREDICTOR_COEFFICIENTS.under())
    d.add_argument("--results", default="results", help="the workflow's results directory (default: results)")
    d.add_argument("--lambda-reading", choices=("effective", "whole"), default="effective",
                   help="with --profile: the record's lambda for the DAF at each speed (effective, the default) "
                        "or over its whole band")
    _add_level_option(d)
    _add_config_options(d)
    d.add_argument("--json", action="store_true", help="one JSON object per speed and line")
    _add_record_options(d, positional=False)
    d.set_defaults(func=_cmd_predict)
    return p


def main(argv: list[str] | None = None) -> int:
    from vtdaf.process_exit import freeze_objects_at_exit

    freeze_objects_at_exit()  # the interpreter's teardown would take 0.5 s after a run (vtdaf.process_exit)
    args = build_parser().parse_args(argv)
    from vtdaf.model.params import ConfigError
    from vtdaf.model.prepared import SimulationError

    try:
        return args.func(args)
    except (ConfigError, SimulationError, ValueError, OSError) as exc:
        print(f"vtdaf: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
