"""Which frequencies make the foundation stress: the model's own frequency response and the run spectra.

The time model (:mod:`vtdaf.model.kernels.explicit`) is linearised about the static state of a car standing on the track
with the irregularity moving under it ("moving roughness"): the contact of paper Eqs. 2-3 becomes the
spring ``k_H = 1.5 P_0^(1/3) / G`` and, for an irregularity ``eta_j e^(i w t)`` under wheel j,

    (K - w^2 I + i w C) q = Phi^T p                               track, modal (identity mass)      (D1)
    (K_v - w^2 M_v + i w C_v) z = -B^T p                          half car, 10 DOF                  (D2)
    p = k_H (B z - Phi q - eta)                                   linearised Eq. 2, signs of Eq. 3  (D3)

with ``Phi`` the rail modes at the wheels and ``B`` picking the wheel DOFs (displacements positive
downward, forces positive in compression, as in :mod:`vtdaf.model.kernels.layout`).  Eliminating z and q,

    p = -(I / k_H + R_v + R_t)^(-1) eta = G_P eta                                                  (D4)

with the wheel receptances ``R_v = B (K_v - w^2 M_v + i w C_v)^(-1) B^T`` and ``R_t = Phi A^(-1) Phi^T``.
The subgrade-surface stress under fastener i is ``(k_s w_b + c_s dw_b/dt) / b`` as in the kernel, so
``sigma = (k_s + i w c_s) / b chi_i q_b`` and ``G_sigma = sigma / eta`` per wheel.  The track solve is
exact: slabs and bases couple to one another only in connected blocks (a base with its slabs on the
jointed track) and to the rail only through the fasteners, so they are condensed onto the rail modes
block by block (a Schur complement) and one dense rail solve per frequency remains.

For a profile ``eta(x) = e^(i 2 pi n x)`` passed at speed v, wheel j (``a_j`` ahead of the car centre,
the car running towards +x) sees ``e^(i 2 pi n a_j)`` times the profile under the car centre at the
frequency ``f = n v``:

    H(n; v) = sum_j G_sigma_j(n v) e^(i 2 pi n a_j)                                                 (D5)

so one frequency grid of G serves every speed.  Because the half car is statically determinate, every
wheel keeps its static load under a quasi-static irregularity: ``G_P`` and ``H`` vanish as w^2 when
w -> 0 (the premise of the exact quasi-static sigma_0 of paper Eq. 11).

:func:`sine_response` checks (D5) against time runs over a single-wavelength profile.  What the frozen car
leaves out is the motion of the loads over the track: the lag of the deflection bowl behind them, the
Doppler spread w +- k v of the track's response, the passing of fasteners, slabs and joints.  Against the
time model (tests/test_diagnosis.py) the stress under the front bogie centre agrees within 5 % of the
single-wheel scale ``sum_j |G_sigma_j|`` up to 200 km/h, and within about 12 % away from the foundation
resonance at 400 km/h; at the foundation resonance (about 40 Hz) at 300-400 km/h the moving car's response
is 15-30 % below ``|H|``.  :func:`history_spectra` gives the spectra of the monitored histories the workflow
writes (which hold all of that), and :func:`characteristic_frequencies` the natural and passing
frequencies and the band the irregularity excites at each speed.  Nothing here plots
(:func:`vtdaf.figures.diagnosis.fig_diagnosis` draws the tables).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.fft
from scipy.linalg import lu_factor, lu_solve, solve
from scipy.sparse.csgraph import connected_components

from vtdaf.model.irregularity import spectrum_options
from vtdaf.model.kernels.layout import N_VEH_DOF, N_WHEELS, VEH_G_HERTZ, Z_WHEEL
from vtdaf.model.naming import DIAGNOSIS_LAM, DIAGNOSIS_SEED, DIAGNOSIS_SPEEDS_KMH, diagnosis_speeds  # noqa: F401
from vtdaf.model.params import ModelConfig
from vtdaf.model.simulate import KMH, SimulationError, history_columns, run_dynamic
from vtdaf.model.vehicle import HalfCar, hertz_stiffness, suspension_matrices, uncoupled_frequencies_hz

# The diagnosis's speeds and sample live in vtdaf.model.naming, which the workflow reads without this module's
# numerics (numba, scipy, pandas: a second of every Snakemake start).

#: The frequency grid of the transfer functions: log-spaced, from below the car body modes (~1 Hz) to
#: above the wheelset-on-track resonance and the fastener passing frequency at 500 km/h (220 Hz).
F_MIN_HZ, F_MAX_HZ, N_FREQUENCIES = 0.2, 300.0, 200

#: Welch segment of the wheel-force spectra [s]: 1 Hz resolution, several averages over a 220 m run.
WELCH_SEGMENT_S = 1.0


def frequency_grid(f_min_hz: float = F_MIN_HZ, f_max_hz: float = F_MAX_HZ, n: int = N_FREQUENCIES) -> np.ndarray:
    """Log-spaced frequencies [Hz] from ``f_min_hz`` to ``f_max_hz``, ``n`` of them."""
    if not (0.0 < f_min_hz < f_max_hz) or n < 2:
        raise ValueError(f"frequency grid: need 0 < f_min_hz < f_max_hz and n >= 2, got {f_min_hz!r}, "
                         f"{f_max_hz!r}, {n!r}")
    return np.geomspace(f_min_hz, f_max_hz, int(n))


# =========================================================================== the track's dynamic stiffness


@dataclass(frozen=True)
class _Group:
    """The slab and base DOFs of one base with its slabs (one connected block of the substructure)."""

    dofs: np.ndarray        # indices into the substructure DOFs
    fasteners: np.ndarray   # fasteners standing on the group's slabs
    k: np.ndarray
    c: np.ndarray
    psi: np.ndarray         # (n_fasteners, n_dofs) slab displacement at those fasteners


class TrackDynamics:
    """The track of a model in the frequency domain: rail receptances and subgrade stress readouts.

    Built once per model; :meth:`solve` evaluates one frequency.  The substructure (slabs and bases) is
    condensed onto the rail modes exactly, block by block, using that the rail-slab coupling of
    :func:`vtdaf.model.system.assemble` is the fastener's ``-(k_p + i w c_p) R^T Psi``.
    """

    def __init__(self, track, system):
        nr, n = system.n_rail, system.n_dof
        k, c = system.k, system.c
        self.track, self.system = track, system
        self.nr = nr
        self.rail = system.rail_at_fasteners                              # R (n_f, nr)
        psi_full = np.zeros((track.n_dst, n - nr))
        psi_full[:, :system.n_slab_dof] = system.slab_at_fasteners       # Psi (n_f, n_sub)
        self.kp, self.cp = track.k_fastener, track.c_fastener
        coupling = self.rail.T @ psi_full
        if not (np.allclose(k[:nr, nr:], -self.kp * coupling, rtol=1e-10, atol=1e-12 * np.abs(k).max())
                and np.allclose(c[:nr, nr:], -self.cp * coupling, rtol=1e-10,
                                atol=1e-12 * max(np.abs(c).max(), 1.0))):
            raise ValueError("track system: the rail-substructure coupling is not the fastener's "
                             "-(k_p + i w c_p) R^T Psi; the frequency solve assumes it")
        self.k_rr, self.c_rr = k[:nr, :nr], c[:nr, :nr]
        k_ss, c_ss = k[nr:, nr:], c[nr:, nr:]
        # the blocks' pattern from two boolean arrays, not from |k| + |c| (three n_sub^2 float temporaries)
        n_groups, label = connected_components((k_ss != 0.0) | (c_ss != 0.0), directed=False)
        self.groups = []
        self.group_of_sub = label
        for g in range(n_groups):
            d = np.flatnonzero(label == g)
            f = np.flatnonzero(np.any(psi_full[:, d] != 0.0, axis=1))
            self.groups.append(_Group(d, f, k_ss[np.ix_(d, d)], c_ss[np.ix_(d, d)], psi_full[np.ix_(f, d)]))
        # base displacement under each fastener, in substructure DOFs (for the stress readout)
        self.chi = np.zeros((track.n_dst, n - nr))
        self.chi[:, system.n_slab_dof:] = system.base_at_fasteners
        self.stress_factor = (track.k_sub, track.c_sub, track.base_width_m)
        # With fasteners at (i + 1/2) l_s, R^T y is the kernel's type-II sine transform (dynamics.py), for any
        # number of rail modes: O(n^2 log n) per frequency instead of an O(n^3) product.  Checked, not assumed.
        y = np.random.default_rng(0).standard_normal((track.n_dst, 2))
        self._dst = bool(np.allclose(self.rail.T @ y, 0.5 * track.rail_scale * scipy.fft.dst(y, type=2, axis=0)[:nr]))

    def _rail_t(self, y: np.ndarray) -> np.ndarray:
        """R^T y for y of shape (n_f, m)."""
        if self._dst:
            return 0.5 * self.track.rail_scale * scipy.fft.dst(y, type=2, axis=0)[:self.nr]
        return self.rail.T @ y

    def group_of_fastener(self, i: int) -> int:
        """The substructure block whose base carries fastener ``i``."""
        base_dofs = np.flatnonzero(self.chi[i] != 0.0)
        return int(self.group_of_sub[base_dofs[0]])

    def solve(self, omega: float, rail_loads: np.ndarray, fasteners: np.ndarray):
        """Rail responses to rail loads and their subgrade stresses at one circular frequency.

        Parameters
        ----------
        omega : float
            Circular frequency [rad/s].
        rail_loads : ndarray (n_loads, nr)
            Rail mode values at the load points (rows of ``track.rail_shape``).
        fasteners : ndarray of int
            Fasteners whose subgrade-surface stress is read.

        Returns
        -------
        rail_receptance : ndarray (n_loads, n_loads), complex
            Rail displacement at load point k per unit force at load point j [m/N].
        stress : ndarray (len(fasteners), n_loads), complex
            Subgrade-surface stress per unit force at load point j [Pa/N].
        """
        w2 = omega * omega
        kt = self.kp + 1j * omega * self.cp
        a = self.k_rr + 1j * omega * self.c_rr
        a[np.diag_indices_from(a)] -= w2
        fasteners = np.asarray(fasteners, dtype=np.int64)
        read_group = [self.group_of_fastener(i) for i in fasteners]
        t = np.zeros((self.track.n_dst, self.nr), dtype=complex)
        read_rows = np.zeros((fasteners.size, self.track.n_dst), dtype=complex)
        for g, grp in enumerate(self.groups):
            if grp.fasteners.size == 0:
                continue
            ag = grp.k + 1j * omega * grp.c
            ag[np.diag_indices_from(ag)] -= w2
            mine = [m for m, rg in enumerate(read_group) if rg == g]
            rhs = np.hstack([grp.psi.T, self.chi[np.ix_(fasteners[mine], grp.dofs)].T])
            sol = solve(ag, rhs, assume_a="sym", check_finite=False)
            nf = grp.fasteners.size
            # D_g = Psi_g A_g^-1 Psi_g^T: the substructure's flexibility at its fasteners
            t[grp.fasteners] = (grp.psi @ sol[:, :nf]) @ self.rail[grp.fasteners]
            for col, m in enumerate(mine):
                read_rows[m, grp.fasteners] = grp.psi @ sol[:, nf + col]
        a -= kt * kt * self._rail_t(t)
        lu = lu_factor(a, check_finite=False)
        x = lu_solve(lu, np.ascontiguousarray(rail_loads.T, dtype=complex), check_finite=False)  # (nr, n_loads)
        rail_receptance = rail_loads @ x
        k_s, c_s, b = self.stress_factor
        # sigma = (k_s + i w c_s)/b chi q_b with q_sub = k_t A_ss^-1 Psi^T R q_r
        stress_rows = kt * (k_s + 1j * omega * c_s) / b * self._rail_t(read_rows.T).T      # (n_read, nr)
        return rail_receptance, stress_rows @ x


def vehicle_receptance(car: HalfCar, omega: float) -> np.ndarray:
    """Wheel receptances of the free half car (no contact) [m/N], (4, 4), Eq. (D2).

    Entry (k, j): displacement of wheel k per unit downward force on wheel j.  The masses are
    :attr:`vtdaf.model.vehicle.HalfCar.masses`, the springs :func:`vtdaf.model.vehicle.suspension_matrices`.
    """
    k, c = suspension_matrices(car)
    a = k - omega * omega * np.diag(car.masses) + 1j * omega * c
    rhs = np.zeros((N_VEH_DOF, N_WHEELS))
    rhs[Z_WHEEL:, :] = np.eye(N_WHEELS)
    return solve(a, rhs, check_finite=False)[Z_WHEEL:, :]


def contact_forces(rail_receptance: np.ndarray, vehicle_receptance_m_N: np.ndarray, k_h: float) -> np.ndarray:
    """Wheel/rail force per unit irregularity, Eq. (D4): ``G_P = -(I / k_H + R_v + R_t)^(-1)`` [N/m].

    Entry (k, j): force at wheel k per unit irregularity under wheel j (positive in compression; a
    positive irregularity lowers the rail top, as ``eta`` in the kernel's compression ``z_w - w_r - eta``).
    ``vehicle_receptance_m_N`` is zero for wheels held still.
    """
    n = rail_receptance.shape[0]
    return -np.linalg.inv(np.eye(n) / k_h + vehicle_receptance_m_N + rail_receptance)


# =========================================================================== moving-roughness receptances


@dataclass(frozen=True)
class Receptances:
    """Linearised responses of car and track to a unit irregularity under each wheel (Eqs. D1-D4).

    Attributes
    ----------
    f_hz : ndarray (n_f,)
        Frequencies [Hz].
    x_car_m : float
        Car-centre position [m] (the front bogie centre stands over ``fastener``).
    fastener : int
        The fastener whose subgrade stress is read.
    wheel_offsets_m : ndarray (4,)
        Wheel positions ahead of the car centre [m].
    stress_Pa_m : ndarray (n_f, 4), complex
        ``G_sigma_j``: subgrade-surface stress under ``fastener`` per unit irregularity under wheel j [Pa/m].
    force_N_m : ndarray (n_f, 4, 4), complex
        ``G_P[k, j]``: force at wheel k per unit irregularity under wheel j [N/m].
    point_stress_Pa_N : ndarray (n_f,), complex
        Subgrade stress under ``fastener`` per unit force on the rail above it, no car [Pa/N].
    contact_stiffness_N_m : float
        ``k_H`` at the static wheel load [N/m].
    """

    f_hz: np.ndarray
    x_car_m: float
    fastener: int
    wheel_offsets_m: np.ndarray
    stress_Pa_m: np.ndarray
    force_N_m: np.ndarray
    point_stress_Pa_N: np.ndarray
    contact_stiffness_N_m: float


def reference_position(model) -> tuple[float, int]:
    """Car-centre position [m] and fastener of the frequency response: the front bogie centre over the
    fastener nearest the middle of the base nearest the track centre (away from joints and track ends)."""
    track, car = model.track, model.car
    base_mid = track.base_x0 + 0.5 * track.base_modes.length_m
    mid = base_mid[np.argmin(np.abs(base_mid - 0.5 * track.length_m))]
    fastener = int(np.argmin(np.abs(track.fastener_x - mid)))
    return float(track.fastener_x[fastener] - car.front_bogie_offset_m), fastener


def receptances(model, f_hz, x_car_m: float | None = None, *, fastener: int | None = None,
                track_dynamics: TrackDynamics | None = None, wheels_held: bool = False) -> Receptances:
    """Moving-roughness receptances of the model's car on its track (Eqs. D1-D4) at ``f_hz`` [Hz].

    Parameters
    ----------
    model : vtdaf.model.simulate.Model
        Track, assembled system and car (:func:`vtdaf.model.simulate.build_model`).
    f_hz : array_like
        Frequencies [Hz], > 0.
    x_car_m : float, optional
        Car-centre position [m]; by default :func:`reference_position`.
    fastener : int, optional
        Fastener whose stress is read; by default the one nearest the front bogie centre.
    track_dynamics : TrackDynamics, optional
        Reused across calls on the same model.
    wheels_held : bool
        Hold the wheels still (``R_v = 0``): the contact spring against the track alone.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("receptances: frequencies must be finite and > 0 Hz")
    track, car = model.track, model.car
    if x_car_m is None:
        x_car_m, nearest = reference_position(model)
    else:
        nearest = int(np.argmin(np.abs(track.fastener_x - (x_car_m + car.front_bogie_offset_m))))
    fastener = nearest if fastener is None else int(fastener)
    x_w = x_car_m + car.wheel_offsets
    if np.any(x_w <= 0.0) or np.any(x_w >= track.length_m):
        raise ValueError(f"receptances: with the car centre at {x_car_m:g} m a wheel is off the "
                         f"{track.length_m:g} m track")
    td = track_dynamics or TrackDynamics(track, model.system)
    loads = track.rail_shape(np.concatenate([x_w, [track.fastener_x[fastener]]]))[:, :model.system.n_rail]
    k_h = hertz_stiffness(car.static_wheel_load, car.veh[VEH_G_HERTZ])
    g_s = np.zeros((f.size, 4), dtype=complex)
    g_p = np.zeros((f.size, 4, 4), dtype=complex)
    point = np.zeros(f.size, dtype=complex)
    for m, fm in enumerate(f):
        w = 2 * np.pi * fm
        r_t, s = td.solve(w, loads, np.array([fastener]))
        r_v = np.zeros((4, 4)) if wheels_held else vehicle_receptance(car, w)
        g_p[m] = contact_forces(r_t[:4, :4], r_v, k_h)
        g_s[m] = s[0, :4] @ g_p[m]
        point[m] = s[0, 4]
    return Receptances(f, float(x_car_m), fastener, car.wheel_offsets.copy(), g_s, g_p, point, k_h)


def profile_transfer(rec: Receptances, v_kmh: float) -> tuple[np.ndarray, np.ndarray]:
    """Transfer from a profile ``e^(i 2 pi x / wavelength)`` to the stress and to the leading wheel's force,
    Eq. (D5), at the receptances' frequencies and speed ``v_kmh`` [km/h].

    Returns
    -------
    stress_Pa_m : ndarray (n_f,), complex
        ``H(n; v)`` with ``n = f / v`` [Pa/m], phase relative to the profile under the car centre.
    force_N_m : ndarray (n_f,), complex
        The same for the force at wheel 1 [N/m].
    """
    if not np.isfinite(v_kmh) or v_kmh <= 0:
        raise ValueError(f"speed must be > 0 km/h, got {v_kmh!r}")
    n = rec.f_hz / (v_kmh * KMH)
    phase = np.exp(2j * np.pi * n[:, None] * rec.wheel_offsets_m[None, :])
    return np.sum(rec.stress_Pa_m * phase, axis=1), np.sum(rec.force_N_m[:, 0, :] * phase, axis=1)


TRANSFER_UNITS = {"v_kmh": "km/h", "f_Hz": "Hz", "wavelength_m": "m", "stress_transfer_kPa_mm": "kPa/mm",
                  "stress_phase_rad": "rad", "wheel_force_transfer_kN_mm": "kN/mm", "wheel_force_phase_rad": "rad",
                  "in_band": "-"}


def transfer_table(rec: Receptances, speeds_kmh, band_m: tuple[float, float]) -> pd.DataFrame:
    """Tidy table of :func:`profile_transfer` for every speed [km/h] (one row per speed and frequency);
    ``in_band`` marks wavelengths inside ``band_m`` = (shortest, longest) [m]."""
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


# =========================================================================== check by time runs


#: The check by time runs: fasteners within CORE_M of their base's middle (the transfer is computed at a base
#: middle; near a joint the base end responds otherwise) whose front-bogie instant lies SETTLE_M into the run
#: (the start transient of the resonant response has decayed) [m].
CORE_M, SETTLE_M = 2.0, 15.0


@dataclass(frozen=True)
class SineResponse:
    """First-order stress response of time runs to ``amplitude_m * sin(2 pi x / wavelength_m)``.

    ``transfer_Pa_m`` is comparable with :func:`profile_transfer`: the complex amplitude per metre of
    irregularity of the stress under the front bogie centre, phase relative to the profile under the car
    centre.  ``difference_Pa`` is the rough minus the smooth run's stress at each fastener of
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
    the loads over the track (see docs of :mod:`vtdaf.model.diagnosis`).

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


# =========================================================================== spectra of the histories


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


SPECTRA_UNITS = {"v_kmh": "km/h", "lam": "-", "seed": "-", "fastener": "-", "signal": "-", "f_Hz": "Hz",
                 "stress_amplitude_kPa": "kPa", "force_amplitude_kN": "kN"}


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
    return pd.concat(out, ignore_index=True)[list(SPECTRA_UNITS)]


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


FREQUENCY_UNITS = {"name": "-", "kind": "-", "f_Hz": "Hz", "v_kmh": "km/h"}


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

    ``transfer``: :func:`transfer_table` on :func:`frequency_grid` (or ``f_hz`` [Hz]) at ``speeds_kmh``
    [km/h]; ``frequencies``: :func:`characteristic_frequencies`, with the band of the config's
    ``irregularity`` section; ``info``: where the transfer was computed (car-centre position [m], fastener,
    contact stiffness [N/m], band [m]), for the tables' metadata.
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


def spectra_table(histories) -> pd.DataFrame:
    """:func:`history_spectra` of each history table of ``histories``, one table (columns
    :data:`SPECTRA_UNITS`; empty without a history).  ``histories`` may be a generator that reads each table
    when its turn comes, so that one history at a time is in memory."""
    parts = [history_spectra(h) for h in histories]
    if not parts:
        return pd.DataFrame({k: pd.Series(dtype=object if k == "signal" else float) for k in SPECTRA_UNITS})
    return pd.concat(parts, ignore_index=True)


def diagnosis_tables(model, histories: list[pd.DataFrame], speeds_kmh=DIAGNOSIS_SPEEDS_KMH,
                     f_hz: np.ndarray | None = None):
    """The diagnosis of the workflow: (transfer, spectra, frequencies, info), i.e. :func:`frequency_tables`
    with :func:`spectra_table` of the history tables ``histories``.  The workflow makes the two parts in two
    jobs (rules diagnosis and diagnosis_spectra, workflow/rules/diagnosis.smk): together with the figure's
    matplotlib, the model's solves and scipy.signal took 400 MB in one."""
    transfer, freqs, info = frequency_tables(model, speeds_kmh, f_hz)
    return transfer, spectra_table(histories), freqs, info
