"""The scripts in examples/ run as a user runs them, and print what the library computes for the same inputs.

Every ``examples/*.py`` is run as a subprocess (``python examples/NAME.py``, from a scratch folder, the
environment inherited); the numbers it prints are then checked against the library called here.  A new
example is run too; it only needs a docstring saying how to run it, and a checker below if it prints numbers.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vtdaf import io, tables

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((REPO / "examples").glob("*.py"))
CONFIG = REPO / "config.yaml"


def run_example(path: Path, *args, cwd) -> str:
    r = subprocess.run([sys.executable, str(path), *args], capture_output=True, text=True, cwd=cwd, timeout=600)
    assert r.returncode == 0, f"{path.name} failed:\n{r.stdout}\n{r.stderr}"
    return r.stdout


def scenario_in_a_process(v_kmh: float, lam: float, seed: int) -> dict:
    """The summary of one scenario of config.yaml as the library computes it, in a process of its own as the
    example runs in.  The test process may run numpy with other BLAS threads than the processes it starts
    (tests/conftest.py sets one thread for those; with ``-n 0`` this process loaded numpy before that), and
    threaded BLAS sums round differently in the last digits: two processes alike give the same bits."""
    code = f"""
import json
from vtdaf.config import load_config
from vtdaf.model.simulate import build_model
from vtdaf.stats.scenario_fit import run_scenario

res = run_scenario(build_model(load_config({str(CONFIG)!r})), v_kmh={v_kmh!r}, lam={lam!r}, seed={seed!r})
s = res.summary()
print(json.dumps({{k: float(s[k]) for k in ("n", "mean", "sd", "mu", "beta")}} | {{"fit_mu": float(res.fit.mu),
                  "fit_beta": float(res.fit.beta)}}))
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def number(text: str, label: str) -> float:
    m = re.search(rf"^{re.escape(label)}\s+([-+0-9.eE]+)", text, flags=re.M)
    assert m, f"no line starting {label!r} in:\n{text}"
    return float(m.group(1))


def check_one_scenario(out: str, tmp_path) -> None:
    s = scenario_in_a_process(400.0, 0.632, 0)
    assert number(out, "DAF sample size") == s["n"] > 500
    for label, key in (("DAF mean", "mean"), ("DAF s.d.", "sd"), ("Gumbel mu", "mu"), ("Gumbel beta", "beta")):
        assert number(out, label) == pytest.approx(s[key], rel=1e-9), label
    # physically: amplified, but not by half on average at 400 km/h over a track of average quality
    assert 1.05 < s["mean"] < 1.5 and 1.05 < s["mu"] < 1.4 and 0.03 < s["beta"] < 0.3


def check_design_daf(out: str, tmp_path) -> None:
    from vtdaf.inspection.management import lambda_of_management_value
    from vtdaf.config import load_config
    from vtdaf.stats import predictor_curves as pc
    from vtdaf.stats import predictor_distributions as pdist

    c = pc.PredictorCoefficients.paper()
    lam_m = lambda_of_management_value("mco10", 4.0, load_config(CONFIG), REPO / "results/tables/table7_management.parquet").lam
    assert 0.99 < lam_m < 1
    rows = re.findall(r"^\s*(\d+)\s+(.+?)\s+(0\.95)\s+(\d\.\d{4})$", out, flags=re.M)
    assert len(rows) == 12, out
    for v, quality, p, phi in rows:
        v, p = float(v), float(p)
        if quality == "lam = 0.99":
            want = pdist.phi(v, 0.99, p, c)
        elif quality.startswith("lam in [0.75, 1)"):
            want = pdist.conditional_quantile(p, v, 0.75, 1.0, c)
        elif quality.startswith("lam in [0, 1)"):
            want = pdist.conditional_quantile(p, v, 0.0, 1.0, c)
        else:
            assert "mco10 = 4 mm" in quality
            want = pdist.phi(v, lam_m, p, c)
        assert float(phi) == pytest.approx(want, abs=5.1e-5), (v, quality)
    assert "coefficients: paper" in out


def check_read_tables(out: str, tmp_path) -> None:
    from vtdaf.config import load_config
    from vtdaf.model.scenario import irregularity

    cfg = load_config(CONFIG)
    _, eta = irregularity(cfg, cfg.track_length_m, 0.632, 0)
    rms = float(re.search(r"profile rms ([0-9.]+) mm", out).group(1))
    assert rms == pytest.approx(np.std(eta) * 1e3, abs=6e-7)
    assert "a 'irregularity_profile' table" in out and "a 'irregularity_psd' table" in out
    assert "eta_m [m]" in out and "sample_psd_m2_m [m^2/(1/m)]" in out
    assert "kind: irregularity_profile" in out  # describe_table, as `vtdaf inspect` prints it

    # Given a folder, it reads every table found there: here a small DAF table written as the workflow does.
    daf = pd.DataFrame({"v_kmh": 400.0, "lam": 0.632, "seed": 0, "fastener": [10, 11, 10, 11],
                        "x_m": [6.615, 7.245, 6.615, 7.245], "bogie": ["front", "front", "rear", "rear"],
                        "sigma_d_Pa": [3.0e4, 3.2e4, 3.1e4, 2.9e4], "sigma_0_Pa": 2.5e4})
    daf["daf"] = daf["sigma_d_Pa"] / daf["sigma_0_Pa"]
    io.write_table(daf, tmp_path / "mine" / "daf" / "v400_lam0.632_s0.parquet", tables.DAF,
                   scenario={"v_kmh": 400.0, "lam": 0.632, "seed": 0})
    out = run_example(REPO / "examples" / "read_tables.py", "mine", cwd=tmp_path)
    assert "daf/v400_lam0.632_s0.parquet: a 'daf' table, 4 rows" in out
    assert "sigma_d_Pa [Pa]" in out
    m = re.search(r"^400\.0 0\.632 0\s+4\s+([0-9.]+)\s", out, flags=re.M)
    assert m and float(m.group(1)) == pytest.approx(daf["daf"].mean(), abs=5e-6), out


def check_measured_record(out: str, tmp_path) -> None:
    from vtdaf.inspection.design import design_daf, load_coefficients
    from vtdaf.inspection.lambda_fit import estimate, tapered_periodogram
    from vtdaf.inspection.line_profile import record_spectrum
    from vtdaf.inspection.records import read_record
    from vtdaf.config import load_config

    spec = record_spectrum(read_record(REPO / "examples/site/example_record.csv"), load_config(CONFIG))
    est = estimate(tapered_periodogram(spec.z_m, spec.record.dx_m), spec.model_psd, spec.band_m)
    assert number(out, "lambda") == pytest.approx(est.lam, abs=5e-7)
    # the example's two halves: λ = 0.6, then 0.95 (examples/site/make_record.py); the whole record between
    kms = [float(x) for x in re.findall(r"^km from \S+ m  lambda ([0-9.]+)$", out, flags=re.M)]
    assert len(kms) == 3 and 0.55 < kms[0] < 0.65 and 0.93 < kms[2] < 0.97 and kms[0] < est.lam < kms[2]
    phi = design_daf([350.0], 0.95, load_coefficients("paper"), lam=est.lam).records[0]["phi"]
    assert number(out, "phi (350 km/h, p 0.95)") == pytest.approx(phi, abs=5e-7)


CHECKS = {"one_scenario.py": check_one_scenario, "design_daf.py": check_design_daf,
          "read_tables.py": check_read_tables, "measured_record.py": check_measured_record}


def test_the_examples_are_there():
    assert {p.name for p in EXAMPLES} >= set(CHECKS)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example(path, tmp_path):
    doc = path.read_text().split('"""')[1]
    assert "Run" in doc and f"python examples/{path.name}" in doc, f"{path.name}: say in its docstring how to run it"
    out = run_example(path, cwd=tmp_path)
    assert out.strip()
    if path.name in CHECKS:
        CHECKS[path.name](out, tmp_path)


def test_the_readmes_python_example_runs_and_prints_the_scenarios_fit(tmp_path):
    """README, "Set up and run": the block runs from the repository's root as written, and prints the Gumbel
    μ and β of the 400 km/h, λ = 0.632, seed 0 scenario (the same numbers as one_scenario.py checks).  The
    guide's page of one scenario (docs/guide/scenario.md, "From Python") shows the same block."""
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has no Python example"
    code = blocks[0]
    assert "run_scenario" in code
    guide = re.findall(r"```python\n(.*?)```", (REPO / "docs/guide/scenario.md").read_text(), flags=re.S)
    assert guide and guide[0] == code, "docs/guide/scenario.md's Python block is not the README's"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    mu, beta = (float(x) for x in r.stdout.split()[:2])
    ref = scenario_in_a_process(400, 0.632, 0)
    assert mu == pytest.approx(ref["fit_mu"], rel=1e-12) and beta == pytest.approx(ref["fit_beta"], rel=1e-12)
    assert 1.05 < mu < 1.4 and 0.03 < beta < 0.3
