"""The check of the frequency response by time runs: the car run over a single-wavelength profile and over the
smooth rail, and the first-order stress response fitted to their difference.

:func:`sine_response` checks (D5) of :mod:`vtdaf.model.frequency_response` against time runs over a
single-wavelength profile.  What the frozen car of the linearisation leaves out is the motion of the loads
over the track: the lag of the deflection bowl behind them, the Doppler spread w +- k v of the track's
response, the passing of fasteners, slabs and joints.  Against the time model (tests/test_diagnosis.py) the
stress under the front bogie centre agrees within 5 % of the single-wheel scale ``sum_j |G_sigma_j|`` up to
200 km/h, and within about 12 % away from the foundation resonance at 400 km/h; at the foundation resonance
(about 40 Hz) at 300-400 km/h the moving car's response is 15-30 % below ``|H|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtdaf.model.simulate import run_dynamic
from vtdaf.model.prepared import KMH, SimulationError, history_columns


#: The check by time runs: fasteners within CORE_M of their base's middle (the transfer is computed at a base
#: middle; near a joint the base end responds otherwise) whose front-bogie instant lies SETTLE_M into the run
#: (the start transient of the resonant response has decayed) [m].
CORE_M, SETTLE_M = 2.0, 15.0


@dataclass(frozen=True)
class SineResponse:
    """First-order stress response of time runs to ``amplitude_m * sin(2 pi x / wavelength_m)``.

    ``transfer_Pa_m`` is comparable with :func:`vtdaf.model.frequency_response.profile_transfer`: the complex
    amplitude per metre of irregularity of the stress under the front bogie centre, phase relative to the
    profile under the car centre.  ``difference_Pa`` is the rough minus the smooth run's stress at each fastener of
    ``fastener_x_m`` at the instant the front bogie centre stands over it; ``residual_rms_Pa`` what the
    sinusoid of the fit leaves of it.
    """

    v_kmh: float
    wavelength_m: float
    amplitude_m: float
    transfer_Pa_m: complex
    residual_rms_Pa: float
    fastener_x_m: np.ndarray
    difference_Pa: np.ndarray


def sine_profile(length_m: float, dx_m: float, amplitude_m: float, wavelength_m: float) -> np.ndarray:
    """``amplitude_m sin(2 pi x / wavelength_m)`` sampled every ``dx_m`` from 0 to past ``length_m`` [m]."""
    x = dx_m * np.arange(int(np.ceil(length_m / dx_m)) + 2)
    return amplitude_m * np.sin(2 * np.pi * x / wavelength_m)


def fit_sinusoid(x_m: np.ndarray, y: np.ndarray, wavelength_m: float) -> tuple[complex, float]:
    """Least-squares ``A sin(k x) + B cos(k x) + C`` with ``k = 2 pi / wavelength_m``; returns
    ``(B - i A, rms residual)``: the complex amplitude ``Y`` of ``y ~ Re(Y e^(i k x)) + C``."""
    k = 2 * np.pi / wavelength_m
    basis = np.column_stack([np.sin(k * x_m), np.cos(k * x_m), np.ones_like(x_m)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    resid = y - basis @ coef
    return complex(coef[1], -coef[0]), float(np.sqrt(np.mean(resid**2)))


def check_fasteners(model, run_length_m: float, core_m: float = CORE_M, settle_m: float = SETTLE_M) -> np.ndarray:
    """Fasteners of the time-run check: within ``core_m`` [m] of their base's middle, passed by the front bogie
    centre between ``settle_m`` [m] after the start and 1 m before the end of a run of ``run_length_m`` [m]."""
    track = model.track
    a_b = model.car.front_bogie_offset_m
    x = track.fastener_x
    mid = track.base_x0[track.fastener_base] + 0.5 * track.base_modes.length_m
    x_c = x - a_b - model.x_centre0()
    return np.flatnonzero((np.abs(x - mid) <= core_m + 1e-9) & (x_c >= settle_m) & (x_c <= run_length_m - 1.0))


def _stress_at_bogie_instants(model, run) -> np.ndarray:
    """Subgrade stress [Pa] at each monitored fastener of ``run`` when the front bogie centre is over it
    (the history interpolated linearly in time)."""
    names = [n for n, _ in history_columns(run.monitored)]
    h = run.history[~np.isnan(run.history[:, 0])]
    a_b = model.car.front_bogie_offset_m
    speed = run.v_kmh * KMH
    out = np.empty(run.monitored.size)
    for m, i in enumerate(run.monitored):
        t_i = (model.track.fastener_x[i] - a_b - model.x_centre0()) / speed
        out[m] = np.interp(t_i, h[:, 0], h[:, names.index(f"f{i}_subgrade_stress_Pa")])
    return out


def sine_response(model, v_kmh: float, wavelength_m: float, amplitude_m: float = 1e-5, *, smooth=None,
                  run_length_m: float | None = None, core_m: float = CORE_M, settle_m: float = SETTLE_M) -> SineResponse:
    """Run the car at ``v_kmh`` [km/h] over ``amplitude_m sin(2 pi x / wavelength_m)`` [m] and over the smooth
    rail, and fit the difference of the stress under each fastener of :func:`check_fasteners` at the instant
    the front bogie centre stands over it (:func:`fit_sinusoid`).

    ``smooth`` is the smooth run at that speed if already made (with those fasteners monitored and the same
    run length).  To first order the difference is ``Re(-i a H e^(i k (x_i - a_b)))``, with ``a_b`` the front
    bogie's offset, so the fitted amplitude divided by ``-i a`` and shifted by ``e^(i k a_b)`` is ``H(1 /
    wavelength; v)`` of Eq. (D5) up to what the frozen car of the linearisation leaves out: the motion of
    the loads over the track (module docstring).

    Why not the per-fastener peaks: the peak of a passage is the maximum over an instant that moves with
    the irregularity; near the foundation resonance the smooth passage itself rings, and the maximum
    jumps between its crests, so the peak is not a smooth (let alone linear) function of the amplitude.
    """
    run = float(model.cfg.solver.run_length_m if run_length_m is None else run_length_m)
    mon = check_fasteners(model, run, core_m, settle_m)
    if mon.size < 4:
        raise SimulationError(f"sine_response: only {mon.size} fasteners within {core_m:g} m of a base middle "
                              f"are passed in the run; lengthen the run or widen core_m")
    dx = model.cfg.irregularity.dx_m
    eta = sine_profile(model.track.length_m, dx, amplitude_m, wavelength_m)
    if smooth is None:
        smooth = run_dynamic(model, v_kmh, np.zeros_like(eta), dx, monitored=list(mon), run_length_m=run,
                             label=f"smooth {v_kmh:g} km/h")
    if not np.array_equal(smooth.monitored, mon) or smooth.v_kmh != v_kmh:
        raise ValueError("sine_response: the smooth run must be at the same speed and monitor check_fasteners()")
    rough = run_dynamic(model, v_kmh, eta, dx, monitored=list(mon), run_length_m=run,
                        label=f"sine {wavelength_m:g} m, {v_kmh:g} km/h")
    diff = _stress_at_bogie_instants(model, rough) - _stress_at_bogie_instants(model, smooth)
    x = model.track.fastener_x[mon]
    y, rms = fit_sinusoid(x, diff, wavelength_m)
    a_b = model.car.front_bogie_offset_m
    # a sin(kx) = Re(-i a e^(ikx)); the fit refers the phase to the profile under the front bogie centre
    h = y / (-1j * amplitude_m) * np.exp(2j * np.pi * a_b / wavelength_m)
    return SineResponse(float(v_kmh), float(wavelength_m), float(amplitude_m), complex(h), rms, x, diff)
