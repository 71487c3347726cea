"""The Snakemake workflow: lint, the full grid's dry run, config validation, and one small real run through
every stage (figures, report, paper comparison) that is repeated with -j1 for byte-identical Parquet."""

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from vtdaf import config as vc
from vtdaf.io import read_metadata, read_units
from vtdaf.model.params import SPEC
from vtdaf.model import naming

from workflow_helpers import SMALL, SNAKEMAKE, snakemake, time_limit

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [pytest.mark.skipif(not Path(SNAKEMAKE).exists(), reason="snakemake is not installed beside python"),
              pytest.mark.workflow]




# --- static checks ------------------------------------------------------------------------------------

# The only lint the workflow keeps: it runs in the project's pip environment (environment.txt), not conda.
KNOWN_LINTS = {"Specify a conda environment or container for each rule."}


def test_lint_is_clean_but_for_conda():
    r = snakemake("--lint")
    titles = set(re.findall(r"^    \* (.+?):?$", r.stdout + r.stderr, flags=re.M))
    assert titles <= KNOWN_LINTS, r.stdout + r.stderr
    assert "Lints for snakefile" not in r.stdout + r.stderr


def _planned_outputs(r):
    """Output files of a dry run (snakemake -n prints each job's 'output:' line)."""
    return [f for ln in (r.stdout + r.stderr).splitlines() if ln.strip().startswith("output:")
            for f in ln.split(":", 1)[1].replace(",", " ").split()]


def test_dry_run_of_the_paper_grid_lists_all_132_runs(tmp_path):
    r = snakemake("--directory", str(tmp_path), "-n")
    assert r.returncode == 0, r.stderr
    out = _planned_outputs(r)
    for stage in ("runs", "daf", "fits"):
        files = {f for f in out if f.startswith(f"results/{stage}/")}
        assert len(files) == 132, stage
    # histories only where they are read (output.histories = needed): the figure and diagnosis sample,
    # lambda = 0.632 and seed 0, at every speed
    histories = sorted(f for f in out if f.startswith("results/histories/"))
    assert len(histories) == 11 and all("_lam0.632_s0." in f for f in histories)
    assert "results/runs/v400_lam0.632_s0.parquet" in out and "results/runs/v5_lam0_s0.parquet" in out
    r = snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules")
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", r.stdout + r.stderr, flags=re.M))
    # one dynamics job per scenario (11 of them with histories) on the model prepared once; one DAF and one
    # fit job per irregularity sample; the quasi-static reference is computed once
    assert counts["dynamics"] == "121" and counts["dynamics_monitored"] == "11" and counts["model"] == "1"
    assert counts["daf"] == "12" and counts["fit"] == "12"
    assert counts["irregularity"] == "12" and counts["reference"] == "1"



def test_slurm_profile_groups_the_paper_grid_into_six_cluster_jobs(tmp_path):
    """profiles/slurm (dry run, no cluster needed): the 199 jobs of the paper grid go out as 6 cluster jobs,
    the prepared model with the reference, four groups of three irregularity samples (each sample's 11
    scenario runs, its DAF and fit jobs), and the study stage; only the target rule `all` is local."""
    r = subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--profile", "profiles/slurm", "--directory",
                        str(tmp_path), "-n"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    log = r.stdout + r.stderr
    groups = re.findall(r"\] Group job (\w+) \(jobs in", log)
    assert sorted(groups) == ["prep", "sim", "sim", "sim", "sim", "study"], groups
    assert re.findall(r"^(?:local)?rule (\w+):$", log, flags=re.M) == ["all"]
    assert re.search(r"^total\s+200$", log, flags=re.M)  # with rule all; the DAF's wavelengths added 2


def test_every_history_on_request_and_a_bad_switch(tmp_path):
    r = snakemake("--directory", str(tmp_path), "-n", "--config", "output={'histories': 'all'}")
    assert r.returncode == 0, r.stderr[-3000:]
    out = _planned_outputs(r)
    assert len({f for f in out if f.startswith("results/histories/")}) == 132
    assert "dynamics_monitored" not in r.stdout + r.stderr
    r = snakemake("--directory", str(tmp_path), "-n", "--config", "output={'histories': 'some'}")
    assert r.returncode != 0
    assert "output.histories: 'some' is not one of ['needed', 'all']" in r.stdout + r.stderr

def test_run_5kmh_reference_reuses_the_grid_runs(tmp_path):
    r = snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules", "--config",
                  "daf={'reference': 'run_5kmh'}")
    assert r.returncode == 0, r.stderr
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", r.stdout + r.stderr, flags=re.M))
    assert counts["dynamics"] == "121" and counts["dynamics_monitored"] == "11" and "reference" not in counts


def test_model_schema_is_generated_from_spec():
    schema = vc.config_schema(ROOT / "workflow/schemas/config.schema.yaml")
    for sec, keys in SPEC.items():
        assert set(schema["properties"][sec]["properties"]) == set(keys)
        for key, p in keys.items():
            sub = schema["properties"][sec]["properties"][key]
            assert p.unit in sub["description"]
            if sec == "vehicle" and key != "preset":  # the preset's value: no default the validation fills in
                assert "default" not in sub and "vehicle.preset" in sub["description"]
            else:
                assert sub["default"] == p.default
    hand = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    assert not set(hand["properties"]) & set(SPEC)


@pytest.mark.parametrize("override, key", [
    ({"vehicle": {"car_body_mas_kg": 1.0}}, "vehicle.car_body_mas_kg"),
    ({"fastener": {"stiffness_N_m": -3.75e7}}, "fastener.stiffness_N_m"),
    ({"grid": {"speeds_kmh": [100, 400], "lams": [0.632, 1.0]}}, "grid.lams"),
    ({"grid": {"speeds_kmh": [100, 400, 400.0], "lams": [0.632]}}, "grid.speeds_kmh"),
    ({"gird": {}}, "gird"),
    ({"figures": {"formats": ["png", "jpg"]}}, "figures.formats"),
    ({"figures": {"formats": ["pdf"]}}, "figures.formats"),
])
def test_bad_config_stops_with_one_line_naming_the_key(tmp_path, override, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(override))
    r = snakemake("-n", "--configfile", str(bad), cwd=tmp_path)
    assert r.returncode != 0
    lines = [ln for ln in r.stderr.splitlines() if "vtdaf config error" in ln]
    assert len(lines) == 1 and key in lines[0], r.stderr


def test_wildcards_accept_only_canonical_names():
    for v, lam in ((400, 0.632), (400.0, 0.0), (7.5, 0.99)):
        assert re.fullmatch(naming.WILDCARD_PATTERNS["v"], naming.number_name(v))
        assert re.fullmatch(naming.WILDCARD_PATTERNS["lam"], naming.number_name(lam))
    for bad in ("400.0", "0400", "4e2"):
        assert not re.fullmatch(naming.WILDCARD_PATTERNS["v"], bad)
    for bad in ("0.6320", "0.", "1"):
        assert not re.fullmatch(naming.WILDCARD_PATTERNS["lam"], bad)


# --- the small real run -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_runs(small_grid, tmp_path_factory):
    """The small grid run with -j2 (the session's one run, conftest.small_grid), then from scratch with -j1 in
    another directory, for the per-scenario stages of four scenarios (their irregularity, runs, reference,
    DAF and fits: every kind of per-scenario file, at a quarter of the cost of the whole grid a second time).
    The -j2 run's jobs run each in a fresh interpreter (VTDAF_JOB_SERVER=off), the -j1 run's in forks of the
    warm job server (vtdaf.job_server)."""
    subset = [f"results/{stage}/v{v}_lam{lam}_s0.parquet" for stage in ("runs", "daf", "fits")
              for v in (200, 400) for lam in (0.632, 0.99)]
    d = tmp_path_factory.mktemp("wf_j1")
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-j1", *subset)
    assert r.returncode == 0, r.stderr[-5000:]
    return {"2": small_grid.dir, "1": d, "wall_s": small_grid.wall_s}


def test_every_stage_and_figure(small_runs):
    from vtdaf.figures.common import is_blank

    d = small_runs["2"]
    cfg = yaml.safe_load(SMALL.read_text())
    n = len(cfg["grid"]["speeds_kmh"]) * len(cfg["grid"]["lams"])
    for sub in ("runs", "daf", "fits"):
        assert len(list((d / "results" / sub).glob("*.parquet"))) == n, sub
    # histories of the figure sample (lambda = 0.632, seed 0) only, every speed
    histories = sorted(p.name for p in (d / "results/histories").glob("*.parquet"))
    assert histories == sorted(f"v{v:g}_lam0.632_s0.parquet" for v in cfg["grid"]["speeds_kmh"])
    assert (d / "results/reference/quasi_static.parquet").exists()
    figures = sorted((d / "results/figures").glob("*.png"))
    assert [f.name[:5] for f in figures] == ["daf_w", "desig", "diagn"] + [f"fig{k:02d}" for k in range(2, 14)] + \
        ["surfa"]
    for f in figures:
        assert not is_blank(f), f.name
    comparison = (d / "results/tables/paper_comparison.csv").read_text()
    assert comparison.startswith("quantity,where,unit,paper,ours")
    # Table 7: one comparison row per management value, with the paper's λ beside ours.
    import pandas as pd

    t7 = pd.read_parquet(d / "results/tables/table7_management.parquet")
    assert len(t7) == 10 and t7["lam"].between(0, 1, inclusive="right").all()
    assert (t7["lam"] < 1).all() or not t7.loc[t7["lam"] == 1, "reached"].any()
    rows = pd.read_csv(d / "results/tables/paper_comparison.csv")
    # the surface: every cell with v >= 150 km/h and λ > 0 against Eqs. 23-24, and its summary
    cells = pd.read_parquet(d / "results/tables/surface_cells.parquet")
    n_cells = sum(v >= 150 for v in cfg["grid"]["speeds_kmh"]) * sum(lam > 0 for lam in cfg["grid"]["lams"])
    assert len(cells) == n_cells > 0
    surf = rows[rows["where"].str.startswith("Eq. 23 surface")]
    assert len(surf) == n_cells and np.allclose(surf["ours"].to_numpy(), cells["mu"].to_numpy())
    share = rows.loc[rows["where"] == "Eqs. 23-24 surface share_mu_within_3pct", "ours"].iloc[0]
    assert share == pytest.approx(np.mean(np.abs(cells["mu"] / cells["mu_paper"] - 1) <= 0.03))
    assert read_metadata(d / "results/tables/paper_comparison.parquet")["reading"].startswith("band 0.1-200 m")
    rows = rows[rows["where"].str.startswith("Table 7")]
    assert len(rows) == 10 and set(rows["paper"]) == set(t7["lam_paper"]) and set(rows["ours"]) == set(t7["lam"])
    assert any(d.glob("benchmarks/out/dynamics/*.tsv")) and any(d.glob("logs/daf/*.log"))


def test_vector_formats_are_written_beside_the_same_pngs(small_runs, tmp_path):
    """figures.formats: [png, pdf, svg] adds a PDF and an SVG beside every figure of the default target; only
    figure jobs run again (no dynamics), and their PNGs are the bytes of the PNG-only run."""
    import shutil

    from vtdaf.figures.common import is_blank

    d = tmp_path / "formats"
    shutil.copytree(small_runs["2"], d, symlinks=True)
    formats = tmp_path / "formats.yaml"
    formats.write_text(yaml.safe_dump({"figures": {"formats": ["png", "pdf", "svg"]}}))
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), str(formats), "-j2")
    assert r.returncode == 0, r.stderr[-3000:]
    assert "rule dynamics:" not in r.stdout + r.stderr
    figures = d / "results/figures"
    pngs = sorted(figures.glob("*.png"))
    assert len(pngs) == 16  # Figs. 2-13 one file each (8 and 9, 10 and 11 apart), design, diagnosis, surface,
    # the DAF's wavelengths
    for png in pngs:
        pdf, svg = png.with_suffix(".pdf").read_bytes(), png.with_suffix(".svg").read_bytes()
        assert pdf.startswith(b"%PDF-") and b"<svg" in svg, png.name
        assert png.read_bytes() == (small_runs["2"] / "results/figures" / png.name).read_bytes(), png.name
        assert not is_blank(png), png.name
    assert {p.suffix for p in figures.iterdir()} == {".png", ".pdf", ".svg"}  # and no temporary file


def test_every_parquet_has_metadata_and_units(small_runs):
    from vtdaf import __version__
    from vtdaf.config import load_config

    files = sorted((small_runs["2"] / "results").rglob("*.parquet"))
    assert len(files) > 100
    # the resolved model values the run used: config.yaml with the small grid's overrides
    cfg = load_config(ROOT / "config.yaml", overlays=[SMALL])
    for f in files:
        meta = read_metadata(f)
        assert meta["kind"] and meta["config_hash"] and meta["schema_version"] >= 1, f
        assert all(read_units(f).values()), f
        # a table alone says how it was made: the package version and the config's values, not only a hash
        assert meta["package_version"] == __version__, f
        assert meta["config"] == cfg.to_dict() and meta["config_hash"] == cfg.config_hash(), f
    assert cfg.track.n_slabs == 12 and meta["config"]["track"]["n_slabs"] == 12
    # the revision and the date go into the run manifest, not into the tables
    import json

    manifest = json.loads((small_runs["2"] / "results/run_manifest.json").read_text())
    assert manifest["vtdaf_version"] == __version__ and manifest["config_hash"] == cfg.config_hash()
    assert manifest["config"]["grid"]["speeds_kmh"] == yaml.safe_load(SMALL.read_text())["grid"]["speeds_kmh"]
    assert manifest["reading"].startswith("band 0.1-200 m") and manifest["date_utc"].endswith("+00:00")
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:
        assert manifest["git_revision"] == head.stdout.strip()
    assert "git_revision" not in json.dumps(meta) and "date" not in json.dumps(meta)


def test_j1_and_j2_write_identical_parquet(small_runs):
    """-j2 with every job in a fresh interpreter and -j1 with the warm job server: the same bytes."""
    served = (small_runs["1"] / "logs" / "job_server.log").read_text()
    # the four scenarios' runs at least (the model and the reference start before the server listens)
    assert len(re.findall(r"\.dynamics\.py: pid \d+, status 0,", served)) >= 4
    assert "refused" not in served and not (small_runs["2"] / "logs" / "job_server.log").exists()
    a, b = (small_runs[j] / "results" for j in ("2", "1"))
    files = sorted(p.relative_to(b) for p in b.rglob("*.parquet"))
    # 4 scenarios x (irregularity, runs, histories, daf, fits) + their 2 irregularity PSDs + the reference
    assert len(files) >= 4 * 4 + 2
    differ = [str(p) for p in files if (a / p).read_bytes() != (b / p).read_bytes()]
    assert not differ


def test_report_and_rerun_of_one_scenario(small_runs, tmp_path):
    import shutil

    # a copy: the forced reruns delete and rewrite files that the Slurm test, on the other worker, reads
    d = tmp_path / "rerun"
    shutil.copytree(small_runs["2"], d, symlinks=True)
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "--report", "results/report.html")
    assert r.returncode == 0, r.stderr[-3000:]
    assert (d / "results/report.html").stat().st_size > 10_000
    # every caption renders: no reST error in the report (a |x| in a caption is a substitution reference)
    html = (d / "results/report.html").read_text(errors="replace")
    assert "Undefined substitution" not in html + r.stderr and "seed paper" not in html
    # one scenario's file reruns that scenario alone (docs/guide/reproduce.md): a monitored one (its history
    # rewritten too) and one of rule dynamics, each one job of the prepared model's run
    for target, rule in (("results/runs/v400_lam0.632_s0.parquet", "dynamics_monitored"),
                         ("results/runs/v200_lam0.99_s0.parquet", "dynamics")):
        before = (d / target).read_bytes()
        r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-j1", "-f", target)
        assert r.returncode == 0, r.stderr[-3000:]
        assert (d / target).read_bytes() == before
        log = r.stdout + r.stderr
        assert re.findall(r"^(?:local)?rule (\w+):$", log, flags=re.M) == [rule] and "1 of 1 steps" in log
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-n", "results/runs/v400.0_lam0.632_s0.parquet")
    assert r.returncode != 0  # the non-canonical spelling names no file


def test_package_sources_are_inputs_of_the_rules_that_import_them(small_runs):
    """A script rule reruns only when its script changes, unless the vtdaf sources it imports are inputs."""
    d = small_runs["1"]
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-n", "-f", "results/runs/v400_lam0.99_s0.parquet")
    assert r.returncode == 0, r.stderr[-3000:]
    lines = (r.stdout + r.stderr).splitlines()
    start = next(k for k, ln in enumerate(lines) if ln.startswith("rule dynamics:"))
    inputs = next(ln for ln in lines[start:] if ln.strip().startswith("input:"))
    assert "src/vtdaf/model/simulate.py" in inputs
    assert all(f"src/vtdaf/model/kernels/{m}.py" in inputs for m in ("layout", "explicit", "quasi_static_track"))
    assert "figures.py" not in inputs and "study.py" not in inputs and "management.py" not in inputs
    assert "fidelity.py" not in inputs and "diagnosis.py" not in inputs


def test_a_killed_run_resumes_to_the_same_bytes(small_runs, tmp_path):
    """Resuming an interrupted run (docs/guide/reproduce.md): SIGKILL a run part-way (Snakemake and every job
    with it, as a lost node or an out-of-memory kill would), then `--unlock` and the same command with
    `--rerun-incomplete`: the files are byte-identical to the uninterrupted -j2 run's.  The run is the
    per-scenario stages of four scenarios (two irregularity samples, each a dynamics job of six speeds),
    killed once the first dynamics job has written its first speed's file."""
    import os
    import signal
    import time

    targets = [f"results/{stage}/v{v}_lam{lam}_s0.parquet" for stage in ("runs", "daf", "fits")
               for v in (200, 400) for lam in (0.632, 0.99)]
    d = tmp_path / "killed"
    d.mkdir()
    cmd = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(d), "--configfile", str(SMALL), "-j2"]
    proc = subprocess.Popen([*cmd, *targets], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    runs = d / "results" / "runs"
    # the first run file comes after the model, the reference and one irregularity sample: a fraction of the
    # whole grid's wall (k = 2 over that wall, at least 120 s)
    deadline = time.monotonic() + time_limit(small_runs["wall_s"], 2, 120)
    while time.monotonic() < deadline and not any(runs.glob("*.parquet")) and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    n_runs = len(list(runs.glob("*.parquet")))
    assert 1 <= n_runs < 12 and not any((d / "results").glob("fits/*.parquet"))
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "--unlock")
    assert r.returncode == 0, r.stderr[-3000:]
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-j2", "--rerun-incomplete", *targets)
    assert r.returncode == 0, r.stderr[-3000:]
    a, b = small_runs["2"] / "results", d / "results"
    files = sorted(p.relative_to(b) for p in b.rglob("*.parquet"))
    # the same files as the uninterrupted -j1 run of the same targets (runs, DAF and fits of the two samples'
    # six speeds, the histories of the figure sample, lambda = 0.632, their irregularity tables, the reference,
    # the model stage's time steps)
    j1 = small_runs["1"] / "results"
    assert files == sorted(p.relative_to(j1) for p in j1.rglob("*.parquet"))
    assert len(files) == 3 * 12 + 6 + 4 + 1 + 1
    differ = [str(p) for p in files if (a / p).read_bytes() != (b / p).read_bytes()]
    assert not differ
