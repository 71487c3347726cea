"""Low-speed runs: the car dynamic, the track quasi-static (``solver.low_speed_method = quasi_static_track``).

Why.  At 5 km/h the explicit kernel needs 1.58 million steps of 1e-4 s for the paper's 220 m, although a
fastener's load pulse lasts seconds and the track's lowest resonance is ~43 Hz.  So the car is integrated in
time as in :func:`vtdaf.model.kernels.explicit.run_kernel` (Zhai's method, the same equations) while the track
answers the wheel loads at once.  This module builds the track's answer (the tables below, with scipy); the
kernel that steps the car on them is :func:`vtdaf.model.kernels.quasi_static_track.run_low_speed_kernel`.

The track's answer.  For the modal track q'' + C q' + K q = f(t) (unit modal masses, :mod:`vtdaf.model.system`)
under loads P_k moving at speed v, f = sum_k phi(x_k) P_k with phi the rail mode values, the response to
slowly varying loads is the expansion (successive substitution of q'' + C q' into K q = f - ...)::

    q = K^-1 f - K^-1 C K^-1 f' + K^-1 (C K^-1 C K^-1 - K^-1) f'' + ...                       (LS1)

and with f' = v sum_k phi'(x_k) P_k, f'' = v^2 sum_k phi''(x_k) P_k (the loads' motion; their own rate P'
is left out, see below) every readout is a superposition of influence lines::

    y(t) = sum_k P_k [g0(x_k) + v g1(x_k) + v^2 g2(x_k)]                                       (LS2)

``order`` 0 keeps the static term g0 alone (the quasi-static track); 1 adds the damping lag (and the
dampers' own share of a readout, c_s w_b' in the subgrade stress); 2 adds the inertia term, which raises a
static peak by (v / v_cr)^2 / 2 for a beam on an elastic foundation, ~7e-6 for the base on the subgrade at
5 km/h (v_cr ~ 360 m/s): on the smooth rail order 0 is 8e-5 off the explicit run's DAF, order 1 6e-6,
order 2 6e-8.  The readouts are, under every fastener: the subgrade-surface stress (k_s w_b + c_s w_b') / b_b,
the base displacement w_b, the fastener force k_p (w_r - w_s) + c_p (w_r' - w_s') and the SCC stress
(k_f (w_s - w_b) + c_f (w_s' - w_b')) / b_s, as the kernel reads them; the rail displacement under wheel j is
(LS2) with the rail mode values at x_j as the readout, so the contact forces solve
P_j = ((z_j - eta_j - sum_k F_jk P_k) / G)^(3/2) (paper Eq. 2) every step.

What it leaves out: the track's response to the fast part of P (the P'-terms) and, with it, the track's own
vibration.  On an irregular profile that is not small at 5 km/h: the profile is read linearly between samples
0.025 m apart, so the wheel crosses a kink every 18 ms (55.6 Hz), next to the base-on-subgrade resonance, and
the explicit run's stresses carry a 40-80 Hz oscillation of a few 1e-3 on which their peaks ride.  Against
the explicit runs of the paper grid the DAF is within 4e-7 on the smooth rail but 9e-4 to 5e-3 off at
lambda = 0.1 ... 0.99 (docs/benchmarks.md); hence not the default.  The wheelsets, ~47 Hz on the quasi-static
track with only their primary dampers (damping ratio 0.02), also ring more than on the real track.

Tables.  The rail's sine modes make every influence line a sine-and-cosine series in x, evaluated on a
uniform grid by a type-I DST and DCT (:func:`_sine_series`, :func:`_cosine_series`) and read by cubic
Lagrange interpolation in the kernel: the readouts' lines on a 0.04 m grid (the highest rail mode, 1.26 m
wavelength, at 31 points per wavelength), the flexibility under the wheels, whose products of modes reach
twice the wavenumber, on a 0.02 m grid, its Fourier coefficients summed exactly (:func:`_flex_series`).
Measured against static solves at points off the grids: 3e-8 and 1e-8 of the largest value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.sparse as sp
from scipy.linalg import cho_solve

from vtdaf.model.kernels.layout import (N_READ, N_VEH_DOF, N_WHEELS, RD_BASE, RD_FASTENER, RD_SCC, RD_SUBGRADE,
                                        LowSpeedTables)
from vtdaf.model.system import StabilityLimit, TrackSystem, critical_omega_dt
from vtdaf.model.track import TrackModel
from vtdaf.model.vehicle import HalfCar, hertz_stiffness, suspension_matrices

#: Target steps of the tables' grids [m] (the steps used are the track length over a whole number of steps):
#: the flexibility under the wheels holds wavenumbers up to twice the rail's highest (0.63 m wavelength),
#: the readouts' lines up to the rail's highest (1.26 m).
FLEX_STEP_M = 0.02
LINE_STEP_M = 0.04
#: Orders of the expansion (LS1) that :func:`tables` accepts, and the one runs use.
ORDERS = (0, 1, 2)
DEFAULT_ORDER = 2


@dataclass(frozen=True)
class SlowExpansion:
    """The speed-independent coefficients of (LS2), built once per model (:func:`slow_expansion`).

    Rail coefficient matrices (n_r, n_r) of the rail displacement: ``flex[o]`` multiplies phi, phi', phi''
    of the load for o = 0, 1, 2.  Readout coefficients (3, n_f, N_READ, n_r): ``lines[o, i, r]`` the rail
    coefficients of readout r (RD_*) under fastener i for term o."""

    flex: np.ndarray
    lines: np.ndarray


def _readout_vectors(track: TrackModel, system: TrackSystem) -> tuple[sp.csc_matrix, sp.csc_matrix]:
    """Displacement and velocity readout vectors (n_dof, n_f * N_READ), column i * N_READ + r the readout r
    (RD_*) under fastener i, as :func:`vtdaf.model.kernels.explicit.run_kernel` forms them (per-rail values)."""
    n_f, nr, ns = track.n_dst, system.n_rail, system.n_slab_dof
    rail = sp.csr_matrix(system.rail_at_fasteners)
    slab = sp.csr_matrix(system.slab_at_fasteners)
    base = sp.csr_matrix(system.base_at_fasteners)
    zr = sp.csr_matrix((n_f, nr))
    zs = sp.csr_matrix((n_f, ns))
    zb = sp.csr_matrix((n_f, system.n_base_dof))

    def rows(r, s, b):
        return sp.hstack([r, s, b], format="csr")

    base_row = rows(zr, zs, base)
    fast_row = rows(rail, -slab, zb)
    scc_row = rows(zr, slab, -base)
    disp = {RD_SUBGRADE: base_row * (track.k_sub / track.base_width_m), RD_BASE: base_row,
            RD_FASTENER: fast_row * track.k_fastener, RD_SCC: scc_row * (track.k_scc / track.slab_width_m)}
    vel = {RD_SUBGRADE: base_row * (track.c_sub / track.base_width_m), RD_BASE: base_row * 0.0,
           RD_FASTENER: fast_row * track.c_fastener, RD_SCC: scc_row * (track.c_scc / track.slab_width_m)}

    def interleave(d):
        # rows of fastener i, readout r at i * N_READ + r
        stacked = sp.vstack([d[r] for r in range(N_READ)], format="csr")
        order = (np.arange(N_READ)[None, :] * n_f + np.arange(n_f)[:, None]).ravel()
        return stacked[order].T.tocsc()

    return interleave(disp), interleave(vel)


def slow_expansion(track: TrackModel, system: TrackSystem) -> SlowExpansion:
    """The coefficients of (LS1)-(LS2) for every fastener's readouts and for the rail under a load.

    With P = K^-1 E_r (the columns of K^-1 at the rail DOFs), Q = K^-1 C P, W = K^-1 C Q and V = K^-1 P, the
    rail rows of K^-1, K^-1 C K^-1 and K^-1 C K^-1 C K^-1 - K^-2 are P^T, Q^T and W^T - V^T (K and C
    symmetric).  A readout r_d^T q + r_v^T q' then has the rail coefficients P^T r_d (phi), -Q^T r_d + P^T r_v
    (v phi') and (W - V)^T r_d - Q^T r_v (v^2 phi''): four Cholesky solves of n_r right-hand sides.
    """
    nr = system.n_rail
    e_r = np.zeros((system.n_dof, nr))
    e_r[np.arange(nr), np.arange(nr)] = 1.0
    p = cho_solve(system.cholesky, e_r)
    q = cho_solve(system.cholesky, system.c @ p)
    w = cho_solve(system.cholesky, system.c @ q)
    v = cho_solve(system.cholesky, p)
    r_d, r_v = _readout_vectors(track, system)
    flex = np.stack([p[:nr], -q[:nr], w[:nr] - v[:nr]])
    r_dt, r_vt = r_d.T.tocsr(), r_v.T.tocsr()
    lines = np.empty((3, track.n_dst * N_READ, nr))
    lines[0] = r_dt @ p
    lines[1] = r_vt @ p
    lines[1] -= r_dt @ q
    lines[2] = r_dt @ (w - v)
    lines[2] -= r_vt @ q
    return SlowExpansion(flex, lines.reshape(3, track.n_dst, N_READ, nr))


def grid_points(length_m: float, step_m: float) -> int:
    """Number N of grid steps over the track: the least N with length / N <= step_m that is a product of small
    primes (:func:`scipy.fft.next_fast_len`; a large prime factor makes the type-I DST and DCT, computed
    through FFTs of length 2N, tens of times slower)."""
    return scipy.fft.next_fast_len(int(np.ceil(length_m / step_m - 1e-9)), real=True)


def _sine_series(a: np.ndarray, n_grid: int) -> np.ndarray:
    """sum_m a[..., m - 1] sin(pi m n / N) at n = 0 ... N (type-I DST; a holds m = 1 ... n_r < N)."""
    y = np.zeros(a.shape[:-1] + (n_grid - 1,))
    y[..., :a.shape[-1]] = a
    out = np.zeros(a.shape[:-1] + (n_grid + 1,))
    out[..., 1:n_grid] = 0.5 * scipy.fft.dst(y, type=1, axis=-1)
    return out


def _cosine_series(b: np.ndarray, n_grid: int) -> np.ndarray:
    """sum_m b[..., m - 1] cos(pi m n / N) at n = 0 ... N (type-I DCT; b holds m = 1 ... n_r < N)."""
    z = np.zeros(b.shape[:-1] + (n_grid + 1,))
    z[..., 1:b.shape[-1] + 1] = b
    return 0.5 * scipy.fft.dct(z, type=1, axis=-1)


def _line_series(track: TrackModel, coef: np.ndarray, speed: float, order: int, n_grid: int) -> np.ndarray:
    """(LS2)'s line sum_m [c0 phi_m + v c1 phi_m' + v^2 c2 phi_m''] on the grid x_n = n L / N, n = 0 ... N, for
    coefficients ``coef`` (3, ..., n_r): phi_m = s sin(k_m x), phi_m' = s k_m cos(k_m x),
    phi_m'' = -s k_m^2 sin(k_m x)."""
    nr = coef.shape[-1]
    k = track.rail_modes.wavenumbers[:nr]
    s = track.rail_scale
    a = coef[0] - (speed**2 * k**2 * coef[2] if order >= 2 else 0.0)
    out = _sine_series(s * a, n_grid)
    if order >= 1:
        out += _cosine_series(s * speed * k * coef[1], n_grid)
    return out


def _flex_series(track: TrackModel, flex: np.ndarray, speed: float, order: int, o_j: float, o_k: float,
                 n_grid: int) -> np.ndarray:
    """Rail displacement under the wheel at x + o_j per newton at x + o_k, (LS2) with the rail mode values at
    x + o_j as the readout, on the grid x_n = n L / N (n = 0 ... N).

    F(x) = s sum_{m,l} sin(k_m (x + o_j)) [a_ml sin(k_l (x + o_k)) + b_ml cos(k_l (x + o_k))], with
    a = s (A0 - v^2 k_l^2 A2) and b = s v k_l A1, is a Fourier series in x with wavenumbers (m -+ l) pi / L
    (products to sums); its coefficients are summed exactly and the series is evaluated by one DCT and
    one DST.  Exact at every grid point, O(n_r^2 + N log N)."""
    nr = flex.shape[-1]
    k = track.rail_modes.wavenumbers[:nr]
    s = track.rail_scale
    kappa = np.pi / track.length_m
    a = s * (flex[0] - (speed**2 * k[None, :]**2 * flex[2] if order >= 2 else 0.0))
    b = s * speed * k[None, :] * flex[1] if order >= 1 else np.zeros_like(a)
    m = np.arange(1, nr + 1)[:, None]
    l = np.arange(1, nr + 1)[None, :]
    n_p = 2 * nr + 1
    c_coef = np.zeros(n_p)
    s_coef = np.zeros(n_p)
    # sin A sin B = (cos(A - B) - cos(A + B)) / 2, sin A cos B = (sin(A + B) + sin(A - B)) / 2, with
    # A -+ B = p kappa x + theta; a negative p is folded onto |p| (cos even, sin odd in x)
    for sign in (-1, 1):
        p = (m + sign * l).ravel()
        th = (kappa * (m * o_j + sign * l * o_k)).ravel()
        ct, st = np.cos(th), np.sin(th)
        av, bv = a.ravel(), b.ravel()
        if sign < 0:
            cw = av * ct + bv * st
            sw = np.sign(p) * (-av * st + bv * ct)
        else:
            cw = -av * ct + bv * st
            sw = av * st + bv * ct
        c_coef += np.bincount(np.abs(p), weights=cw, minlength=n_p)
        s_coef += np.bincount(np.abs(p), weights=sw, minlength=n_p)
    c_coef *= 0.5 * s
    s_coef *= 0.5 * s
    z = np.zeros(n_grid + 1)
    z[:n_p] = c_coef
    z[0] *= 2.0
    out = 0.5 * scipy.fft.dct(z, type=1)
    out += _sine_series(s_coef[1:], n_grid)
    return out


def tables(track: TrackModel, expansion: SlowExpansion, wheel_offsets: np.ndarray, speed: float,
           x_c_range: tuple[float, float], fasteners: np.ndarray, reach_m: float, order: int = DEFAULT_ORDER,
           flex_step_m: float = FLEX_STEP_M, line_step_m: float = LINE_STEP_M) -> LowSpeedTables:
    """The kernel's tables (:class:`vtdaf.model.kernels.layout.LowSpeedTables`) for one speed [m/s].

    ``flex`` covers car-centre positions ``x_c_range`` [m]; ``lines`` the fasteners ``fasteners`` (the others
    stay zero) for loads within ``reach_m`` of them (the stress window plus the car's half length).
    """
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")
    length = track.length_m
    off = np.asarray(wheel_offsets, dtype=float)

    # --- rail displacement under wheel j per newton at wheel k, car centre on the flex grid ---
    n_fg = grid_points(length, flex_step_m)
    hf = length / n_fg
    c_lo = max(int(np.floor(x_c_range[0] / hf)) - 3, 0)
    c_hi = min(int(np.ceil(x_c_range[1] / hf)) + 3, n_fg)
    flex = np.empty((c_hi - c_lo + 1, N_WHEELS, N_WHEELS))
    for j in range(N_WHEELS):
        for k in range(N_WHEELS):
            flex[:, j, k] = _flex_series(track, expansion.flex, speed, order, off[j], off[k], n_fg)[c_lo:c_hi + 1]

    # --- influence lines of the readouts under each fastener, on the line grid ---
    n_lg = grid_points(length, line_step_m)
    hl = length / n_lg
    n_loc = int(np.ceil(2 * reach_m / hl)) + 8
    line_start = (np.floor((track.fastener_x - reach_m) / hl) - 4).astype(np.int64)
    lines = np.zeros((track.n_dst, n_loc, N_READ))
    fasteners = np.asarray(fasteners, dtype=np.int64)
    for blk in np.array_split(fasteners, max(1, fasteners.size // 32)):
        if blk.size == 0:
            continue
        coef = expansion.lines[:, blk]                                     # (3, n_blk, N_READ, n_r)
        vals = _line_series(track, coef, speed, order, n_lg)              # (n_blk, N_READ, N + 1)
        for a, i in enumerate(blk):
            src = np.arange(line_start[i], line_start[i] + n_loc)
            ok = (src >= 0) & (src <= n_lg)
            lines[i, ok, :] = vals[a][:, src[ok]].T
    return LowSpeedTables(flex=flex, flex_x0=float(c_lo * hf), flex_dx=float(hf), lines=lines,
                          line_start=line_start, line_dx=float(hl))


def car_stability(car: HalfCar, flex: np.ndarray, load_factor: float = 2.0, safety: float = 0.95) -> StabilityLimit:
    """Stable step of Zhai's method for the half car on the quasi-static track.

    Linearised as :func:`vtdaf.model.system.stable_time_step` linearises the contact (at ``load_factor``
    times the static wheel load): each wheel sits on its Hertz spring k_H in series with the track, whose
    flexibility under the four wheels is ``flex`` (4, 4) [m/N], so the wheels see the stiffness
    (I + k_H F)^-1 k_H.  The limit is that of the highest mode of the ten-DOF system at its damping ratio
    (:func:`vtdaf.model.system.critical_omega_dt`), times ``safety``.  ``flex`` (n, 4, 4) gives the limit at
    the stiffest of those car positions (over a fastener, and near the track's ends).
    """
    from vtdaf.model.kernels.layout import VEH_G_HERTZ, Z_WHEEL

    flex = np.asarray(flex, dtype=float).reshape(-1, N_WHEELS, N_WHEELS)
    k_s, c = suspension_matrices(car)
    kh = hertz_stiffness(load_factor * car.static_wheel_load, car.veh[VEH_G_HERTZ])
    k = np.repeat(k_s[None], flex.shape[0], axis=0)
    w = slice(Z_WHEEL, Z_WHEEL + N_WHEELS)
    k[:, w, w] += np.linalg.solve(np.eye(N_WHEELS) + kh * flex, np.broadcast_to(kh * np.eye(N_WHEELS), flex.shape))
    k = 0.5 * (k + np.swapaxes(k, 1, 2))
    m_half = 1.0 / np.sqrt(car.masses)
    w2, vec = np.linalg.eigh(m_half[None, :, None] * k * m_half[None, None, :])
    n = int(np.argmax(w2[:, -1]))            # the car position with the highest frequency
    omega = float(np.sqrt(w2[n, -1]))
    top = vec[n, :, -1]
    xi = float(top @ (m_half[:, None] * c * m_half[None, :]) @ top / (2 * omega))
    labels = ["car body"] * 2 + ["bogie"] * 4 + ["wheel"] * N_WHEELS
    assert len(labels) == N_VEH_DOF
    where = labels[int(np.argmax(np.abs(top)))]
    return StabilityLimit(safety * critical_omega_dt(xi) / omega, omega, xi, f"{where} on the quasi-static track")
