"""The model's own frequency response: the moving-roughness receptances of the car on its track and the
transfer from a profile to the subgrade stress and the wheel force (Eqs. D1-D5).

The time model (:mod:`vtdaf.model.kernels.explicit`) is linearised about the static state of a car standing on
the track with the irregularity moving under it ("moving roughness"): the contact of paper Eqs. 2-3 becomes the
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

:func:`vtdaf.model.sine_response.sine_response` checks (D5) against time runs over a single-wavelength
profile, and :mod:`vtdaf.model.diagnosis` makes the workflow's tables of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
from scipy.linalg import lu_factor, lu_solve, solve
from scipy.sparse.csgraph import connected_components

from vtdaf.model.kernels.layout import N_VEH_DOF, N_WHEELS, VEH_G_HERTZ, Z_WHEEL
from vtdaf.model.prepared import KMH
from vtdaf.model.vehicle import HalfCar, hertz_stiffness, suspension_matrices

#: The frequency grid of the transfer functions: log-spaced, from below the car body modes (~1 Hz) to
#: above the wheelset-on-track resonance and the fastener passing frequency at 500 km/h (220 Hz).
F_MIN_HZ, F_MAX_HZ, N_FREQUENCIES = 0.2, 300.0, 200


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
