"""Which wavelengths and frequencies make the DAF: the variance weights of the irregularity's wavelengths and the
model's transfer, spectra and resonances (the workflow's diagnosis rules)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from vtdaf.figures.common import save

if TYPE_CHECKING:  # the figures take DataFrames but call no pandas: a job that draws from columns needs none
    import pandas as pd


def fig_daf_wavelengths(weights: pd.DataFrame, path, car_band_m=(1.5, 42.0)) -> Path | Figure:
    """The share of the dynamic stress variance each octave of wavelength carries (:mod:`vtdaf.model.daf_wavelengths`),
    one line per speed, against the octave's wavelengths [m]; left, the share per octave, right, the share of
    all waves shorter than a wavelength.  A recording car's band ``car_band_m`` [m] is shaded."""
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.2))
    speeds = sorted(weights["v_kmh"].unique())
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(speeds), 1)))
    for v, color in zip(speeds, colors):
        w = weights[weights["v_kmh"] == v]
        centre = np.sqrt(w["wavelength_min_m"] * w["wavelength_max_m"])
        axes[0].semilogx(centre, w["weight"], "o-", color=color, ms=3, lw=1.2, label=f"{v:g} km/h")
        axes[1].semilogx(w["wavelength_max_m"], w["cumulative_from_short"], "-", color=color, lw=1.2)
    for ax in axes:
        ax.axvspan(*car_band_m, color="tab:orange", alpha=0.10, lw=0)
        ax.set_xlabel("wavelength [m]")
        ax.grid(alpha=0.3, which="both", lw=0.4)
    axes[0].set_ylabel("share of the dynamic stress variance per octave [-]")
    axes[1].set_ylabel("share of the waves shorter than the wavelength [-]")
    axes[1].set_ylim(0.0, 1.02)
    axes[0].legend(fontsize=7, ncol=2)
    axes[0].text(0.02, 0.97, f"shaded: a recording car's {car_band_m[0]:g}-{car_band_m[1]:g} m",
                 transform=axes[0].transAxes, fontsize=7, va="top")
    fig.suptitle("Which wavelengths make the dynamic foundation stress (first order, standing car)", fontsize=10)
    return save(fig, path)


_PASSING_STYLE = {"fastener_passing": ("C3", "fastener passing v/l_s"), "slab_passing": ("C2", "slab passing"),
                  "base_passing": ("C1", "base passing"), "wheelbase_passing": ("C4", "wheelbase v/(2 L_t)")}


def fig_diagnosis(transfer: pd.DataFrame, spectra: pd.DataFrame, frequencies: pd.DataFrame, path,
                  f_range_hz=None) -> Path | Figure:
    """Which frequencies make the foundation stress, one row per speed (:mod:`vtdaf.model.diagnosis`).

    Columns: the amplitude spectrum of the subgrade stress under the monitored fastener [kPa], the Welch
    spectrum of the leading wheel's force [kN], and the moving-roughness transfer ``|H|`` from irregularity
    to stress [kPa/mm] with the wheel-force transfer [kN/mm].  Natural frequencies (vehicle dotted, track
    dashed) are marked in every panel, the passing frequencies of the row's speed dash-dotted, and the
    band the irregularity excites at that speed is shaded.

    Parameters
    ----------
    transfer, spectra, frequencies : DataFrame
        :func:`vtdaf.model.diagnosis.diagnosis_tables` (their columns: :data:`vtdaf.tables.DIAGNOSIS_TRANSFER` etc.).
    f_range_hz : (float, float), optional
        Frequency axis [Hz]; by default the frequencies of ``transfer``.
    """
    speeds = sorted(transfer["v_kmh"].unique())
    fig, axes = plt.subplots(len(speeds), 3, figsize=(13.0, 2.3 + 2.2 * len(speeds)), squeeze=False,
                             sharex=True)
    fixed = frequencies[frequencies["v_kmh"].isna()]
    lo_f, hi_f = (transfer["f_Hz"].min(), transfer["f_Hz"].max()) if f_range_hz is None else f_range_hz
    for row, v in zip(axes, speeds):
        own = frequencies[frequencies["v_kmh"] == v]
        band = own.set_index("name")["f_Hz"]
        sp = spectra[spectra["v_kmh"] == v]
        stress = sp[sp["stress_amplitude_kPa"].notna()]
        force = sp[sp["force_amplitude_kN"].notna()]
        tr = transfer[transfer["v_kmh"] == v].sort_values("f_Hz")
        # the stress of one passage spans many decades (its pulse), the wheel force a few
        for ax, df, col, label, decades in ((row[0], stress, "stress_amplitude_kPa", "stress amplitude [kPa]", 5),
                                            (row[1], force, "force_amplitude_kN", "wheel-1 force amplitude [kN]", 3)):
            ok = (df["f_Hz"] >= lo_f) & (df["f_Hz"] <= hi_f) & (df[col] > 0)
            if ok.any():
                ax.loglog(df.loc[ok, "f_Hz"], df.loc[ok, col], color="0.2", lw=0.7)
                ax.set_ylim(bottom=10.0 ** -decades * df.loc[ok, col].max())
            else:
                ax.set_yscale("log")
                ax.text(0.5, 0.5, "no history at this speed", transform=ax.transAxes, ha="center", fontsize=8)
            ax.set_ylabel(label)
        row[2].loglog(tr["f_Hz"], tr["stress_transfer_kPa_mm"], color="C0", lw=1.2, label="|H| stress [kPa/mm]")
        twin = row[2].twinx()
        twin.loglog(tr["f_Hz"], tr["wheel_force_transfer_kN_mm"], color="C5", lw=0.9, ls="--",
                    label="wheel-1 force [kN/mm]")
        twin.set_ylabel("wheel-force transfer [kN/mm]", color="C5", fontsize=8)
        row[2].set_ylabel("stress transfer |H| [kPa/mm]", color="C0")
        for ax in row:
            if "band_low" in band and "band_high" in band:
                ax.axvspan(max(band["band_low"], lo_f), min(band["band_high"], hi_f), color="tab:orange",
                           alpha=0.10, lw=0)
            for r in fixed.itertuples():
                ax.axvline(r.f_Hz, color="0.45", lw=0.7, ls=":" if r.kind == "vehicle" else "--")
            for r in own[own["kind"] == "passing"].itertuples():
                if lo_f <= r.f_Hz <= hi_f:
                    ax.axvline(r.f_Hz, color=_PASSING_STYLE.get(r.name, ("k", ""))[0], lw=0.9, ls="-.")
            ax.set_xlim(lo_f, hi_f)
            ax.grid(alpha=0.25, which="both", lw=0.4)
        row[0].set_title(f"{v:g} km/h: subgrade stress spectrum", fontsize=9)
        row[1].set_title(f"{v:g} km/h: wheel-1 force (Welch)", fontsize=9)
        row[2].set_title(f"{v:g} km/h: transfer from irregularity", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    # the natural frequencies named once, along the top of the first row
    top = axes[0, 0]
    for r in fixed.itertuples():
        if lo_f <= r.f_Hz <= hi_f:
            top.text(r.f_Hz, 1.0, f" {r.name.replace('_', ' ')} {r.f_Hz:.3g} Hz", transform=top.get_xaxis_transform(),
                     rotation=90, va="top", ha="right", fontsize=6, color="0.3")
    handles = [plt.Line2D([], [], color=c, ls="-.", lw=0.9, label=lab) for c, lab in _PASSING_STYLE.values()]
    handles += [plt.Line2D([], [], color="0.45", ls=":", lw=0.7, label="vehicle modes (rigid track)"),
                plt.Line2D([], [], color="0.45", ls="--", lw=0.7, label="wheelset-on-track, foundation"),
                plt.Rectangle((0, 0), 1, 1, color="tab:orange", alpha=0.2, label="band excited by the irregularity")]
    axes[-1, 1].legend(handles=handles, loc="lower left", fontsize=6, framealpha=0.85)
    fig.suptitle("Which frequencies make the foundation stress", fontsize=11)
    return save(fig, path)
