"""Each figure function writes a non-blank PNG from small synthetic inputs; PDF and SVG copies are valid and
byte-stable; the contours of Figs. 8-9 carry value labels; Fig. 2's legend and band leave the curves visible;
Figs. 10 and 11 are separate figures with the paper's panels."""

import sys

import numpy as np
import pandas as pd
import pytest

from vtdaf import paper
from vtdaf.figures.common import FORMATS, is_blank
from vtdaf.figures.reproduction import fig10_parameters_speed, fig11_indices_speed, fig12_lambda, fig13_cdfs, fig2_psd, fig3_profiles, fig4_histories, fig5_longitudinal, fig6_daf_map, fig7_histogram, fig8_9_contours, fig_empirical_comparison
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist
from vtdaf.stats import study
from vtdaf.stats.normalisation import normalisation

PAPER = pc.PredictorCoefficients.paper()
V = np.array([50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0])
LAM = np.array([0.0, 0.25, 0.5, 0.632, 0.8, 0.9, 0.99])


@pytest.fixture(scope="module")
def grid():
    vv, ll = (a.ravel() for a in np.meshgrid(V, LAM, indexing="ij"))
    return pd.DataFrame({"v_kmh": vv, "lam": ll, "mu": pc.predict_mu(vv, ll), "beta": pc.predict_beta(vv, ll)})


def _check(path):
    assert path.exists() and path.stat().st_size > 0
    assert not is_blank(path)


def test_is_blank(tmp_path):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(2, 2))
    fig.savefig(tmp_path / "blank.png")
    plt.close(fig)
    assert is_blank(tmp_path / "blank.png")


def test_only_figures_imports_matplotlib():
    assert "matplotlib" in sys.modules  # figures imported it
    import vtdaf.stats.study as st

    assert "matplotlib" not in st.__dict__ and "plt" not in st.__dict__


def test_a_figure_job_on_columns_loads_neither_pandas_nor_scipy_stats():
    """The figures take DataFrames without calling pandas, and the statistics import scipy.stats and
    scipy.optimize in the functions that call them: Fig. 5's job (workflow/scripts/fig05_longitudinal.py:
    columns, the model, the figure) loads none of them, about 70 MB of its peak RSS."""
    import subprocess

    code = ("import sys; import vtdaf.figures.reproduction; from vtdaf import io; import vtdaf.model.simulate; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'pandas' or "
            "m.startswith(('scipy.stats', 'scipy.optimize', 'scipy.signal'))))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip() == "[]"


def test_fig2_fig3(tmp_path):
    f = np.logspace(-2.3, 0.3, 100)
    targets = {0.632: 1e-3 / f**2, 0.99: 4.6e-3 / f**2}
    rng = np.random.default_rng(0)
    _check(fig2_psd(f, targets, f, targets[0.632] * rng.exponential(1.0, f.size), tmp_path / "f2.png"))
    x = np.linspace(0, 200, 1000)
    _check(fig3_profiles(x, {"λ = 0.632": 1e-3 * np.sin(x / 5), "λ = 0.99": 2e-3 * np.sin(x / 7)},
                                 tmp_path / "f3.png"))


def test_fig4_fig5(tmp_path):
    hist = {}
    for v in (5.0, 250.0):
        t = np.linspace(0, 2.0, 800)
        x = v / 3.6 * t - 10
        bump = np.exp(-(x / 2.0) ** 2)
        hist[v] = pd.DataFrame({"t_s": t, "x_car_m": x, "f0_fastener_force_N": 3e4 * bump,
                                "f0_scc_stress_Pa": 5e4 * bump, "f0_subgrade_stress_Pa": 2e4 * bump})
    _check(fig4_histories(hist, 0, tmp_path / "f4.png"))
    with pytest.raises(ValueError, match="f3_fastener_force_N"):
        fig4_histories(hist, 3, tmp_path / "bad.png")
    xr = np.linspace(-10, 10, 200)
    static = 20 * np.exp(-np.abs(xr) / 3)
    sim = static[None, :] * (1.1 + 0.05 * np.random.default_rng(1).standard_normal((5, 1)))
    _check(fig5_longitudinal(xr, sim, static, tmp_path / "f5.png"))


def test_fig6_fig7(tmp_path):
    rng = np.random.default_rng(2)
    n = 60
    daf = pd.DataFrame({"v_kmh": 400.0, "lam": 0.632, "seed": 0, "fastener": np.tile(np.arange(n), 2),
                        "x_m": np.tile(np.arange(n) * 0.63, 2), "bogie": np.repeat(["front", "rear"], n),
                        "sigma_d_Pa": 0.0, "sigma_0_Pa": 1.0, "daf": rng.gumbel(1.2, 0.1, 2 * n)})
    _check(fig6_daf_map(daf, tmp_path / "f6.png"))
    fit, _ = study.fit_scenario(daf)
    _check(fig7_histogram(daf["daf"], fit.iloc[0], tmp_path / "f7.png"))


def test_fig8_to_fig12(tmp_path, grid):
    _check(fig8_9_contours(grid, "mu", paper.EQ13_BOUNDARY, tmp_path / "f8.png"))
    _check(fig8_9_contours(grid, "beta", paper.EQ14_BOUNDARY, tmp_path / "f9.png"))
    with pytest.raises(ValueError, match="which"):
        fig8_9_contours(grid, "sigma", None, tmp_path / "bad.png")
    idx, *_ = normalisation(grid)
    _check(fig10_parameters_speed(grid, tmp_path / "f10.png"))
    _check(fig11_indices_speed(idx, PAPER, tmp_path / "f11.png"))
    _check(fig12_lambda(grid, idx, PAPER, tmp_path / "f12.png"))


def test_fig13(tmp_path):
    _check(fig13_cdfs(PAPER, 400.0, tmp_path / "sub" / "f13.png"))


# --- formats -------------------------------------------------------------------------------------------


def test_every_format_is_written_valid_and_byte_stable(tmp_path):
    paths = [tmp_path / f"f13.{ext}" for ext in FORMATS]
    assert fig13_cdfs(PAPER, 400.0, paths) == paths[0]
    png, pdf, svg = (p.read_bytes() for p in paths)
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and not is_blank(paths[0])
    assert pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF") and b"CreationDate" not in pdf
    assert b"<svg" in svg and svg.rstrip().endswith(b"</svg>") and b"<dc:date>" not in svg
    # the same figure again: the same bytes in every format (no date, fixed SVG ids)
    again = [tmp_path / "again" / p.name for p in paths]
    fig13_cdfs(PAPER, 400.0, again)
    assert [p.read_bytes() for p in again] == [png, pdf, svg]
    # no temporary file is left beside them
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == sorted(p.name for p in paths)


def test_an_unknown_format_is_refused_and_nothing_written(tmp_path):
    with pytest.raises(ValueError, match=r"unknown format '\.jpg'.*allowed: \.png, \.pdf, \.svg"):
        fig13_cdfs(PAPER, 400.0, [tmp_path / "f13.png", tmp_path / "f13.jpg"])
    assert not any(tmp_path.iterdir())


def test_no_path_returns_the_open_figure():
    import matplotlib.pyplot as plt

    fig = fig13_cdfs(PAPER, 400.0, None)
    assert isinstance(fig, plt.Figure) and len(fig.axes) == 1
    plt.close(fig)


# --- what the figures show -----------------------------------------------------------------------------


def _units(ax):
    """Every labelled axis of ``ax`` names a unit in brackets."""
    labels = [ax.get_xlabel(), ax.get_ylabel()]
    assert all(lab and "[" in lab and lab.endswith("]") for lab in labels), labels


@pytest.mark.parametrize("which, boundary", [("mu", paper.EQ13_BOUNDARY), ("beta", paper.EQ14_BOUNDARY)])
def test_fig8_9_contours_carry_value_labels(grid, which, boundary):
    import matplotlib.pyplot as plt
    from matplotlib.contour import ContourSet

    fig = fig8_9_contours(grid, which, boundary, None)
    general, ax = fig.axes[0], fig.axes[1]
    # (a) the general view: the surface over the same (v, λ) and values, its axes with units
    assert general.name == "3d" and len(general.collections) >= 1
    zlo, zhi = general.get_zlim()
    assert zlo <= grid[which].min() and grid[which].max() <= zhi
    assert general.get_zlabel().endswith("[-]") and general.get_xlabel().endswith("[km/h]")
    lines = [c for c in ax.collections if isinstance(c, ContourSet) and not c.filled]
    assert len(lines) == 1
    labels = lines[0].labelTexts
    assert len(labels) >= 4 and all(t in ax.texts for t in labels)
    values = [float(t.get_text()) for t in labels]
    # each label is a contour level, in 2-3 significant digits, inside the data
    levels = lines[0].levels
    z = grid[which]
    assert all(np.isclose(levels, v, atol=0.006 * np.ptp(z)).any() for v in values)
    assert all(len(t.get_text().replace("-", "").replace(".", "").lstrip("0")) <= 3 for t in labels)
    assert z.min() <= min(values) and max(values) <= z.max()
    _units(ax)
    assert fig.axes[2].get_ylabel().endswith("[-]")  # the colour bar
    plt.close(fig)


def _fig2(band_m=(2.0, 200.0)):
    f = np.logspace(-2.3, 0.3, 100)
    targets = {0.0: 0.0 * f, 0.632: 1e-3 / f**2, 0.99: 4.6e-3 / f**2}
    rng = np.random.default_rng(0)
    return fig2_psd(f, targets, f, targets[0.632] * rng.exponential(1.0, f.size), None, band_m=band_m)


def test_fig2_legend_and_band_leave_the_curves_visible():
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Rectangle

    fig = _fig2()
    ax = fig.axes[0]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    # the legend is outside the axes, so it overlaps no plotted curve (nor any point of the axes)
    assert not legend.overlaps(ax.get_window_extent(renderer))
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert len(curves) == 3  # the periodogram and the two positive targets; λ = 0 is named, not drawn
    for ln in curves:
        assert not legend.overlaps(ln.get_window_extent(renderer))
    assert any("λ = 0: zero" in t.get_text() for t in ax.get_legend().get_texts())
    # the band: a light shading below every curve
    band = [p for p in [*ax.patches, *ax.collections] if isinstance(p, (Rectangle, PolyCollection))]
    assert band and all(p.get_alpha() <= 0.1 for p in band if p.get_visible() and isinstance(p, Rectangle))
    assert max(p.get_zorder() for p in band) < min(ln.get_zorder() for ln in curves)
    # units on every axis, the wavelength axis on top included
    _units(ax)
    top = ax.child_axes[0]
    assert top.get_xlabel() == "wavelength [m]"
    plt.close(fig)


def test_fig2_open_band_ends_at_the_last_frequency():
    import matplotlib.pyplot as plt

    fig = _fig2(band_m=(0.0, 200.0))
    edges = sorted(ln.get_xdata()[0] for ln in fig.axes[0].get_lines() if ln.get_linestyle() == ":")
    assert edges == pytest.approx([1 / 200.0, 10**0.3])
    plt.close(fig)


def test_fig10_and_fig11_are_one_figure_each_with_the_papers_panels(grid):
    import matplotlib.pyplot as plt

    idx, *_ = normalisation(grid)
    f10 = fig10_parameters_speed(grid, None)
    f11 = fig11_indices_speed(idx, PAPER, None)
    assert "Fig. 10" in f10._suptitle.get_text() and "Fig. 11" in f11._suptitle.get_text()
    n_lam = grid["lam"].nunique()
    for fig, ylabels in ((f10, ("location μ [-]", "scale β [-]")),
                         (f11, ("location-speed index I_μv [-]", "scale-speed index I_βv [-]"))):
        assert len(fig.axes) == 2
        assert [ax.get_title() for ax in fig.axes] == ["(a) location parameter", "(b) scale parameter"]
        assert tuple(ax.get_ylabel() for ax in fig.axes) == ylabels
        for ax in fig.axes:
            _units(ax)
            assert ax.get_xlabel() == "speed v [km/h]"
    # Fig. 10: one curve per λ in each panel, from the exact v = 0 point (μ = 1, β = 0)
    for ax, y0 in zip(f10.axes, (1.0, 0.0)):
        lines = ax.get_lines()
        assert len(lines) == n_lam and all(ln.get_xdata()[0] == 0.0 and ln.get_ydata()[0] == y0 for ln in lines)
    # Fig. 11: the points of every λ and the fitted line of Eq. 17 (a) and Eq. 18 (b)
    for ax, eq in zip(f11.axes, ("Eq. 17", "Eq. 18")):
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert labels == [f"λ = {lam:g}" for lam in sorted(grid["lam"].unique())] + [f"fit, form of {eq}"]
    plt.close(f10), plt.close(f11)


def test_design_vs_empirical_draws_eq25_and_the_papers_design_values(tmp_path):
    import matplotlib.pyplot as plt

    coef = pc.PredictorCoefficients.paper()
    fig = fig_empirical_comparison(coef, None, paper=coef)
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    solid = lines["vtdaf, λ = 0.99, p = 0.95"]
    v, y = solid.get_data()
    np.testing.assert_allclose(y, pdist.phi(v, 0.99, 0.95, coef), rtol=1e-12)
    # the Chinese design values of Sec. 4.3 at 300 km/h: 1.9 and 1.3 (paper.SEC43_CHINESE_DESIGN_VALUES)
    marks = sorted((float(ln.get_xdata()[0]), float(ln.get_ydata()[0])) for ln in ax.get_lines()
                   if ln.get_marker() == "s")
    assert marks == [(300.0, 1.3), (300.0, 1.9)]
    assert ax.get_xlabel() == "train speed v [km/h]" and ax.get_ylabel().endswith("[-]")
    plt.close(fig)
    _check(fig_empirical_comparison(coef, tmp_path / "de.png", paper=coef))
