"""The vtdaf command line: one scenario end to end, its JSON, and one-line errors with exit status 2."""

import json
import math
import subprocess
import sys

import pandas as pd
import pytest

from vtdaf.io import read_metadata, read_units

# A short track (9 slabs, 51 m) keeps the end-to-end run to a couple of seconds.
SHORT = ["--set", "track.n_slabs=9", "--set", "solver.run_length_m=30", "--set", "solver.start_offset_m=20"]


def vtdaf(*args, cwd):
    return subprocess.run([sys.executable, "-m", "vtdaf.cli", *args], capture_output=True, text=True, cwd=cwd)


def test_scenario_json_and_artifacts(tmp_path):
    r = vtdaf("scenario", "--speed", "300", "--lam", "0.632", "--seed", "1", "--json", "--out", "out", *SHORT,
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    last = r.stdout.strip().splitlines()[-1]
    s = json.loads(last)
    for key in ("n", "mean", "sd", "skew", "mu", "beta", "wheel_force_max_kN", "rail_disp_max_mm", "stress_max_kPa",
                "base_disp_max_mm", "base_vel_max_mm_s", "base_acc_max_m_s2", "steps", "wall_s"):
        assert key in s and isinstance(s[key], (int, float)) and math.isfinite(s[key])
    # 30 m at 300 km/h with dt = 1e-4 s: 0.36 s, 3600 steps.
    assert s["steps"] == 3600
    # Run of 30 m with a 20 m car: the DAF stretch is the 10 m the whole car passes, 15 or 16 fasteners.
    assert s["n"] in (30, 32)
    daf = pd.read_parquet(tmp_path / "out" / "daf" / "v300_lam0.632_s1.parquet")
    assert len(daf) == s["n"]
    assert daf["daf"].mean() == pytest.approx(s["mean"], rel=1e-12)
    meta = read_metadata(tmp_path / "out" / "daf" / "v300_lam0.632_s1.parquet")
    assert meta["kind"] == "daf" and meta["scenario"] == {"v_kmh": 300.0, "lam": 0.632, "seed": 1}
    assert read_units(tmp_path / "out" / "runs" / "v300_lam0.632_s1.parquet")["peak_front_Pa"] == "Pa"
    ins = vtdaf("inspect", "out/daf/v300_lam0.632_s1.parquet", cwd=tmp_path)
    assert ins.returncode == 0 and "sigma_0_Pa" in ins.stdout and "[Pa]" in ins.stdout
    # the table carries the resolved config's values (the --set ones included), and inspect shows them
    assert meta["config"]["track"]["n_slabs"] == 9 and meta["config"]["solver"]["run_length_m"] == 30.0
    assert "config (the model values the table was made with):" in ins.stdout
    assert "layer_values=\"per_rail\", n_slabs=9," in ins.stdout


@pytest.mark.parametrize("args, fragment", [
    (["--speed", "-5", "--lam", "0.5"], "speed must be > 0 km/h"),
    (["--speed", "400", "--lam", "1.0"], "lam must be in [0, 1)"),
    (["--speed", "400", "--lam", "-0.1"], "lam must be in [0, 1)"),
    (["--speed", "fast", "--lam", "0.5"], "invalid float value: 'fast'"),
    (["--speed", "400", "--lam", "0.5", "--set", "rail.stiffness=3"], "unknown config key rail.stiffness"),
    (["--speed", "400", "--lam", "0.5", "--set", "fastener.stiffness_N_m=-3e7"], "fastener.stiffness_N_m"),
    (["--speed", "400", "--lam", "0.5", "--set", "solver.dt_s=5e-4", *SHORT], "unstable; the limit is"),
    (["--speed", "400", "--lam", "0.5", "--configfile", "nope.yaml"], "config file not found: nope.yaml"),
    (["--speed", "400", "--lam", "0.5", "--configfile", "bad.yaml"], "bad.yaml: unknown config key irregularity.band"),
    (["--speed", "400", "--lam", "0.5", "--set", "irregularity.generation_length_m=50"],
     "irregularity.generation_length_m = 50 m; allowed: 0 (the track length) or from the track length"),
])
def test_bad_input_one_line_exit_2_no_files(tmp_path, args, fragment):
    (tmp_path / "bad.yaml").write_text("irregularity:\n  band: open\n")
    r = vtdaf("scenario", *args, "--out", "out", cwd=tmp_path)
    assert r.returncode == 2
    errors = [line for line in r.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and fragment in errors[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_overlays_stack_in_order_and_the_reading_is_named(tmp_path):
    """--configfile overlays go over the config in order (the last wins), and the run says which reading of
    the paper it is: the default's open band, or the overlay's 2 m band, which changes the profile and so
    the DAF."""
    from pathlib import Path

    band = Path(__file__).resolve().parents[1] / "overlays" / "band_2_200m.yaml"
    (tmp_path / "open.yaml").write_text("irregularity:\n  wavelength_min_m: 0.0\n")
    runs = {}
    for name, extra in (("default", []), ("band", ["--configfile", str(band)]),
                        ("band_then_open", ["--configfile", str(band), "--configfile", "open.yaml"])):
        r = vtdaf("scenario", "--speed", "300", "--lam", "0.99", "--json", *SHORT, *extra, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        runs[name] = json.loads(r.stdout.strip().splitlines()[-1])
        assert f"reading of the paper: {runs[name]['reading']}" in r.stderr
    assert runs["default"]["reading"] == "band 0.1-200 m (Table 3 open); default reading"
    assert runs["band"]["reading"] == "band 2-200 m; irregularity.wavelength_min_m=2.0 (default 0.0)"
    assert runs["band_then_open"]["reading"] == runs["default"]["reading"]
    assert runs["band_then_open"]["mu"] == runs["default"]["mu"] != runs["band"]["mu"]
    p = vtdaf("predict", "--speed", "300", "--lam", "0.9", "--coefficients", "paper", "--json",
              "--configfile", str(band), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout.splitlines()[0])["reading"] == runs["band"]["reading"]


def test_version_in_one_place(tmp_path):
    """`vtdaf --version` and `python -m vtdaf --version` print vtdaf.__version__, which is also the installed
    distribution's version (pyproject.toml reads it from there)."""
    from importlib.metadata import version

    from vtdaf import __version__

    r = subprocess.run([sys.executable, "-m", "vtdaf", "--version"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == f"vtdaf {__version__}"
    assert vtdaf("--version", cwd=tmp_path).stdout.strip() == f"vtdaf {__version__}"
    assert version("vtdaf") == __version__


def test_every_help_text_ends_with_an_example_that_runs(capsys):
    import shlex

    from vtdaf.cli import EXAMPLES, build_parser, main

    p = build_parser()
    helps = {"vtdaf": p.format_help()}
    sub = next(a for a in p._actions if isinstance(a, __import__("argparse")._SubParsersAction))
    helps.update({name: sp.format_help() for name, sp in sub.choices.items()})
    assert set(helps) == {"vtdaf", "scenario", "inspect", "predict", "profile", "calibrate"}
    for name, text in helps.items():
        assert "example" in text and EXAMPLES[name].splitlines()[1].strip() in text, name
    # the predict examples answer (the paper's coefficients need no run); φ(350, 0.9, 0.95) from Eq. 25
    line = EXAMPLES["predict"].splitlines()[1].split("vtdaf ", 1)[1]
    assert main(shlex.split(line)) == 0
    out = capsys.readouterr().out
    from vtdaf.stats.predictor_distributions import phi
    assert f"{float(phi(350.0, 0.9, 0.95)):.3f}" in out
