"""Least-squares fits of the predictor's curves to a (v, λ) grid (paper Sections 4.2-4.3): the
piecewise-linear speed indices (the form of Eqs. 17-18), the linear-exponential and cubic irregularity
indices (Eqs. 21-22) and the quasi-static/dynamic boundaries (Eqs. 13-14).

Each fit returns a frozen result that evaluates its curve with the forms of :mod:`vtdaf.stats.predictor_curves`
(so a fitted curve and the predictor can never disagree about a formula), with its SSE, R² and n.

Symbols and units as in :mod:`vtdaf.stats.predictor_curves`.  Pure numpy/scipy: no I/O, no plotting.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from vtdaf import paper
from vtdaf.stats.predictor_curves import (
    boundary_lambda,
    check_piecewise,
    check_speed,
    cubic_through_origin,
    linear_exponential,
    piecewise_linear,
)

__all__ = [
    "FIRST_SEGMENT_MODES",
    "PiecewiseLinearFit",
    "LinearExponentialFit",
    "CubicFit",
    "BoundaryFit",
    "fit_piecewise_linear",
    "fit_linear_exponential",
    "fit_cubic_through_origin",
    "fit_boundary",
]

FIRST_SEGMENT_MODES = ("zero", "through_origin", "free")


def _as_xy(x, y, xname: str, yname: str, min_n: int):
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size != y.size:
        raise ValueError(f"{xname} and {yname} must have the same length, got {x.size} and {y.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError(f"{xname} and {yname} must be finite (no NaN)")
    if x.size < min_n:
        raise ValueError(f"need at least {min_n} ({xname}, {yname}) points, got {x.size}")
    return x, y


def _r2(y: np.ndarray, sse: float) -> float:
    """R² = 1 − SSE/SST with SST about the mean of y (also for fits through the origin)."""
    sst = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - sse / sst if sst > 0 else float("nan")


def _lstsq(X: np.ndarray, y: np.ndarray):
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    sse = float(np.sum((X @ coef - y) ** 2))
    return coef, sse


@dataclass(frozen=True)
class PiecewiseLinearFit:
    """Least-squares piecewise-linear speed index (form of paper Eqs. 17–18).

    Attributes
    ----------
    breakpoints : tuple of float
        [km h⁻¹].
    slopes, intercepts : tuple of float
        Per segment [h km⁻¹] and [-].
    first_segment : str
        Constraint on segment 0 (``"zero"``, ``"through_origin"``, ``"free"``).
    continuous : bool
        Whether adjacent segments were forced to meet at the breakpoints.
    sse, r2 : float
        Residual sum of squares and R² (about the mean) of the index [-].
    n : int
        Number of points.
    """

    breakpoints: tuple
    slopes: tuple
    intercepts: tuple
    first_segment: str
    continuous: bool
    sse: float
    r2: float
    n: int

    def __call__(self, v):
        """Evaluate the fitted index at speed(s) v [km h⁻¹]."""
        return piecewise_linear(v, self.breakpoints, self.slopes, self.intercepts)


def _first_columns(v: np.ndarray, mode: str) -> list[np.ndarray]:
    """Design columns (intercept, slope) of segment 0 for a first-segment constraint."""
    if mode == "zero":
        return []
    if mode == "through_origin":
        return [v]
    return [np.ones_like(v), v]


def _piecewise_design(v, bp, mode, continuous):
    """Design matrix and a map from its coefficients to per-segment (slopes, intercepts)."""
    seg = np.searchsorted(bp, v, side="left")
    k = bp.size
    if continuous:
        cols = _first_columns(v, mode) + [np.maximum(v - b, 0.0) for b in bp]
    else:
        m0 = (seg == 0).astype(float)
        cols = [c * m0 for c in _first_columns(v, mode)]
        for j in range(1, k + 1):
            m = (seg == j).astype(float)
            cols += [m, m * v]
    n0 = len(_first_columns(v, mode))

    def to_segments(beta):
        if mode == "zero":
            s0, i0 = 0.0, 0.0
        elif mode == "through_origin":
            s0, i0 = beta[0], 0.0
        else:
            i0, s0 = beta[0], beta[1]
        slopes, intercepts = [s0], [i0]
        for j in range(k):
            if continuous:
                # each hinge (v − b_j)₊ adds its slope and keeps the line continuous at b_j
                slopes.append(slopes[-1] + beta[n0 + j])
                intercepts.append(intercepts[-1] - beta[n0 + j] * bp[j])
            else:
                intercepts.append(beta[n0 + 2 * j])
                slopes.append(beta[n0 + 2 * j + 1])
        return tuple(float(s) for s in slopes), tuple(float(i) for i in intercepts)

    return np.column_stack(cols) if cols else np.zeros((v.size, 0)), seg, to_segments


def _piecewise_lsq(v, y, bp, mode, continuous):
    """(sse, slopes, intercepts) for fixed breakpoints, or None when a segment is underdetermined."""
    X, seg, to_segments = _piecewise_design(v, bp, mode, continuous)
    if not continuous:
        need0 = {"zero": 0, "through_origin": 1, "free": 2}[mode]
        counts = [np.unique(v[seg == j]).size for j in range(bp.size + 1)]
        if counts[0] < need0 or any(cnt < 2 for cnt in counts[1:]):
            return None
    if X.shape[1] and np.linalg.matrix_rank(X) < X.shape[1]:
        return None
    beta, sse = _lstsq(X, y) if X.shape[1] else (np.zeros(0), float(np.sum(y**2)))
    return (sse, *to_segments(beta))


def fit_piecewise_linear(v, I, breakpoints, first_segment: str = "zero", *, continuous: bool = False,
                         optimise_breakpoints: bool = False, candidates=None) -> PiecewiseLinearFit:
    """Least-squares piecewise-linear speed index I(v), the form of paper Eqs. 17–18.

    Segment 0 ([0, b₁]) is constrained by ``first_segment``: ``"zero"`` (I ≡ 0, Eq. 17, where the
    dynamic effect below 100 km/h is neglected), ``"through_origin"`` (I = s₀v, Eq. 18, since
    β(0, λ) = 0), or ``"free"``. The other segments are free lines, fitted independently to
    their own points unless ``continuous`` forces adjacent segments to meet at the breakpoints
    (the printed Eqs. 17–18 happen to be continuous).

    Parameters
    ----------
    v : array_like
        Speeds ≥ 0 [km h⁻¹].
    I : array_like
        Index values at those speeds [-] (e.g. from :func:`speed_index_mu`), same length.
    breakpoints : sequence of float or int
        Breakpoints [km h⁻¹]; with ``optimise_breakpoints`` only their number is used (an int
        is accepted).
    first_segment : {"zero", "through_origin", "free"}
        Constraint on segment 0.
    continuous : bool
        Force continuity at the breakpoints (hinge basis) instead of independent segments.
    optimise_breakpoints : bool
        Choose the breakpoints that minimise SSE by exhaustive search over ``candidates``.
    candidates : array_like, optional
        Candidate breakpoints [km h⁻¹]; by default the distinct speeds in ``v`` except the
        largest. With independent segments SSE only changes when a breakpoint passes a data
        speed, so the data speeds are the complete candidate set; with ``continuous`` a finer
        grid can lower SSE further. Prefer ``continuous=True`` for the search: with independent
        segments the data speed at a kink of continuous data lies on both lines, so breakpoints
        one data speed apart fit equally well and the search cannot tell them apart.

    Returns
    -------
    PiecewiseLinearFit

    Raises
    ------
    ValueError
        For mismatched or non-finite input, an unknown ``first_segment``, or a segment with
        too few distinct speeds to fit.
    """
    if first_segment not in FIRST_SEGMENT_MODES:
        raise ValueError(f"first_segment must be one of {FIRST_SEGMENT_MODES}, got {first_segment!r}")
    v, y = _as_xy(v, I, "v", "I", 3)
    check_speed(v)

    if optimise_breakpoints:
        k = int(breakpoints) if np.ndim(breakpoints) == 0 else len(breakpoints)
        cand = np.unique(v)[:-1] if candidates is None else np.unique(np.asarray(candidates, dtype=float))
        cand = cand[cand > 0]
        n_combos = sum(1 for _ in itertools.combinations(range(cand.size), k)) if cand.size < 60 else None
        if n_combos is None or n_combos > 200_000:
            raise ValueError(f"too many breakpoint combinations for {cand.size} candidates; pass fewer candidates")
        best = None
        for combo in itertools.combinations(cand, k):
            res = _piecewise_lsq(v, y, np.asarray(combo), first_segment, continuous)
            if res is not None and (best is None or res[0] < best[1][0]):
                best = (np.asarray(combo), res)
        if best is None:
            raise ValueError("no breakpoint combination leaves every segment with enough distinct speeds")
        bp, (sse, slopes, intercepts) = best
    else:
        bp = np.asarray(breakpoints, dtype=float).ravel()
        check_piecewise(bp, [0] * (bp.size + 1), [0] * (bp.size + 1), name="breakpoints")
        res = _piecewise_lsq(v, y, bp, first_segment, continuous)
        if res is None:
            raise ValueError(
                f"breakpoints {bp.tolist()} leave a segment with too few distinct speeds "
                f"(a free segment needs 2, a through-origin first segment 1)"
            )
        sse, slopes, intercepts = res
    return PiecewiseLinearFit(tuple(float(b) for b in bp), slopes, intercepts, first_segment, bool(continuous),
                              sse, _r2(y, sse), v.size)


def _fit_exp_separable(x, y, basis, sign, scale_range):
    """Least squares of y = basis·θ + A·exp(sign·x/s) by variable projection on s.

    For fixed s the model is linear in (θ, A), so only the scale s is searched: a log grid
    followed by a bounded scalar refinement. Returns (theta, A, s, sse).
    """
    def solve(log_s):
        e = np.exp(sign * x / np.exp(log_s))
        norm = np.max(np.abs(e))  # keep the exponential column O(1) for a well-conditioned lstsq
        if not np.isfinite(norm) or norm == 0.0:
            return np.inf, None, None  # scale so extreme that the column under- or overflows
        X = np.column_stack(basis + [e / norm])
        coef, sse = _lstsq(X, y)
        return sse, coef[:-1], coef[-1] / norm

    lo, hi = np.log(scale_range[0]), np.log(scale_range[1])
    grid = np.linspace(lo, hi, 241)
    sses = np.array([solve(g)[0] for g in grid])
    i = int(np.argmin(sses))
    bracket = (grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)])
    res = optimize.minimize_scalar(lambda g: solve(g)[0], bounds=bracket, method="bounded",
                                   options={"xatol": 1e-10})
    log_s = res.x if res.fun <= sses[i] else grid[i]
    sse, theta, amp = solve(log_s)
    return theta, amp, float(np.exp(log_s)), sse


@dataclass(frozen=True)
class LinearExponentialFit:
    """Least-squares I_μλ = a(λ − λ₀) + b·exp((λ − λ₀)/c), form of paper Eq. 21.

    Attributes
    ----------
    a, b, c : float
        Coefficients [-].
    lam0 : float
        Centre λ₀ [-].
    sse, r2 : float
        Residual sum of squares and R² of the index [-].
    n : int
        Number of points.
    """

    a: float
    b: float
    c: float
    lam0: float
    sse: float
    r2: float
    n: int

    def __call__(self, lam):
        return linear_exponential(lam, self.a, self.b, self.c, self.lam0)


def fit_linear_exponential(lam, I, lam0: float = paper.LAM_MID, c_range=(1e-3, 10.0)) -> LinearExponentialFit:
    """Fit the location-irregularity index of paper Eq. 21 (a, b, c) by least squares.

    Parameters
    ----------
    lam : array_like
        Track-spectrum cumulative probabilities [-].
    I : array_like
        Index values I_μλ [-] (e.g. from :func:`irregularity_index_mu`).
    lam0 : float
        Centre of the form, the characteristic λ = 0.632 [-].
    c_range : (float, float)
        Search range of the exponential scale c [-].

    Returns
    -------
    LinearExponentialFit
    """
    lam, y = _as_xy(lam, I, "lam", "I", 4)
    x = lam - lam0
    (a,), b, c, sse = _fit_exp_separable(x, y, [x], +1.0, c_range)
    return LinearExponentialFit(float(a), float(b), c, float(lam0), sse, _r2(y, sse), lam.size)


@dataclass(frozen=True)
class CubicFit:
    """Least-squares I_βλ = c₁λ + c₂λ² + c₃λ³, form of paper Eq. 22.

    Attributes
    ----------
    c1, c2, c3 : float
        Coefficients [-].
    sse, r2 : float
        Residual sum of squares and R² (about the mean, although the fit has no intercept).
    n : int
        Number of points.
    """

    c1: float
    c2: float
    c3: float
    sse: float
    r2: float
    n: int

    def __call__(self, lam):
        return cubic_through_origin(lam, self.c1, self.c2, self.c3)


def fit_cubic_through_origin(lam, I) -> CubicFit:
    """Fit the scale-irregularity index of paper Eq. 22 by linear least squares.

    The cubic has no constant term because β(v, 0) = 0 makes I_βλ(0) = 0 (Eq. 20).

    Parameters
    ----------
    lam : array_like
        Track-spectrum cumulative probabilities [-].
    I : array_like
        Index values I_βλ [-] (e.g. from :func:`irregularity_index_beta`).
    """
    lam, y = _as_xy(lam, I, "lam", "I", 4)
    (c1, c2, c3), sse = _lstsq(np.column_stack([lam, lam**2, lam**3]), y)
    return CubicFit(float(c1), float(c2), float(c3), sse, _r2(y, sse), lam.size)


@dataclass(frozen=True)
class BoundaryFit:
    """Least-squares boundary λ = a·exp(−v/b) + c, form of paper Eqs. 13–14.

    Attributes
    ----------
    a : float
        Amplitude [-].
    b : float
        Decay speed [km h⁻¹].
    c : float
        Offset [-] (0 unless fitted).
    sse, r2 : float
        Residual sum of squares and R² in λ [-].
    n : int
        Number of crossing points used.
    v_cross, lam_cross : tuple of float
        The crossing speeds [km h⁻¹] and their λ [-] the curve was fitted to.
    """

    a: float
    b: float
    c: float
    sse: float
    r2: float
    n: int
    v_cross: tuple
    lam_cross: tuple

    def __call__(self, v):
        return boundary_lambda(v, self.a, self.b, self.c)


def _first_crossing(v: np.ndarray, y: np.ndarray, threshold: float):
    """Speed where y(v) first rises through threshold, linearly interpolated; None if it does not."""
    above = y >= threshold
    if above[0] or not above.any():
        return None  # dynamic already at the lowest speed, or never: the crossing is not bracketed
    j = int(np.argmax(above))
    return v[j - 1] + (threshold - y[j - 1]) * (v[j] - v[j - 1]) / (y[j] - y[j - 1])


def fit_boundary(v, lam, values, threshold: float, *, fit_offset: bool = False,
                 b_range=(1.0, 1.0e4)) -> BoundaryFit:
    """Quasi-static/dynamic boundary from a (λ, v) grid of μ or β, form of paper Eqs. 13–14.

    For each λ the speed where ``values`` first rises through ``threshold`` (μ = 1.01 for
    Eq. 13, β = 0.01 for Eq. 14) is found by linear interpolation in v; λ = a·exp(−v/b) + c is
    then fitted to those (v, λ) points by least squares in λ. Rows that never cross, or are
    already above the threshold at the lowest speed, have no bracketed crossing and are left out.

    Parameters
    ----------
    v : array_like
        Strictly increasing speeds of the grid columns [km h⁻¹].
    lam : array_like
        λ of the grid rows [-].
    values : array_like
        Grid of μ or β, shape (len(lam), len(v)) [-].
    threshold : float
        Level that defines the boundary [-].
    fit_offset : bool
        Fit c as well (Eq. 14) instead of fixing c = 0 (Eq. 13).
    b_range : (float, float)
        Search range of the decay speed b [km h⁻¹].

    Returns
    -------
    BoundaryFit

    Raises
    ------
    ValueError
        For a malformed grid or too few crossings to fit.
    """
    v = np.asarray(v, dtype=float).ravel()
    lam = np.asarray(lam, dtype=float).ravel()
    values = np.asarray(values, dtype=float)
    if values.shape != (lam.size, v.size):
        raise ValueError(f"values must have shape (len(lam), len(v)) = {(lam.size, v.size)}, got {values.shape}")
    if v.size < 2 or np.any(np.diff(v) <= 0):
        raise ValueError("v must hold at least 2 strictly increasing speeds [km/h]")
    if not np.all(np.isfinite(values)):
        raise ValueError("values must be finite (no NaN)")
    pts = [(vc, lk) for lk, row in zip(lam, values) if (vc := _first_crossing(v, row, threshold)) is not None]
    n_par = 3 if fit_offset else 2
    if len(pts) <= n_par:
        raise ValueError(f"only {len(pts)} lam rows cross threshold={threshold}; need more than {n_par}")
    vc, lc = (np.array(t) for t in zip(*pts))
    basis = [np.ones_like(vc)] if fit_offset else []
    theta, a, b, sse = _fit_exp_separable(vc, lc, basis, -1.0, b_range)
    c = float(theta[0]) if fit_offset else 0.0
    return BoundaryFit(float(a), b, c, sse, _r2(lc, sse), vc.size, tuple(vc.tolist()), tuple(lc.tolist()))
