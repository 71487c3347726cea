"""The ``vtdaf`` command line: run one scenario, inspect a table, predict a design DAF.

Bad input ends with one line on stderr and exit status 2; nothing is written then.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

EXIT_USAGE = 2

#: The example at the end of each --help text.
EXAMPLES = {
    "vtdaf": "example:\n  vtdaf scenario --speed 400 --lam 0.632 --seed 0\n"
             "  vtdaf predict --speed 350 --lam 0.9 --p 0.95 --coefficients paper",
    "scenario": "example:\n  vtdaf scenario --speed 400 --lam 0.632 --seed 0 --out out/ "
                "--set solver.dt_s=5e-5",
    "inspect": "example:\n  vtdaf inspect results/tables/fits.parquet --rows 3",
    "predict": "examples:\n  vtdaf predict --speed 350 --lam 0.9 --p 0.95 --coefficients paper\n"
               "  vtdaf predict --speed 300 --speed 350 --management mco10=4",
}

# Where the workflow (Snakefile) writes the tables ``vtdaf predict`` reads, within its results directory.
# The library takes paths; the layout of results/ is known here and in the workflow rules only.
FITTED_COEFFICIENTS = "tables/predictor_coefficients.parquet"
TABLE7_TABLE = "tables/table7_management.parquet"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"vtdaf: error: {message}\n")


def _parse_set(items: list[str]) -> dict:
    """``--set section.key=value`` pairs as a nested dict (values parsed as YAML scalars)."""
    out: dict = {}
    for item in items or []:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise ValueError(f"--set expects section.key=value, got {item!r}")
        key, value = item.split("=", 1)
        sec, name = key.split(".", 1)
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):  # YAML 1.1 reads 5e-4 (no dot) as a string
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out.setdefault(sec, {})[name] = parsed
    return out


def _config(args):
    from vtdaf.model.params import load_config

    path = args.config
    if path is None and Path("config.yaml").exists():
        path = "config.yaml"
    cfg = load_config(path, overrides=_parse_set(args.set), overlays=args.configfile or ())
    return cfg, path


def _say_config(cfg, path, args, log) -> None:
    """The config, its overlays and the reading of the paper it is (vtdaf.model.params.reading_summary)."""
    from vtdaf.model.params import reading_summary

    over = "".join(f" + {o}" for o in (args.configfile or ()))
    print(f"vtdaf: config {path or '(built-in defaults)'}{over} [{cfg.config_hash()}]", file=log)
    print(f"vtdaf: reading of the paper: {reading_summary(cfg)}", file=log)


def _cmd_scenario(args) -> int:
    from vtdaf import io
    from vtdaf.model.params import check_physical, reading_summary
    from vtdaf.model.scenario import (
        DAF_UNITS,
        PEAKS_UNITS,
        check_scenario,
        history_table,
        peaks_table,
        scenario_id,
    )
    from vtdaf.model.simulate import build_model
    from vtdaf.stats.scenario_fit import run_scenario

    v, lam, seed = check_scenario(args.speed, args.lam, args.seed)
    cfg, path = _config(args)
    log = sys.stderr
    _say_config(cfg, path, args, log)
    for c in check_physical(cfg):
        print(f"vtdaf: {c.level}: {c.key}: {c.message}", file=log)
    model = build_model(cfg)
    print(f"vtdaf: running {scenario_id(v, lam, seed)} ({cfg.solver.run_length_m:g} m at {v:g} km/h, "
          f"dt = {cfg.solver.dt_s:g} s, reference: {cfg.daf.reference})", file=log)
    res = run_scenario(model, v, lam, seed)
    summary = res.summary()
    summary["reading"] = reading_summary(cfg)
    if args.out:
        sid = scenario_id(v, lam, seed)
        out = Path(args.out)
        scen = {"v_kmh": v, "lam": lam, "seed": seed}
        hist, hist_units = history_table(res.run, v, lam, seed)
        tables = [
            (out / "runs" / f"{sid}.parquet", peaks_table(model, res.run, v, lam, seed), "peaks", PEAKS_UNITS),
            (out / "daf" / f"{sid}.parquet", res.daf, "daf", DAF_UNITS),
            (out / "histories" / f"{sid}.parquet", hist, "history", hist_units),
        ]
        for p, df, kind, units in tables:
            io.write_table(df, p, kind=kind, units=units, config=cfg, scenario=scen)
            print(f"vtdaf: wrote {p}", file=log)
    if args.json:
        print(json.dumps(summary, sort_keys=False))
    else:
        width = max(map(len, summary))
        for k, val in summary.items():
            print(f"{k:<{width}}  {val:.6g}" if isinstance(val, float) else f"{k:<{width}}  {val}")
    return 0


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
    from vtdaf.model.params import reading_summary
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
    coef = load_coefficients(args.coefficients, Path(args.results) / FITTED_COEFFICIENTS)
    cfg, path = _config(args)
    management = None
    if args.management:
        from vtdaf.inspection.management import lambda_of_management_value

        name, value = _parse_management(args.management)
        management = lambda_of_management_value(name, value, cfg, Path(args.results) / TABLE7_TABLE)
        lam = management.lam
    critical = track_critical_speed(cfg)
    answer = design_daf(speeds, p, coef, lam=lam, lam_range=lam_range, critical=critical)
    for w in answer.warnings:
        print(f"vtdaf: warning: {w}", file=sys.stderr)
    for rec in answer.records:
        rec["reading"] = reading_summary(cfg)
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
    s.add_argument("--lam", type=float, required=True, help="track-spectrum cumulative probability, in [0, 1)")
    s.add_argument("--seed", type=int, default=0, help="irregularity realisation (default 0)")
    s.add_argument("--config", help="YAML config (default: ./config.yaml if present, else built-in defaults)")
    s.add_argument("--configfile", action="append", metavar="OVERLAY",
                   help="YAML overlay put over the config, in order (e.g. overlays/band_2_200m.yaml)")
    s.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one config value")
    s.add_argument("--out", help="directory for the Parquet artifacts (runs/, daf/, histories/)")
    s.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    s.set_defaults(func=_cmd_scenario)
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
    d.add_argument("--p", type=float, default=0.95,
                   help="non-exceedance probability of the DAF, in (0, 1) (default 0.95)")
    d.add_argument("--coefficients", default=None, metavar="paper|FILE",
                   help="'paper' for the paper's printed coefficients, or a coefficients file (.parquet of the "
                        "workflow, or .json); default: the workflow's fit, results/tables/predictor_coefficients.parquet")
    d.add_argument("--results", default="results", help="the workflow's results directory (default: results)")
    d.add_argument("--config", help="YAML config for the track (default: ./config.yaml if present, else built-in)")
    d.add_argument("--configfile", action="append", metavar="OVERLAY",
                   help="YAML overlay put over the config, in order (e.g. overlays/band_2_200m.yaml)")
    d.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one config value")
    d.add_argument("--json", action="store_true", help="one JSON object per speed and line")
    d.set_defaults(func=_cmd_predict)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from vtdaf.model.params import ConfigError
    from vtdaf.model.simulate import SimulationError

    try:
        return args.func(args)
    except (ConfigError, SimulationError, ValueError, OSError) as exc:
        print(f"vtdaf: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
