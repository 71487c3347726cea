"""The paper's figures (Figs. 2-13) and the study's own views of the same results: the design values against
the empirical formulas and the (v, λ) surface against the predictor."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter

from vtdaf.figures.common import lam_colors, reciprocal, save
from vtdaf.paper import SEC43_CHINESE_DESIGN_VALUES
from vtdaf.stats import extremes
from vtdaf.stats import predictor_curves as pc
from vtdaf.stats import predictor_distributions as pdist

if TYPE_CHECKING:  # the figures take DataFrames but call no pandas: a job that draws from columns needs none
    import pandas as pd


# Fig. 2's layers, bottom to top: the wavelength band, the sample periodogram, the targets.
_Z_BAND, _Z_SAMPLE, _Z_TARGET = 0.5, 2.0, 2.5

_FIG2_BAND_ALPHA = 0.06


def fig2_psd(f, target_psd_by_lam: dict, sample_f, sample_psd, path, band_m=(2.0, 200.0)) -> Path | Figure:
    """Target PSDs per λ (Eq. 7) and one sample periodogram, log–log (paper Fig. 2).

    The legend stands right of the axes, so that it hides no curve; the wavelength band is a light shading
    with dotted edges behind every curve, and the top axis reads the frequency as a wavelength.  A target
    that is zero (λ = 0) has no place on log axes: the legend says so instead of naming an invisible line.

    Parameters
    ----------
    f : array_like
        Spatial frequency of the target curves [1/m].
    target_psd_by_lam : dict
        λ -> target one-sided PSD at ``f`` [mm² (1/m)⁻¹].
    sample_f, sample_psd : array_like
        Sample periodogram frequencies [1/m] and PSD [mm² (1/m)⁻¹].
    band_m : (float, float)
        Wavelength band to mark [m].
    """
    fig, ax = plt.subplots(figsize=(8.0, 4.6))
    sf, sp = np.asarray(sample_f, float), np.asarray(sample_psd, float)
    ok = (sf > 0) & (sp > 0)
    ax.loglog(sf[ok], sp[ok], color="0.55", lw=0.6, zorder=_Z_SAMPLE, label="sample periodogram")
    colors = lam_colors(sorted(target_psd_by_lam))
    f = np.asarray(f, float)
    for lam in sorted(target_psd_by_lam):
        psd = np.asarray(target_psd_by_lam[lam], float)
        pos = (f > 0) & (psd > 0)
        if pos.any():
            ax.loglog(f[pos], psd[pos], color=colors[lam], lw=1.6, zorder=_Z_TARGET, label=f"target, λ = {lam:g}")
        else:
            ax.plot([], [], color=colors[lam], lw=1.6, label=f"target, λ = {lam:g}: zero, off the log axes")
    lo, hi = sorted(reciprocal(np.asarray(band_m, float)))
    hi = hi if np.isfinite(hi) else float(np.nanmax(f))  # an open short-wave end: up to the last frequency
    ax.axvspan(lo, hi, color="tab:orange", alpha=_FIG2_BAND_ALPHA, lw=0, zorder=_Z_BAND)
    for edge in (lo, hi):
        ax.axvline(edge, color="tab:orange", lw=0.8, ls=":", zorder=_Z_BAND)
    # the legend's swatch: the shading with its dotted edge (the span itself is too light to read there)
    ax.fill_between([], [], color="tab:orange", alpha=3 * _FIG2_BAND_ALPHA, ec="tab:orange", ls=":", lw=0.8,
                    zorder=_Z_BAND, label=f"band {band_m[0]:g}–{band_m[1]:g} m")
    ax.set_xlabel("spatial frequency [1/m]")
    ax.set_ylabel("PSD [mm²/(1/m)]")
    top = ax.secondary_xaxis("top", functions=(reciprocal, reciprocal))
    top.set_xlabel("wavelength [m]")
    ax.set_title("Fig. 2: vertical profile PSD")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, frameon=False)
    return save(fig, path)


def fig3_profiles(x, profiles: dict, path) -> Path | Figure:
    """Vertical irregularity profiles (paper Fig. 3).

    Parameters
    ----------
    x : array_like
        Position along the track [m].
    profiles : dict
        label -> profile η [m] at ``x``; plotted in mm.
    """
    fig, axes = plt.subplots(len(profiles), 1, figsize=(7.0, 1.8 + 1.4 * len(profiles)), sharex=True,
                             squeeze=False)
    for ax, (label, eta) in zip(axes[:, 0], profiles.items()):
        ax.plot(x, np.asarray(eta, float) * 1e3, lw=0.7)
        ax.set_ylabel("η [mm]")
        ax.set_title(str(label), fontsize=8)
    axes[-1, 0].set_xlabel("distance x [m]")
    fig.suptitle("Fig. 3: vertical track irregularity profiles")
    return save(fig, path)


def _amplitude_spectrum(t, y):
    """Single-sided amplitude spectrum of an evenly sampled signal (display only)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    dt = float(np.median(np.diff(t)))
    n = y.size
    amp = np.abs(np.fft.rfft(y - y.mean())) * 2.0 / n
    return np.fft.rfftfreq(n, d=dt), amp


_FIG4 = (("fastener_force_N", 1e-3, "fastener force [kN]", "kN"),
         ("scc_stress_Pa", 1e-3, "SCC stress [kPa]", "kPa"),
         ("subgrade_stress_Pa", 1e-3, "subgrade stress [kPa]", "kPa"))


def fig4_histories(histories: dict, fastener: int, path, x_fastener_m: float | None = None) -> Path | Figure:
    """Time histories at one fastener and their spectra, per speed (paper Fig. 4).

    Parameters
    ----------
    histories : dict
        v [km h⁻¹] -> history table (:func:`vtdaf.model.scenario.history_table`).
    fastener : int
        Monitored fastener index ``i`` (columns ``f{i}_...``).
    x_fastener_m : float, optional
        Position of the fastener [m]; the relative distance is x_car − x_fastener. By default the
        car position at the peak subgrade stress is taken as the origin.
    """
    fig, axes = plt.subplots(2, 3, figsize=(11.0, 6.0))
    for v in sorted(histories):
        h = histories[v]
        for k, (suffix, scale, label, unit) in enumerate(_FIG4):
            col = f"f{fastener}_{suffix}"
            if col not in h:
                raise ValueError(f"history for v={v} km/h has no column {col!r}")
            y = h[col].to_numpy(float)
            x0 = x_fastener_m
            if x0 is None:
                x0 = float(h["x_car_m"].iloc[int(np.argmax(h[f"f{fastener}_subgrade_stress_Pa"].to_numpy()))])
            axes[0, k].plot(h["x_car_m"].to_numpy(float) - x0, y * scale, lw=0.8, label=f"{v:g} km/h")
            fr, amp = _amplitude_spectrum(h["t_s"], y * scale)
            axes[1, k].plot(fr[1:], amp[1:], lw=0.8, label=f"{v:g} km/h")
            axes[0, k].set_xlabel("relative distance [m]")
            axes[0, k].set_ylabel(label)
            axes[1, k].set_xlabel("frequency [Hz]")
            axes[1, k].set_ylabel(f"amplitude [{unit}]")
            axes[1, k].set_xscale("log")
    for ax, tag in zip(axes.ravel(), "abcdef"):
        ax.set_title(f"({tag})", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Fig. 4: dynamic response at fastener {fastener}")
    return save(fig, path)


def fig5_longitudinal(x_rel_m, simulated_kPa, static_kPa, path, label_sim="simulated, 150 km/h",
                      eq9_kPa=None) -> Path | Figure:
    """Subgrade stress along the relative distance: simulation, the model's static curve and Eq. 9 (Fig. 5).

    Parameters
    ----------
    x_rel_m : array_like
        Relative distance [m].
    simulated_kPa : array_like or 2-D array
        Simulated stress [kPa]; a 2-D array (curves × x) draws one curve per row.
    static_kPa : array_like
        The model's quasi-static stress at ``x_rel_m`` [kPa] (influence lines of the jointed track).
    eq9_kPa : array_like, optional
        The closed form of paper Eq. 9 (laminated beam on a Winkler foundation) [kPa].
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    sim = np.atleast_2d(np.asarray(simulated_kPa, float))
    for k, row in enumerate(sim):
        ax.plot(x_rel_m, row, color="tab:blue", lw=0.6, alpha=0.5 if sim.shape[0] > 1 else 1.0,
                label=label_sim if k == 0 else None)
    ax.plot(x_rel_m, static_kPa, color="k", lw=1.6, label="static, this model")
    if eq9_kPa is not None:
        ax.plot(x_rel_m, eq9_kPa, color="tab:red", lw=1.2, ls="--", label="static, paper Eq. 9")
    ax.set_xlabel("relative distance [m]")
    ax.set_ylabel("subgrade stress [kPa]")
    ax.set_title("Fig. 5: subgrade stress along the relative distance")
    ax.legend(fontsize=8)
    return save(fig, path)


def fig6_daf_map(daf: pd.DataFrame, path) -> Path | Figure:
    """DAF (Eq. 11) along the track for the front and rear bogie (paper Fig. 6).

    Parameters
    ----------
    daf : DataFrame
        DAF table (columns ``x_m`` [m], ``bogie``, ``daf`` [-]).
    """
    bogies = list(dict.fromkeys(daf["bogie"]))
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(8.0, 5.2), gridspec_kw={"height_ratios": [2, 1]})
    for b in bogies:
        d = daf[daf["bogie"] == b].sort_values("x_m")
        ax0.plot(d["x_m"], d["daf"], lw=0.8, marker=".", ms=2, label=f"{b} bogie")
    ax0.set_xlabel("position x [m]")
    ax0.set_ylabel("DAF φ [-]")
    ax0.legend(fontsize=8)
    piv = daf.pivot_table(index="bogie", columns="x_m", values="daf").reindex(bogies)
    xs = piv.columns.to_numpy(float)
    im = ax1.imshow(piv.to_numpy(), aspect="auto", cmap="viridis",
                    extent=(xs.min(), xs.max(), len(bogies) - 0.5, -0.5))
    ax1.set_yticks(range(len(bogies)), bogies)
    ax1.set_xlabel("position x [m]")
    ax1.set_ylabel("bogie [-]")
    fig.colorbar(im, ax=ax1, label="DAF φ [-]")
    keys = daf[["v_kmh", "lam"]].drop_duplicates()
    tag = ", ".join(f"v = {r.v_kmh:g} km/h, λ = {r.lam:g}" for r in keys.itertuples()) if len(keys) == 1 else ""
    fig.suptitle(f"Fig. 6: DAF along the track {tag}".strip())
    return save(fig, path)


def fig7_histogram(daf_values, fit_row: pd.Series, path) -> Path | Figure:
    """Histogram and ECDF of one DAF sample with the Gumbel and normal fits (paper Fig. 7).

    Parameters
    ----------
    daf_values : array_like
        DAF sample φ [-].
    fit_row : Series
        The :func:`vtdaf.stats.study.fit_scenario` row (``gumbel_lsq_mu``, ``gumbel_lsq_beta``,
        ``normal_mean``, ``normal_sd``).
    """
    from scipy import stats  # only the normal pdf/cdf for drawing

    x = np.asarray(daf_values, float)
    xs, F = extremes.ecdf(x)
    mu, beta = float(fit_row["gumbel_lsq_mu"]), float(fit_row["gumbel_lsq_beta"])
    m, s = float(fit_row["normal_mean"]), float(fit_row["normal_sd"])
    grid = np.linspace(x.min() - 0.1 * np.ptp(x), x.max() + 0.1 * np.ptp(x), 400)
    z = (grid - mu) / beta
    g_pdf = np.exp(-z - np.exp(-z)) / beta
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    a0.hist(x, bins="auto", density=True, color="0.8", edgecolor="0.5", label="sample")
    a0.plot(grid, g_pdf, "tab:red", label=f"Gumbel μ = {mu:.4f}, β = {beta:.4f}")
    a0.plot(grid, stats.norm.pdf(grid, m, s), "tab:blue", ls="--", label="normal")
    a0.set_xlabel("DAF φ [-]")
    a0.set_ylabel("probability density [-]")
    a0.legend(fontsize=7)
    a1.step(xs, F, where="post", color="k", lw=0.8, label="ECDF")
    a1.plot(grid, extremes.gumbel_cdf(grid, mu, beta), "tab:red", label="Gumbel")
    a1.plot(grid, stats.norm.cdf(grid, m, s), "tab:blue", ls="--", label="normal")
    a1.set_xlabel("DAF φ [-]")
    a1.set_ylabel("cumulative probability [-]")
    a1.legend(fontsize=7)
    tag = ""
    if {"v_kmh", "lam"} <= set(fit_row.index):
        tag = f" (v = {float(fit_row['v_kmh']):g} km/h, λ = {float(fit_row['lam']):g}, n = {x.size})"
    fig.suptitle("Fig. 7: empirical distribution of the DAF" + tag)
    return save(fig, path)


def _level_format(levels) -> FormatStrFormatter:
    """Labels of contour levels: the decimals of the level step (0.03 -> 2, 0.005 -> 3), so that adjacent
    labels differ and carry no more digits than the step resolves."""
    step = float(np.min(np.diff(levels))) if len(levels) > 1 else 0.0
    decimals = int(np.clip(-np.floor(np.log10(step)), 0, 6)) if step > 0 else 3
    return FormatStrFormatter(f"%.{decimals}f")


def _luminance(rgba) -> float:
    """Relative luminance of an RGB(A) colour, 0 (black) ... 1 (white) (sRGB weights, no gamma)."""
    r, g, b = rgba[:3]
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def _label_positions(lines, levels, xlim, ylim, min_depth: float = 0.05):
    """For each of ``levels`` that ``lines`` draws, the vertex of its line farthest from the edges of the box
    ``xlim`` × ``ylim`` (as a fraction of the box), where a label is whole; levels whose line runs closer than
    ``min_depth`` to the edges everywhere get none.  Returns (levels, positions)."""
    (x0, x1), (y0, y1) = xlim, ylim
    kept, where = [], []
    for level in levels:
        vertices = lines.get_paths()[int(np.argmin(np.abs(lines.levels - level)))].vertices
        if not len(vertices):
            continue
        u, w = (vertices[:, 0] - x0) / (x1 - x0), (vertices[:, 1] - y0) / (y1 - y0)
        depth = np.minimum.reduce([u, 1.0 - u, w, 1.0 - w])
        best = int(np.argmax(depth))
        if depth[best] >= min_depth:
            kept.append(level)
            where.append((float(vertices[best, 0]), float(vertices[best, 1])))
    return kept, where


def fig8_9_contours(grid: pd.DataFrame, which: str, boundary, path) -> Path | Figure:
    """μ (Fig. 8) or β (Fig. 9) over (v, λ): (a) the general view, the surface in 3-D, and (b) the top view,
    its contours, each with the Eq. 13/14 boundary (where μ = 1.01 or β = 0.01).

    Parameters
    ----------
    grid : DataFrame
        :func:`vtdaf.stats.study.parameter_grid` (``v_kmh`` [km h⁻¹], ``lam`` [-], ``mu``, ``beta`` [-]).
    which : {"mu", "beta"}
    boundary : (a, b, c) or object with attributes a, b, c, optional
        Boundary λ = a·exp(−v/b) + c (b in km h⁻¹); None draws none.
    """
    if which not in ("mu", "beta"):
        raise ValueError(f"which must be 'mu' or 'beta', got {which!r}")
    t = grid.pivot(index="lam", columns="v_kmh", values=which).sort_index().sort_index(axis=1)
    V, L = np.meshgrid(t.columns.to_numpy(float), t.index.to_numpy(float))
    z = t.to_numpy()
    name = "location μ" if which == "mu" else "scale β"
    fig = plt.figure(figsize=(12.0, 4.8))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax = fig.add_subplot(1, 2, 2)
    cs = ax.contourf(V, L, z, levels=14, cmap="viridis")
    # (a) the general view: the same levels and colours as the top view
    ax3.plot_surface(V, L, z, cmap=cs.cmap, norm=cs.norm, edgecolor="k", linewidth=0.2, alpha=0.95)
    ax3.set_xlabel("speed v [km/h]", fontsize=8)
    ax3.set_ylabel("λ [-]", fontsize=8)
    ax3.set_zlabel(f"{name} [-]", fontsize=8)
    ax3.tick_params(labelsize=7)
    ax3.view_init(elev=28, azim=-125)
    ax3.set_title("(a) general view", fontsize=9)
    lines = ax.contour(V, L, z, levels=cs.levels, colors="k", linewidths=0.4)
    fig.colorbar(cs, ax=ax, label=f"{name} [-]")
    # every other line carries its value, in as many decimals as the level step needs (2-3 significant digits),
    # white on the dark fills and black on the light ones, at the point of the line deepest inside the axes
    labelled, spots = _label_positions(lines, lines.levels[1::2], (V.min(), V.max()), (L.min(), L.max()))
    if labelled:
        ink = ["w" if _luminance(cs.cmap(cs.norm(level))) < 0.45 else "k" for level in labelled]
        ax.clabel(lines, labelled, inline=True, fontsize=7, fmt=_level_format(cs.levels), colors=ink, manual=spots)
    if boundary is not None:
        a, b, c = (boundary.a, boundary.b, boundary.c) if hasattr(boundary, "a") else tuple(boundary)
        vv = np.linspace(V.min(), V.max(), 300)
        ll = pc.boundary_lambda(vv, a, b, c)
        m = (ll >= L.min()) & (ll <= L.max())
        eq = "Eq. 13, μ = 1.01" if which == "mu" else "Eq. 14, β = 0.01"
        outside = "" if m.any() else ": outside the plotted (v, λ)"
        ax.plot(vv[m], ll[m], "r-", lw=1.8, label=f"boundary ({eq}){outside}")
        ax3.plot(vv[m], ll[m], np.full(int(m.sum()), 1.01 if which == "mu" else 0.01), "r-", lw=1.8)
        # below the axes, where it covers no contour
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    ax.set_xlabel("speed v [km/h]")
    ax.set_ylabel("cumulative probability λ [-]")
    ax.set_title("(b) top view", fontsize=9)
    fig.suptitle(("Fig. 8: location parameter μ" if which == "mu" else "Fig. 9: scale parameter β") + " over (v, λ)",
                 fontsize=10)
    return save(fig, path)


_PARAMETERS = (("mu", "location μ", "a"), ("beta", "scale β", "b"))


def fig10_parameters_speed(grid: pd.DataFrame, path, band: pd.DataFrame | None = None) -> Path | Figure:
    """μ (a) and β (b) against speed per λ (paper Fig. 10), each from the exact v = 0 point (μ = 1, β = 0).

    Parameters
    ----------
    grid : DataFrame
        Parameter grid (``v_kmh`` [km h⁻¹], ``lam`` [-], ``mu``, ``beta`` [-]).
    band : DataFrame, optional
        The :func:`vtdaf.stats.scatter.scatter_table` (``v_kmh``, ``lam``, ``mu_lo``, ``mu_hi``, ``beta_lo``,
        ``beta_hi``, ``level``): its bootstrap interval is shaded per λ in both panels, pinned to zero width
        at v = 0. Without it the figure is as before.
    """
    lams = sorted(grid["lam"].unique())
    colors = lam_colors(lams)
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.4))
    for ax, (which, name, tag) in zip(axes, _PARAMETERS):
        for lam in lams:
            g = grid[grid["lam"] == lam].sort_values("v_kmh")
            v0 = np.r_[0.0, g["v_kmh"].to_numpy(float)]
            y0 = np.r_[1.0 if which == "mu" else 0.0, g[which].to_numpy(float)]
            ax.plot(v0, y0, marker="o", ms=3, lw=0.8, color=colors[lam], label=f"λ = {lam:g}")
            if band is not None:
                _shade(ax, band[band["lam"] == lam], "v_kmh", which, colors[lam], (0.0, y0[0]))
        ax.set_xlabel("speed v [km/h]")
        ax.set_ylabel(f"{name} [-]")
        ax.set_title(f"({tag}) {name.split()[0]} parameter", fontsize=9)
    if band is not None:
        axes[0].fill_between([], [], color="0.6", alpha=_BAND_ALPHA, lw=0, label=_band_label(band))
    axes[0].legend(fontsize=6, ncol=2, loc="upper left")
    fig.suptitle("Fig. 10: Gumbel parameters of the DAF against speed", fontsize=10)
    return save(fig, path)


def fig11_indices_speed(indices: pd.DataFrame, coef: pc.PredictorCoefficients, path) -> Path | Figure:
    """The speed indices I_μv (a, Eq. 15) and I_βv (b, Eq. 16) per λ with the fits of the forms of Eqs. 17
    and 18 (paper Fig. 11).

    Parameters
    ----------
    indices : DataFrame
        :func:`vtdaf.stats.normalisation.normalisation` indices (``v_kmh`` [km h⁻¹], ``lam``, ``I_mu_v``,
        ``I_beta_v`` [-]).
    coef : PredictorCoefficients
        For the fitted Eq. 17/18 lines.
    """
    lams = sorted(indices["lam"].unique())
    colors = lam_colors(lams)
    vv = np.linspace(0.0, float(indices["v_kmh"].max()), 501)
    fits = (("I_mu_v", "I_μv", "Eq. 17", "location",
             pc.piecewise_linear(vv, coef.mu_v_breakpoints, coef.mu_v_slopes, coef.mu_v_intercepts)),
            ("I_beta_v", "I_βv", "Eq. 18", "scale",
             pc.piecewise_linear(vv, coef.beta_v_breakpoints, coef.beta_v_slopes, coef.beta_v_intercepts)))
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.4))
    for ax, (col, sym, eq, name, line), tag in zip(axes, fits, "ab"):
        for lam in lams:
            i = indices[indices["lam"] == lam].sort_values("v_kmh")
            ax.plot(i["v_kmh"], i[col], "o", ms=3, color=colors[lam], label=f"λ = {lam:g}")
        ax.plot(vv, line, "k-", lw=1.5, label=f"fit, form of {eq}")
        ax.set_xlabel("speed v [km/h]")
        ax.set_ylabel(f"{name}-speed index {sym} [-]")
        ax.set_title(f"({tag}) {name} parameter", fontsize=9)
        ax.legend(fontsize=6, ncol=2, loc="upper left")
    fig.suptitle("Fig. 11: the Gumbel parameters normalised with respect to speed (Eqs. 15-16)", fontsize=10)
    return save(fig, path)


def fig12_lambda(grid: pd.DataFrame, indices: pd.DataFrame, coef: pc.PredictorCoefficients, path,
                 v_min_fit: float = 100.0, band: pd.DataFrame | None = None) -> Path | Figure:
    """μ, I_μλ, β, I_βλ against λ per speed with the Eq. 21/22 curves (paper Fig. 12).

    Indices are drawn for v > ``v_min_fit`` [km h⁻¹], the points the fits use. With ``band`` (the
    :func:`vtdaf.stats.scatter.scatter_table`) the bootstrap intervals of μ and β are shaded per speed in
    panels (a) and (c); without it the figure is as before.
    """
    speeds = sorted(grid["v_kmh"].unique())
    cmap = plt.get_cmap("plasma")
    colors = {v: cmap(k / max(len(speeds) - 1, 1)) for k, v in enumerate(speeds)}
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.5))
    for v in speeds:
        g = grid[grid["v_kmh"] == v].sort_values("lam")
        axes[0, 0].plot(g["lam"], g["mu"], marker="o", ms=3, lw=0.8, color=colors[v], label=f"{v:g} km/h")
        axes[1, 0].plot(g["lam"], g["beta"], marker="o", ms=3, lw=0.8, color=colors[v])
        if band is not None:
            b = band[band["v_kmh"] == v]
            _shade(axes[0, 0], b, "lam", "mu", colors[v])
            _shade(axes[1, 0], b, "lam", "beta", colors[v])
        if v > v_min_fit:
            i = indices[indices["v_kmh"] == v]
            axes[0, 1].plot(i["lam"], i["I_mu_lam"], "o", ms=3, color=colors[v])
            axes[1, 1].plot(i["lam"], i["I_beta_lam"], "o", ms=3, color=colors[v])
    ll = np.linspace(0.0, 0.99, 300)
    axes[0, 1].plot(ll, pc.linear_exponential(ll, coef.mu_lam_a, coef.mu_lam_b, coef.mu_lam_c, coef.lam_mid),
                    "k-", lw=1.5, label="fit, form of Eq. 21")
    axes[1, 1].plot(ll, pc.cubic_through_origin(ll, coef.beta_lam_c1, coef.beta_lam_c2, coef.beta_lam_c3),
                    "k-", lw=1.5, label="fit, form of Eq. 22")
    labels = (("location μ [-]", "(a) location parameter"), ("index I_μλ [-]", "(b) location-irregularity index"),
              ("scale β [-]", "(c) scale parameter"), ("index I_βλ [-]", "(d) scale-irregularity index"))
    for ax, (yl, tl) in zip((axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]), labels):
        ax.set_xlabel("cumulative probability λ [-]")
        ax.set_ylabel(yl)
        ax.set_title(tl, fontsize=9)
    if band is not None:
        axes[0, 0].fill_between([], [], color="0.6", alpha=_BAND_ALPHA, lw=0, label=_band_label(band))
    axes[0, 0].legend(fontsize=6, ncol=2)
    axes[0, 1].legend(fontsize=8)
    axes[1, 1].legend(fontsize=8)
    fig.suptitle("Fig. 12: Gumbel parameters and their irregularity indices against λ")
    return save(fig, path)


_BAND_ALPHA = 0.18


def _shade(ax, band: pd.DataFrame, x: str, which: str, color, anchor: tuple[float, float] | None = None) -> None:
    """Shade ``band``'s ``{which}_lo`` … ``{which}_hi`` against column ``x``; ``anchor`` (x, y) adds an exact
    point of zero width (v = 0: μ = 1, β = 0)."""
    b = band.sort_values(x)
    xs, lo, hi = (b[c].to_numpy(float) for c in (x, f"{which}_lo", f"{which}_hi"))
    if anchor is not None:
        xs, lo, hi = np.r_[anchor[0], xs], np.r_[anchor[1], lo], np.r_[anchor[1], hi]
    ax.fill_between(xs, lo, hi, color=color, alpha=_BAND_ALPHA, lw=0)


def _band_label(band: pd.DataFrame) -> str:
    level = float(band["level"].iloc[0]) if "level" in band and len(band) else 0.95
    methods = sorted(set(band["method"])) if "method" in band else []
    by = {"seeds": "seeds", "fastener_blocks": "fastener blocks"}
    return f"{level:.0%} bootstrap ({', '.join(by.get(m, m) for m in methods) or 'resampled'})"


def fig13_cdfs(coef: pc.PredictorCoefficients, v: float, path,
               intervals=((0.25, 0.5), (0.5, 0.75), (0.75, 1.0))) -> Path | Figure:
    """CDFs of the DAF at speed v: total probability (Eq. 26), λ intervals (Eq. 27) and λ = 0.632.

    Parameters
    ----------
    coef : PredictorCoefficients
    v : float
        Speed [km h⁻¹].
    """
    mu_mid = float(pc.predict_mu(v, coef.lam_mid, coef))
    beta_mid = float(pc.predict_beta(v, coef.lam_mid, coef))
    hi = float(pdist.phi(v, 0.99, 0.999, coef))
    x = np.linspace(1.0, max(hi, mu_mid + 0.1), 400)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(x, pdist.conditional_cdf(x, v, 0.0, 1.0, coef), "k-", lw=2.0, label="total probability, λ in [0, 1)")
    for a, b in intervals:
        ax.plot(x, pdist.conditional_cdf(x, v, a, b, coef), lw=1.2, label=f"λ in [{a:g}, {b:g})")
    ax.plot(x, extremes.gumbel_cdf(x, mu_mid, beta_mid), "k--", lw=1.2, label=f"λ = {coef.lam_mid:g}")
    ax.set_xlabel("DAF φ [-]")
    ax.set_ylabel("non-exceedance probability p [-]")
    ax.set_ylim(0.0, 1.0)
    ax.set_title(f"Fig. 13: CDFs of the DAF at {v:g} km/h")
    ax.legend(fontsize=8)
    return save(fig, path)


def fig_empirical_comparison(fitted: pc.PredictorCoefficients, path, paper: pc.PredictorCoefficients | None = None,
                             points=((0.632, 0.75), (0.632, 0.95), (0.99, 0.75), (0.99, 0.95)),
                             v_max_kmh: float = 500.0) -> Path | Figure:
    """Design DAFs φ(v, λ, p) (Eq. 25) over 0 ... v_max beside the empirical speed factors of
    :mod:`vtdaf.inspection.empirical` (Eisenmann within its 0-200 km/h range; the Chinese design values at 300 km/h).

    Parameters
    ----------
    fitted : PredictorCoefficients
        The workflow's fit (solid lines).
    paper : PredictorCoefficients, optional
        The paper's coefficients, drawn thin and dotted for reference.
    points : sequence of (λ, p)
        The design points drawn.
    """
    from vtdaf.inspection import empirical as emp

    v = np.linspace(0.0, v_max_kmh, 251)
    fig, ax = plt.subplots(figsize=(7.2, 4.8))
    colors = plt.get_cmap("tab10")
    for i, (lam, p) in enumerate(points):
        ax.plot(v, pdist.phi(v, lam, p, fitted), "-", color=colors(i), lw=1.8, label=f"vtdaf, λ = {lam:g}, p = {p:g}")
        if paper is not None:
            ax.plot(v, pdist.phi(v, lam, p, paper), ":", color=colors(i), lw=1.0)
    ve = np.linspace(0.0, emp.EISENMANN_V_MAX_KMH, 101)
    for t, cond, style in ((1, "very good", "--"), (2, "very good", "-."), (2, "good", (0, (6, 2, 1, 2, 1, 2)))):
        delta = emp.EISENMANN_DELTA[cond]
        ax.plot(ve, emp.eisenmann_daf(ve, t, delta), color="0.35", ls=style, lw=1.2,
                label=f"Eisenmann, t = {t} ({100 * emp.EISENMANN_T[t]:.1f} %), δ = {delta:g} ({cond})")
    for k, (vc, daf, (lam, p)) in enumerate(SEC43_CHINESE_DESIGN_VALUES):
        ax.plot([vc], [daf], "ks", ms=6, label="Chinese design values [6] (paper Sec. 4.3)" if k == 0 else None)
        ax.annotate(f"{daf:g} (vs λ = {lam:g}, p = {p:g})", (vc, daf), textcoords="offset points", xytext=(6, -10),
                    fontsize=7)
    if paper is not None:
        ax.plot([], [], "k:", lw=1.0, label="dotted: paper's coefficients")
    ax.set_xlabel("train speed v [km/h]")
    ax.set_ylabel("dynamic amplification factor [-]")
    ax.set_xlim(0.0, v_max_kmh)
    ax.set_title("Design DAF (Eq. 25) and empirical speed factors")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return save(fig, path)


def fig_surface_speed(cells: pd.DataFrame, path, lams=(0.25, 0.632, 0.99),
                      coef: pc.PredictorCoefficients | None = None, label: str = "") -> Path | Figure:
    """μ(v) and β(v) of this run (seed mean ± seed s.d., :func:`vtdaf.stats.fidelity.surface_cells`) beside the
    paper's Eqs. 23-24 (its printed coefficients, or ``coef``) for each λ of ``lams`` that the cells hold."""
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.2))
    v_line = np.linspace(0.0, 500.0, 251)
    held = [lam for lam in lams if np.isclose(cells["lam"], lam).any()]
    colors = lam_colors(held)
    for ax, q, sym in ((axes[0], "mu", "\u03bc"), (axes[1], "beta", "\u03b2")):
        for lam in held:
            c = cells[np.isclose(cells["lam"], lam)].sort_values("v_kmh")
            paper = pc.predict_mu(v_line, lam, coef) if q == "mu" else pc.predict_beta(v_line, lam, coef)
            ax.plot(v_line, paper, color=colors[lam], lw=1.2, ls="--")
            sd = c[f"{q}_sd"].fillna(0.0).to_numpy()
            ax.fill_between(c["v_kmh"], c[q] - sd, c[q] + sd, color=colors[lam], alpha=0.25, lw=0)
            ax.plot(c["v_kmh"], c[q], "o-", color=colors[lam], ms=4, label=f"\u03bb = {lam:g}")
        ax.set_xlabel("train speed v [km/h]")
        ax.set_ylabel(f"Gumbel {'location' if q == 'mu' else 'scale'} {sym} [-]")
        ax.set_xlim(0.0, 510.0)
        ax.grid(alpha=0.3)
    n = int(cells["n_seeds"].max()) if len(cells) else 0
    axes[0].plot([], [], "k--", lw=1.2, label="paper Eqs. 23-24")
    axes[0].plot([], [], "ko-", ms=4, label=f"vtdaf, mean of {n} seed(s) (band: \u00b1 seed s.d.)")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle("The (v, \u03bb) surface against the paper's predictor" + (f" ({label})" if label else ""), fontsize=10)
    return save(fig, path)
