"""The slab track of one rail, in modal coordinates.

Layout (paper Table 2, Sec. 2.1): a rail on discrete fasteners every ``l_s`` = 0.63 m; track slabs of 5.6 m
at a 5.67 m pitch (9 fasteners each, 0.07 m joints); concrete bases of 16.99 m at a 17.01 m pitch (3 slabs
each, 0.02 m joints); the SCC layer between slab and base and the subgrade under the base are continuous
spring-dampers.  54 slabs give 306.18 m = 486 fastener spacings, and the fasteners stand at
``x_i = (i + 1/2) l_s``, i = 0 ... 485, centred on their slabs.

Modal representation (the approach of [Zhai2020], ch. 2):

* Rail: Euler-Bernoulli beam simply supported at both track ends, modes
  ``phi_k(x) = sin(k pi x / L) / sqrt(m_r L / 2)`` (unit modal mass), k = 1 ... N_r.  With fasteners at
  ``(i + 1/2) l_s`` the rail at every fastener is a type-III discrete sine transform of the modal
  coordinates and the generalised fastener forces a type-II one, so the rail-fastener coupling costs
  O(N log N) per step instead of O(N^2).
* Slabs and bases: free-free Euler-Bernoulli beams.  Their modes come from a Hermite-cubic finite-element
  eigen-solution (consistent mass), so that the rigid-body pair and the bending modes are found, not
  assumed; the test suite checks the bending frequencies against the closed form.
* One continuous base (``track.base_continuity = continuous``): sine modes of a beam simply supported at
  the track ends, like the rail (:class:`SineModes`; ``solver.continuous_base_shapes = sine``, the default).
  A free-free FE base over the whole track (``free_free_fe``) is kept as the reference on short tracks.

The planar model carries one rail and half the car.  With ``track.layer_values = whole_track`` the SCC and
subgrade values of Table 2 are for the whole track and one rail takes half of them; slab and base
mass and bending stiffness are likewise halved; stresses divide the per-rail force by half the width.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg import eigh

from vtdaf.model.analytical import winkler_xi
from vtdaf.model.params import ModelConfig

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)  # exact for degree-7 polynomials (cubic x cubic)


@dataclass(frozen=True)
class BeamModes:
    """Free-free modes of a uniform Euler-Bernoulli beam from a Hermite-cubic FE eigen-solution.

    Mode shapes are normalised to unit modal mass: ``int m phi_m phi_n dx = delta_mn``.
    """

    length_m: float
    mass_per_length_kg_m: float
    bending_stiffness_N_m2: float
    omega2: np.ndarray  # (n_modes,) squared circular frequencies [rad^2/s^2]
    nodal: np.ndarray   # (2 * n_nodes, n_modes) nodal values (w, theta) of each mode
    n_elements: int

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.omega2, 0.0)) / (2.0 * np.pi)

    def shape(self, x_local: np.ndarray) -> np.ndarray:
        """Mode values at local positions ``x_local`` in [0, length] [m]; returns (len(x), n_modes)."""
        x = np.asarray(x_local, dtype=float)
        h = self.length_m / self.n_elements
        e = np.clip(np.floor(x / h).astype(int), 0, self.n_elements - 1)
        xi = x / h - e
        n1 = 1 - 3 * xi**2 + 2 * xi**3
        n2 = (xi - 2 * xi**2 + xi**3) * h
        n3 = 3 * xi**2 - 2 * xi**3
        n4 = (-(xi**2) + xi**3) * h
        d = self.nodal
        return (n1[:, None] * d[2 * e] + n2[:, None] * d[2 * e + 1]
                + n3[:, None] * d[2 * e + 2] + n4[:, None] * d[2 * e + 3])


@dataclass(frozen=True)
class SineModes:
    """Modes of a uniform Euler-Bernoulli beam simply supported at x = 0 and x = L (one continuous base).

    ``phi_k(x) = sin(k pi x / L) / sqrt(m L / 2)`` (unit modal mass), ``omega_k^2 = EI (k pi / L)^4 / m``,
    k = 1 ... n_modes.  Why sine modes: the base of a long track is in effect infinite.  Under the car its
    deflection decays within a few characteristic lengths (4 EI / k_s)^(1/4) = 1.3 m (see
    :func:`continuous_base_mode_count`), so the end condition shapes the deflection only within a few metres
    of the track ends, which the car never reaches (``solver.start_offset_m`` = 43 m); simply supported
    ends give closed-form modes and overlap integrals for any track length, where a free-free FE base of
    306 m would need an eigenproblem of thousands of DOFs.  The rigid-body modes of a free-free base are
    not missed: the loaded base deflects over a few metres, never as a whole.

    ``n_elements`` is not a mesh: it cuts the beam into quadrature pieces of at most 1/16 of the shortest
    wavelength for :func:`_overlap_integral` (4-point Gauss-Legendre on sin x cubic: relative error < 1e-9).
    """

    length_m: float
    mass_per_length_kg_m: float
    bending_stiffness_N_m2: float
    omega2: np.ndarray  # (n_modes,) squared circular frequencies [rad^2/s^2]
    n_elements: int

    @property
    def scale(self) -> float:
        """1 / sqrt(m L / 2) [kg^-1/2]: unit modal mass."""
        return 1.0 / np.sqrt(self.mass_per_length_kg_m * self.length_m / 2.0)

    @property
    def wavenumbers(self) -> np.ndarray:
        """k pi / L [rad/m], k = 1 ... n_modes."""
        return np.arange(1, self.omega2.size + 1) * (np.pi / self.length_m)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(self.omega2) / (2.0 * np.pi)

    def shape(self, x_local: np.ndarray) -> np.ndarray:
        """Mode values at positions ``x_local`` in [0, length] [m]; returns (len(x), n_modes)."""
        out = np.outer(np.asarray(x_local, dtype=float), self.wavenumbers)
        np.sin(out, out=out)
        out *= self.scale
        return out


def sine_modes(length_m: float, mass_per_length: float, ei: float, n_modes: int) -> SineModes:
    """The ``n_modes`` lowest modes of a simply supported uniform beam of ``length_m`` [m] (closed form): the
    rail's modes and those of one continuous base."""
    k = np.arange(1, n_modes + 1)
    pieces = int(np.ceil(16 * n_modes / 2))  # shortest wavelength 2 L / n_modes, 16 pieces per wavelength
    return SineModes(length_m, mass_per_length, ei, ei * (k * np.pi / length_m) ** 4 / mass_per_length, pieces)


def sine_overlap(modes: SineModes, lo, hi) -> np.ndarray:
    """sum_i int_{lo_i}^{hi_i} phi_m phi_n dx of simply supported sine modes, in closed form [1/kg];
    (n_modes, n_modes).  ``lo``, ``hi``: interval ends [m] (scalars or arrays of the same length).

    sin(a x) sin(b x) = (cos((a - b) x) - cos((a + b) x)) / 2 with a, b = m pi / L, n pi / L, so the matrix
    is Toeplitz minus Hankel in the mode numbers: ``s^2 / 2 (T_|m-n| - T_(m+n))`` with
    T_j = sum_i int cos(j pi x / L) dx = sum_i h_i cos(j pi x_i / L) sinc(j h_i / 2 L) (numpy's
    normalised sinc, exact at j = 0; h_i, x_i the length and midpoint of interval i).
    """
    lo, hi = np.atleast_1d(np.asarray(lo, dtype=float)), np.atleast_1d(np.asarray(hi, dtype=float))
    h, mid = hi - lo, 0.5 * (hi + lo)
    n = modes.omega2.size
    c = np.arange(2 * n + 1)[:, None] * (np.pi / modes.length_m)
    t = (h * np.cos(c * mid) * np.sinc(c * h / (2.0 * np.pi))).sum(axis=1)
    k = np.arange(1, n + 1)
    return 0.5 * modes.scale**2 * (t[np.abs(k[:, None] - k[None, :])] - t[k[:, None] + k[None, :]])


def characteristic_length_m(ei: float, k: float) -> float:
    """Characteristic length (4 EI / k)^(1/4) [m] of a beam of EI [N m^2] on a Winkler bed k [N/m^2]
    (paper Eq. 10: 1 / xi); the deflection under a point load decays as exp(-x / l) cos(x / l)."""
    return 1.0 / winkler_xi(k, ei)


def continuous_base_mode_count(length_m: float, ei: float, k_sub: float) -> int:
    """Sine modes of a continuous base for a converged subgrade stress: wavelengths down to l_c.

    The base rests on the subgrade, so its deflection under the car is a bowl of characteristic length
    l_c = (4 EI_b / k_s)^(1/4) (paper Eq. 10; 1.28 m per rail with the defaults), whose own wavelength is
    2 pi l_c = 8 m (the SCC and the slab above only lengthen it).  A base mode of wavenumber kappa answers
    a load of that wavenumber with 1 / (EI_b kappa^4 + k); at the wavelength l_c (kappa l_c = 2 pi) the
    bending term is 390 k, and the truncated tail int_kappa^inf dq / (EI_b q^4) of a point load's
    deflection is 8 / (3 pi) (xi / kappa)^3 = 3e-3 of it (xi = 1 / l_c), far less under the slab-spread
    load the base carries.  Modes are kept down to the
    wavelength 2 L / n = l_c: n = ceil(2 L / l_c) (480 on the paper's 306.18 m track).  Measured on that
    track against 800 modes (tests/test_track.py), the static subgrade stress within 10 m of a
    bogie is off by 1-2 % with 150 modes, 1e-3 with 300 and 1.5e-4 with 480.  The highest mode then stands
    at 1.2 kHz, below the rail's 1.32 kHz that governs the stable time step (more modes would lower it:
    the step limit includes the base modes).
    """
    return int(np.ceil(2.0 * length_m / characteristic_length_m(ei, k_sub)))


def beam_fe_matrices(length_m: float, n_elements: int, mass_per_length: float, ei: float):
    """Global stiffness and consistent mass matrices of a free-free Hermite-cubic beam mesh."""
    h = length_m / n_elements
    ke = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = mass_per_length * h / 420.0 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    n = 2 * (n_elements + 1)
    k = np.zeros((n, n))
    m = np.zeros((n, n))
    for e in range(n_elements):
        sl = slice(2 * e, 2 * e + 4)
        k[sl, sl] += ke
        m[sl, sl] += me
    return k, m


def free_free_modes(length_m: float, mass_per_length: float, ei: float, n_modes: int,
                    element_length_m: float) -> BeamModes:
    """The ``n_modes`` lowest free-free modes (two rigid-body modes first) of a uniform beam.  Kept for the
    last few beams asked for (read-only arrays): a calibration builds many models whose slabs and bases do
    not change, and the generalised eigenproblem is a fifth of a small model's build."""
    return _free_free_modes(float(length_m), float(mass_per_length), float(ei), int(n_modes),
                            float(element_length_m))


@lru_cache(maxsize=16)
def _free_free_modes(length_m: float, mass_per_length: float, ei: float, n_modes: int,
                     element_length_m: float) -> BeamModes:
    n_el = max(4, int(np.ceil(length_m / element_length_m)))
    # Enough elements that the kept modes are converged: ~8 elements per half wavelength of the last mode.
    n_el = max(n_el, 4 * n_modes)
    k, m = beam_fe_matrices(length_m, n_el, mass_per_length, ei)
    # on one BLAS thread: the last bits of the modes depend on the threads, and the modes kept here are
    # used by every later build in the process (a calibration's points on one thread each, whatever
    # the models built before it)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        w2, vec = eigh(k, m, subset_by_index=[0, n_modes - 1])
    w2 = np.where(np.arange(n_modes) < 2, 0.0, w2)  # the rigid-body pair: round-off only
    w2.flags.writeable = False
    vec.flags.writeable = False
    return BeamModes(length_m, mass_per_length, ei, w2, vec, n_el)


def free_free_frequency_hz(mode: int, length_m: float, mass_per_length: float, ei: float) -> float:
    """Closed-form bending frequency of a free-free Euler-Bernoulli beam (mode 1 = first bending) [Hz].

    Roots of cos(bL) cosh(bL) = 1: 4.7300, 7.8532, 10.9956, then (n + 1/2) pi.
    """
    from scipy.optimize import brentq

    guess = (mode + 0.5) * np.pi
    bl = brentq(lambda b: np.cos(b) * np.cosh(b) - 1.0, guess - 0.3, guess + 0.3) if mode < 6 else guess
    return bl**2 / length_m**2 * np.sqrt(ei / mass_per_length) / (2 * np.pi)


@dataclass(frozen=True)
class TrackModel:
    """Geometry, per-rail properties and modal data of the track, ready for the kernels.

    Arrays are C-contiguous float64/int64.  Units SI.  ``k_*`` stiffness per rail, ``c_*`` damping per rail.
    """

    length_m: float
    n_rail_modes: int
    n_dst: int                       # number of fasteners = size of the sine transforms
    rail_omega2: np.ndarray          # (n_dst,) squared rail modal frequencies; modes > n_rail_modes inactive
    rail_modes: SineModes            # all n_dst sine modes of the simply supported rail
    rail_mass_kg_m: float
    rail_ei: float
    fastener_x: np.ndarray           # (n_f,)
    fastener_slab: np.ndarray        # (n_f,) slab index of each fastener
    fastener_base: np.ndarray        # (n_f,) base index under each fastener
    psi_f: np.ndarray                # (n_f, n_sm) slab mode values at the fasteners
    chi_f: np.ndarray                # (n_f, n_bm) base mode values under the fasteners
    slab_x0: np.ndarray              # (n_s,) slab start positions
    slab_modes: BeamModes
    base_x0: np.ndarray              # (n_b,) base start positions
    base_modes: BeamModes | SineModes  # SineModes for one continuous base (solver.continuous_base_shapes)
    slab_omega2: np.ndarray          # (n_sm,)
    base_omega2: np.ndarray          # (n_bm,)
    slab_scc_diag: np.ndarray        # (n_sm,) int_slab psi_m^2 dx  (= 1/m_slab for unit-mass modes)
    couple_slab: np.ndarray          # (n_pairs,) slab index of each slab-base overlap
    couple_base: np.ndarray          # (n_pairs,) base index
    couple_matrix: np.ndarray        # (n_pairs, n_sm, n_bm) int_overlap psi_m chi_n dx
    base_scc: np.ndarray             # (n_b, n_bm, n_bm) int_{slab-covered part} chi_m chi_n dx
    base_sub_diag: np.ndarray        # (n_bm,) int_base chi_m^2 dx (= 1/m_base)
    k_fastener: float
    c_fastener: float
    k_scc: float                     # per rail [N/m^2]
    c_scc: float
    k_sub: float
    c_sub: float
    slab_width_m: float              # width per rail that turns SCC force per metre into stress
    base_width_m: float              # width per rail that turns subgrade force per metre into stress

    @property
    def n_slabs(self) -> int:
        return len(self.slab_x0)

    @property
    def n_bases(self) -> int:
        return len(self.base_x0)

    @property
    def n_dof(self) -> int:
        return self.n_dst + self.n_slabs * self.psi_f.shape[1] + self.n_bases * self.chi_f.shape[1]

    @property
    def rail_scale(self) -> float:
        """1 / sqrt(m_r L / 2) [kg^-1/2]: the rail modes' unit-modal-mass factor."""
        return self.rail_modes.scale

    def rail_shape(self, x: np.ndarray) -> np.ndarray:
        """Rail mode values (len(x), n_dst) at positions x [m]; inactive modes are zero."""
        out = self.rail_modes.shape(x)
        out[:, self.n_rail_modes:] = 0.0
        return out


def _overlap_integral(modes_a: BeamModes, a0: float, modes_b: BeamModes, b0: float,
                      lo: float, hi: float) -> np.ndarray:
    """int_lo^hi phi_a(x - a0) phi_b(x - b0)^T dx in global coordinates, exact for the piecewise cubics.

    The interval is split at the element boundaries of both meshes and each piece integrated by 4-point
    Gauss-Legendre quadrature, exact for the degree-6 products of two Hermite cubics.
    """
    ha = modes_a.length_m / modes_a.n_elements
    hb = modes_b.length_m / modes_b.n_elements
    pts = np.concatenate([[lo, hi], a0 + ha * np.arange(modes_a.n_elements + 1),
                          b0 + hb * np.arange(modes_b.n_elements + 1)])
    pts = np.unique(pts[(pts >= lo) & (pts <= hi)])
    pts = pts[np.concatenate([[True], np.diff(pts) > 1e-12])]
    mid = 0.5 * (pts[1:] + pts[:-1])
    half = 0.5 * (pts[1:] - pts[:-1])
    x = (mid[:, None] + half[:, None] * _GAUSS_X[None, :]).ravel()
    w = (half[:, None] * _GAUSS_W[None, :]).ravel()
    fa = modes_a.shape(np.clip(x - a0, 0.0, modes_a.length_m))
    fb = modes_b.shape(np.clip(x - b0, 0.0, modes_b.length_m))
    return (fa * w[:, None]).T @ fb


@dataclass(frozen=True)
class PerRailBeams:
    """Mass [kg/m] and bending stiffness [N m^2] per metre of the slab and base carried by one rail, and the
    factor [-] on Table 2's SCC and subgrade values (1 when read per rail, 1/2 when read for the whole track)."""

    slab_mass_kg_m: float
    slab_ei_N_m2: float
    base_mass_kg_m: float
    base_ei_N_m2: float
    layer_factor: float


def per_rail_beams(cfg: ModelConfig) -> PerRailBeams:
    """The share of slab and base that the planar one-rail model carries (half of each, [Zhai2020] ch. 2)."""
    s, b = cfg.slab, cfg.base
    share = 0.5  # one rail of two: slab and base mass, bending stiffness and width are shared
    return PerRailBeams(
        slab_mass_kg_m=s.density_kg_m3 * s.width_m * s.height_m * share,
        slab_ei_N_m2=s.elastic_modulus_Pa * s.width_m * s.height_m**3 / 12.0 * share,
        base_mass_kg_m=b.density_kg_m3 * b.width_m * b.height_m * share,
        base_ei_N_m2=b.elastic_modulus_Pa * b.width_m * b.height_m**3 / 12.0 * share,
        layer_factor=0.5 if cfg.track.layer_values == "whole_track" else 1.0,
    )


def build_track(cfg: ModelConfig) -> TrackModel:
    """Assemble the per-rail modal track of a configuration."""
    r, f, s, b, t = cfg.rail, cfg.fastener, cfg.slab, cfg.base, cfg.track
    share = 0.5  # widths per rail, as in per_rail_beams
    beams = per_rail_beams(cfg)
    layer = beams.layer_factor
    length = t.n_slabs * s.pitch_m
    n_f = t.n_slabs * t.fasteners_per_slab
    fx = (np.arange(n_f) + 0.5) * f.spacing_m

    m_r = r.mass_per_length_kg_m
    ei_r = r.elastic_modulus_Pa * r.second_moment_m4
    rail = sine_modes(length, m_r, ei_r, n_f)
    n_rm = cfg.solver.rail_modes or n_f
    rail_w2 = rail.omega2.copy()
    rail_w2[n_rm:] = 0.0

    ms, eis = beams.slab_mass_kg_m, beams.slab_ei_N_m2
    mb, eib = beams.base_mass_kg_m, beams.base_ei_N_m2
    h_fe = cfg.solver.fe_element_length_m

    if t.slab_continuity == "continuous":
        slab_len = length
        slab_x0 = np.array([0.0])
    else:
        slab_len = s.length_m
        slab_x0 = np.arange(t.n_slabs) * s.pitch_m + 0.5 * (s.pitch_m - s.length_m)
    if t.base_continuity == "continuous":
        base_len = length
        base_x0 = np.array([0.0])
    else:
        base_len = b.length_m
        n_b = t.n_slabs // t.slabs_per_base
        base_x0 = np.arange(n_b) * b.pitch_m + 0.5 * (b.pitch_m - b.length_m)

    smodes = free_free_modes(slab_len, ms, eis, cfg.solver.slab_modes, h_fe)
    k_scc, k_sub = cfg.scc.stiffness_N_m2 * layer, cfg.subgrade.stiffness_N_m2 * layer
    sine_base = t.base_continuity == "continuous" and cfg.solver.continuous_base_shapes == "sine"
    if sine_base:
        n_bm = cfg.solver.continuous_base_modes or continuous_base_mode_count(base_len, eib, k_sub)
        bmodes = sine_modes(base_len, mb, eib, n_bm)
    else:
        bmodes = free_free_modes(base_len, mb, eib, cfg.solver.base_modes, h_fe)

    def owner(x0, blen, xs):
        idx = np.searchsorted(x0, xs, side="right") - 1
        idx = np.clip(idx, 0, len(x0) - 1)
        if np.any(xs < x0[idx] - 1e-9) or np.any(xs > x0[idx] + blen + 1e-9):
            raise ValueError("a fastener stands over a joint gap: check slab and base lengths and pitches")
        return idx

    f_slab = owner(slab_x0, slab_len, fx)
    f_base = owner(base_x0, base_len, fx)
    psi_f = smodes.shape(fx - slab_x0[f_slab])
    chi_f = bmodes.shape(fx - base_x0[f_base])

    pairs_s, pairs_b, mats, sine_cover = [], [], [], []
    base_scc = np.zeros((len(base_x0), bmodes.omega2.size, bmodes.omega2.size))
    for j, x0 in enumerate(slab_x0):
        for ib, y0 in enumerate(base_x0):
            lo, hi = max(x0, y0), min(x0 + slab_len, y0 + base_len)
            if hi <= lo:
                continue
            pairs_s.append(j)
            pairs_b.append(ib)
            mats.append(_overlap_integral(smodes, x0, bmodes, y0, lo, hi))
            if sine_base:
                sine_cover.append((lo, hi))
            else:
                base_scc[ib] += _overlap_integral(bmodes, y0, bmodes, y0, lo, hi)
    if sine_base:  # all the slab footprints on the one base at once (closed form)
        base_scc[0] = sine_overlap(bmodes, *np.array(sine_cover).T)
    # Unit-modal-mass modes are orthogonal over their whole beam, so these two are diagonal (1/m);
    # computed rather than assumed, and the kernels use their diagonals.
    slab_diag = np.diag(_overlap_integral(smodes, 0.0, smodes, 0.0, 0.0, slab_len)).copy()
    base_sub = np.diag(sine_overlap(bmodes, 0.0, base_len) if sine_base
                       else _overlap_integral(bmodes, 0.0, bmodes, 0.0, 0.0, base_len)).copy()

    return TrackModel(
        length_m=length, n_rail_modes=n_rm, n_dst=n_f, rail_omega2=rail_w2,
        rail_modes=rail, rail_mass_kg_m=m_r, rail_ei=ei_r,
        fastener_x=fx, fastener_slab=f_slab.astype(np.int64), fastener_base=f_base.astype(np.int64),
        psi_f=np.ascontiguousarray(psi_f), chi_f=np.ascontiguousarray(chi_f),
        slab_x0=slab_x0, slab_modes=smodes, base_x0=base_x0, base_modes=bmodes,
        slab_omega2=smodes.omega2.copy(), base_omega2=bmodes.omega2.copy(),
        slab_scc_diag=slab_diag, couple_slab=np.array(pairs_s, dtype=np.int64),
        couple_base=np.array(pairs_b, dtype=np.int64), couple_matrix=np.ascontiguousarray(np.array(mats)),
        base_scc=np.ascontiguousarray(base_scc), base_sub_diag=base_sub,
        k_fastener=f.stiffness_N_m, c_fastener=f.damping_N_s_m,
        k_scc=k_scc, c_scc=cfg.scc.damping_N_s_m2 * layer,
        k_sub=k_sub, c_sub=cfg.subgrade.damping_N_s_m2 * layer,
        slab_width_m=s.width_m * share,
        base_width_m=b.width_m * share,
    )


def laminated_track_properties(cfg: ModelConfig) -> dict:
    """Whole-track k, EI and b of Eq. 9 for a configuration: subgrade stiffness per metre of track, slab and
    base bending stiffnesses added (a laminated beam without composite action), base width."""
    beams = per_rail_beams(cfg)  # the one-rail model carries half of each: the whole track is twice that
    return {"k_N_m2": 2.0 * cfg.subgrade.stiffness_N_m2 * beams.layer_factor,
            "ei_N_m2": 2.0 * (beams.slab_ei_N_m2 + beams.base_ei_N_m2), "width_m": cfg.base.width_m}
