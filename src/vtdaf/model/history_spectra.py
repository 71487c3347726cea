"""The spectra of a run's monitored histories: the amplitude spectrum of the subgrade stress under a
fastener (one passage) and the Welch spectrum of the leading wheel's force (a stationary record), as tables.

They hold what the frozen car of :mod:`vtdaf.model.frequency_response` leaves out (the motion of the loads
over the track); :mod:`vtdaf.model.diagnosis` sets them beside its transfer.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vtdaf import tables
from vtdaf.model.frequency_response import F_MAX_HZ

#: Welch segment of the wheel-force spectra [s]: 1 Hz resolution, several averages over a 220 m run.
WELCH_SEGMENT_S = 1.0


def amplitude_spectrum(t_s, y) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of an evenly sampled signal, linear trend removed.

    Returns frequencies [Hz] and amplitudes in the unit of ``y``: a sinusoid of amplitude A on a bin
    gives A (the mean bin carries the mean of the detrended signal, zero).
    """
    from scipy.signal import detrend

    t, y = np.asarray(t_s, float), np.asarray(y, float)
    if t.size < 4:
        raise ValueError("amplitude_spectrum: need at least 4 samples")
    dt = float(np.median(np.diff(t)))
    amp = np.abs(np.fft.rfft(detrend(y))) * 2.0 / y.size
    amp[0] *= 0.5
    return np.fft.rfftfreq(y.size, d=dt), amp


def welch_amplitude(t_s, y, segment_s: float = WELCH_SEGMENT_S) -> tuple[np.ndarray, np.ndarray]:
    """Welch-averaged one-sided amplitude spectrum (Hann windows of ``segment_s`` [s], half overlap, linear
    detrend per segment): ``sqrt(2 x power spectrum)``, so a sinusoid of amplitude A reads A."""
    from scipy.signal import welch

    t, y = np.asarray(t_s, float), np.asarray(y, float)
    dt = float(np.median(np.diff(t)))
    nper = int(min(y.size, max(8, round(segment_s / dt))))
    f, p = welch(y, fs=1.0 / dt, nperseg=nper, detrend="linear", scaling="spectrum")
    return f, np.sqrt(2.0 * p)



def history_spectra(history: pd.DataFrame, f_max_hz: float = F_MAX_HZ) -> pd.DataFrame:
    """Spectra of one run's monitored history table (:func:`vtdaf.model.scenario.history_table`), up to
    ``f_max_hz`` [Hz]: signal ``subgrade_stress``, the amplitude spectrum of the subgrade stress under the
    first monitored fastener (``fastener``; one passage, so one FFT of the whole record), and signal
    ``wheel1_force``, the Welch spectrum of the leading wheel's force (a stationary record).  One row per
    signal and frequency; each signal's amplitude in its own column (the other NaN)."""
    from vtdaf.model.naming import monitored_fasteners

    mon = monitored_fasteners(history)
    if not mon:
        raise ValueError("history table has no monitored fastener (no f<i>_... columns)")
    t = history["t_s"].to_numpy(float)
    keys = {"v_kmh": float(history["v_kmh"].iloc[0]), "lam": float(history["lam"].iloc[0]),
            "seed": np.int64(history["seed"].iloc[0]), "fastener": np.int64(mon[0])}
    out = []
    for signal, col, spectrum, unit_col in (
            ("subgrade_stress", f"f{mon[0]}_subgrade_stress_Pa", amplitude_spectrum, "stress_amplitude_kPa"),
            ("wheel1_force", "wheel1_force_N", welch_amplitude, "force_amplitude_kN")):
        f, a = spectrum(t, history[col].to_numpy(float) * 1e-3)
        keep = (f > 0) & (f <= f_max_hz)
        df = pd.DataFrame({**keys, "signal": signal, "f_Hz": f[keep], "stress_amplitude_kPa": np.nan,
                           "force_amplitude_kN": np.nan})
        df[unit_col] = a[keep]
        out.append(df)
    return pd.concat(out, ignore_index=True)[list(tables.DIAGNOSIS_SPECTRA.columns)]


def spectra_table(histories) -> pd.DataFrame:
    """:func:`history_spectra` of each history table of ``histories``, one table (columns
    :data:`vtdaf.tables.DIAGNOSIS_SPECTRA`; empty without a history).  ``histories`` may be a generator that reads each table
    when its turn comes, so that one history at a time is in memory."""
    parts = [history_spectra(h) for h in histories]
    if not parts:
        return pd.DataFrame({k: pd.Series(dtype=object if k == "signal" else float) for k in tables.DIAGNOSIS_SPECTRA.columns})
    return pd.concat(parts, ignore_index=True)
