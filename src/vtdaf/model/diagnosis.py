"""Which frequencies make the foundation stress: the frequency diagnosis's tables.

The transfer of :mod:`vtdaf.model.frequency_response` as a table at each speed, the natural and passing
frequencies and the band the irregularity excites at each speed (:func:`characteristic_frequencies`), and
the spectra of the monitored histories the workflow writes (:mod:`vtdaf.model.history_spectra`): the
workflow's stage, :func:`frequency_tables` and :func:`diagnosis_tables`.  Nothing here plots
(:func:`vtdaf.figures.diagnosis.fig_diagnosis` draws the tables).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vtdaf.model.frequency_response import (Receptances, TrackDynamics, frequency_grid, profile_transfer,
                                            receptances)
from vtdaf.model.history_spectra import spectra_table
from vtdaf.model.irregularity import spectrum_options
from vtdaf.model.naming import DIAGNOSIS_SPEEDS_KMH
from vtdaf.model.params import ModelConfig
from vtdaf.model.prepared import KMH
from vtdaf.model.vehicle import uncoupled_frequencies_hz

# The diagnosis's speeds and sample live in vtdaf.model.naming, which the workflow reads without this module's
# numerics (numba, scipy, pandas: a second of every Snakemake start).


# =========================================================================== the transfer at each speed



def transfer_table(rec: Receptances, speeds_kmh, band_m: tuple[float, float]) -> pd.DataFrame:
    """Tidy table of :func:`vtdaf.model.frequency_response.profile_transfer` for every speed [km/h] (one row
    per speed and frequency); ``in_band`` marks wavelengths inside ``band_m`` = (shortest, longest) [m]."""
    rows = []
    for v in speeds_kmh:
        h_s, h_p = profile_transfer(rec, float(v))
        wl = float(v) * KMH / rec.f_hz
        rows.append(pd.DataFrame({
            "v_kmh": np.full(rec.f_hz.size, float(v)), "f_Hz": rec.f_hz, "wavelength_m": wl,
            "stress_transfer_kPa_mm": np.abs(h_s) * 1e-6, "stress_phase_rad": np.angle(h_s),
            "wheel_force_transfer_kN_mm": np.abs(h_p) * 1e-6, "wheel_force_phase_rad": np.angle(h_p),
            "in_band": (wl >= band_m[0]) & (wl <= band_m[1])}))
    return pd.concat(rows, ignore_index=True)


# =========================================================================== characteristic frequencies


def irregularity_band_m(ir) -> tuple[float, float]:
    """(shortest, longest) wavelength [m] of a config's ``irregularity`` section; ``wavelength_min_m = 0``
    (Table 3's last segment open) is the shortest wavelength the sampling carries (the band the runs'
    profiles are generated with, :func:`vtdaf.model.irregularity.spectrum_options`)."""
    opts = spectrum_options(ir)
    return opts["wavelength_min_m"], opts["wavelength_max_m"]


def _peak(f: np.ndarray, y: np.ndarray, refine) -> float:
    """Frequency [Hz] of the largest local maximum of ``|y|`` inside the grid, refined by ``refine(f_lo, f_hi)``
    (which returns (f, ``|y|``) on a finer grid between the neighbours); NaN when ``|y|`` has no interior maximum."""
    a = np.abs(y)
    inner = np.flatnonzero((a[1:-1] >= a[:-2]) & (a[1:-1] >= a[2:])) + 1
    if inner.size == 0:
        return float("nan")
    m = inner[np.argmax(a[inner])]
    ff, aa = refine(f[m - 1], f[m + 1])
    return float(ff[np.argmax(aa)])



def characteristic_frequencies(model, rec: Receptances, speeds_kmh, band_m: tuple[float, float],
                               track_dynamics: TrackDynamics | None = None) -> pd.DataFrame:
    """Natural, passing and band-edge frequencies [Hz] (``v_kmh`` NaN where the speed does not enter).

    * vehicle: the car body and bogie modes of :func:`vtdaf.model.vehicle.uncoupled_frequencies_hz`;
    * ``wheelset_on_track``: the peak of ``|G_P|`` of the leading wheel for its own irregularity (P2);
    * ``foundation``: the peak of the subgrade stress per unit rail force, no car (track on subgrade);
    * passing: v / l_s (fasteners), v / slab pitch, v / base pitch, v / (2 L_t) (the wheelbase);
    * ``band_low``, ``band_high``: v / longest and v / shortest wavelength of ``band_m`` [m].
    """
    cfg: ModelConfig = model.cfg
    td = track_dynamics or TrackDynamics(model.track, model.system)
    rows = [(f"{k}", "vehicle", float(v), np.nan) for k, v in uncoupled_frequencies_hz(cfg).items()]

    def refined(pick):
        def refine(lo, hi):
            ff = np.linspace(lo, hi, 17)  # 0.5 % steps between neighbours of the grid
            r = receptances(model, ff, rec.x_car_m, track_dynamics=td)
            return ff, np.abs(pick(r))
        return refine

    rows.append(("wheelset_on_track", "track", _peak(rec.f_hz, rec.force_N_m[:, 0, 0],
                                                     refined(lambda r: r.force_N_m[:, 0, 0])), np.nan))
    rows.append(("foundation", "track", _peak(rec.f_hz, rec.point_stress_Pa_N,
                                              refined(lambda r: r.point_stress_Pa_N)), np.nan))
    pitches = (("fastener_passing", cfg.fastener.spacing_m), ("slab_passing", cfg.slab.pitch_m),
               ("base_passing", cfg.base.pitch_m), ("wheelbase_passing", 2 * cfg.vehicle.wheelset_half_distance_m))
    for v in speeds_kmh:
        s = float(v) * KMH
        rows += [(name, "passing", s / p, float(v)) for name, p in pitches]
        rows += [("band_low", "band", s / band_m[1], float(v)), ("band_high", "band", s / band_m[0], float(v))]
    return pd.DataFrame(rows, columns=["name", "kind", "f_Hz", "v_kmh"])


# =========================================================================== the workflow's stage


def frequency_tables(model, speeds_kmh=DIAGNOSIS_SPEEDS_KMH, f_hz: np.ndarray | None = None):
    """The model's part of the diagnosis: (transfer, frequencies, info).

    ``transfer``: :func:`transfer_table` on :func:`vtdaf.model.frequency_response.frequency_grid` (or ``f_hz``
    [Hz]) at ``speeds_kmh`` [km/h]; ``frequencies``: :func:`characteristic_frequencies`, with the band of the
    config's ``irregularity`` section; ``info``: where the transfer was computed (car-centre position [m],
    fastener, contact stiffness [N/m], band [m]), for the tables' metadata.
    """
    f = frequency_grid() if f_hz is None else np.asarray(f_hz, float)
    td = TrackDynamics(model.track, model.system)
    rec = receptances(model, f, track_dynamics=td)
    band = irregularity_band_m(model.cfg.irregularity)
    transfer = transfer_table(rec, speeds_kmh, band)
    freqs = characteristic_frequencies(model, rec, speeds_kmh, band, track_dynamics=td)
    info = {"x_car_m": rec.x_car_m, "fastener": rec.fastener, "contact_stiffness_N_m": rec.contact_stiffness_N_m,
            "band_m": [float(band[0]), float(band[1])]}
    return transfer, freqs, info


def diagnosis_tables(model, histories: list[pd.DataFrame], speeds_kmh=DIAGNOSIS_SPEEDS_KMH,
                     f_hz: np.ndarray | None = None):
    """The diagnosis of the workflow: (transfer, spectra, frequencies, info), i.e. :func:`frequency_tables`
    with :func:`vtdaf.model.history_spectra.spectra_table` of the history tables ``histories``.  The workflow
    makes the two parts in two jobs (rules diagnosis and diagnosis_spectra, workflow/rules/diagnosis.smk):
    together with the figure's matplotlib, the model's solves and scipy.signal took 400 MB in one."""
    transfer, freqs, info = frequency_tables(model, speeds_kmh, f_hz)
    return transfer, spectra_table(histories), freqs, info
