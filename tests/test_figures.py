"""Each figure function writes a non-blank PNG from small synthetic inputs."""

import sys

import numpy as np
import pandas as pd
import pytest

from vtdaf import figures, paper
from vtdaf.stats import predictor as pr
from vtdaf.stats import study

PAPER = pr.PredictorCoefficients.paper()
V = np.array([50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0])
LAM = np.array([0.0, 0.25, 0.5, 0.632, 0.8, 0.9, 0.99])


@pytest.fixture(scope="module")
def grid():
    vv, ll = (a.ravel() for a in np.meshgrid(V, LAM, indexing="ij"))
    return pd.DataFrame({"v_kmh": vv, "lam": ll, "mu": pr.predict_mu(vv, ll), "beta": pr.predict_beta(vv, ll)})


def _check(path):
    assert path.exists() and path.stat().st_size > 0
    assert not figures.is_blank(path)


def test_is_blank(tmp_path):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(2, 2))
    fig.savefig(tmp_path / "blank.png")
    plt.close(fig)
    assert figures.is_blank(tmp_path / "blank.png")


def test_only_figures_imports_matplotlib():
    assert "matplotlib" in sys.modules  # figures imported it
    import vtdaf.stats.study as st

    assert "matplotlib" not in st.__dict__ and "plt" not in st.__dict__


def test_fig2_fig3(tmp_path):
    f = np.logspace(-2.3, 0.3, 100)
    targets = {0.632: 1e-3 / f**2, 0.99: 4.6e-3 / f**2}
    rng = np.random.default_rng(0)
    _check(figures.fig2_psd(f, targets, f, targets[0.632] * rng.exponential(1.0, f.size), tmp_path / "f2.png"))
    x = np.linspace(0, 200, 1000)
    _check(figures.fig3_profiles(x, {"λ = 0.632": 1e-3 * np.sin(x / 5), "λ = 0.99": 2e-3 * np.sin(x / 7)},
                                 tmp_path / "f3.png"))


def test_fig4_fig5(tmp_path):
    hist = {}
    for v in (5.0, 250.0):
        t = np.linspace(0, 2.0, 800)
        x = v / 3.6 * t - 10
        bump = np.exp(-(x / 2.0) ** 2)
        hist[v] = pd.DataFrame({"t_s": t, "x_car_m": x, "f0_fastener_force_N": 3e4 * bump,
                                "f0_scc_stress_Pa": 5e4 * bump, "f0_subgrade_stress_Pa": 2e4 * bump})
    _check(figures.fig4_histories(hist, 0, tmp_path / "f4.png"))
    with pytest.raises(ValueError, match="f3_fastener_force_N"):
        figures.fig4_histories(hist, 3, tmp_path / "bad.png")
    xr = np.linspace(-10, 10, 200)
    static = 20 * np.exp(-np.abs(xr) / 3)
    sim = static[None, :] * (1.1 + 0.05 * np.random.default_rng(1).standard_normal((5, 1)))
    _check(figures.fig5_longitudinal(xr, sim, static, tmp_path / "f5.png"))


def test_fig6_fig7(tmp_path):
    rng = np.random.default_rng(2)
    n = 60
    daf = pd.DataFrame({"v_kmh": 400.0, "lam": 0.632, "seed": 0, "fastener": np.tile(np.arange(n), 2),
                        "x_m": np.tile(np.arange(n) * 0.63, 2), "bogie": np.repeat(["front", "rear"], n),
                        "sigma_d_Pa": 0.0, "sigma_0_Pa": 1.0, "daf": rng.gumbel(1.2, 0.1, 2 * n)})
    _check(figures.fig6_daf_map(daf, tmp_path / "f6.png"))
    fit, _ = study.fit_scenario(daf)
    _check(figures.fig7_histogram(daf["daf"], fit.iloc[0], tmp_path / "f7.png"))


def test_fig8_to_fig12(tmp_path, grid):
    _check(figures.fig8_9_contours(grid, "mu", paper.EQ13_BOUNDARY, tmp_path / "f8.png"))
    _check(figures.fig8_9_contours(grid, "beta", paper.EQ14_BOUNDARY, tmp_path / "f9.png"))
    with pytest.raises(ValueError, match="which"):
        figures.fig8_9_contours(grid, "sigma", None, tmp_path / "bad.png")
    idx, *_ = study.normalisation(grid)
    _check(figures.fig10_11_speed(grid, idx, PAPER, "mu", tmp_path / "f10.png"))
    _check(figures.fig10_11_speed(grid, idx, PAPER, "beta", tmp_path / "f11.png"))
    _check(figures.fig12_lambda(grid, idx, PAPER, tmp_path / "f12.png"))


def test_fig13(tmp_path):
    _check(figures.fig13_cdfs(PAPER, 400.0, tmp_path / "sub" / "f13.png"))
