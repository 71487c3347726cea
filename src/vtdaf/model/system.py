"""The track's linear system assembled as matrices: static solves, influence lines and the stable time step.

The kernels never build these matrices; they evaluate the same forces element by element.  The matrices
serve what a per-step kernel cannot: the static state a run starts from, the exact quasi-static reference
sigma_0 of paper Eq. 11 (the v -> 0 limit), the highest natural frequency that bounds the time step, and an
independent check of the kernel's forces in the tests.

DOF order: active rail modes, then slab modes slab by slab, then base modes base by base.  The track's
modal mass matrix is the identity (unit-modal-mass modes).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.sparse.linalg import LinearOperator, eigsh

from vtdaf.model.kernels.layout import (N_WHEELS, TRACK_FULL, TRACK_RIGID_RAIL, TRACK_RIGID_SUBSTRUCTURE, VEH_CPZ,
                                        VEH_G_HERTZ, VEH_KPZ, VEH_MW)
from vtdaf.model.prepared import StabilityLimit, Sizes, split_dofs
from vtdaf.model.track import TrackModel
from vtdaf.model.vehicle import HalfCar, hertz_stiffness


@dataclass(frozen=True)
class TrackSystem:
    """Modal stiffness ``k`` and damping ``c`` of the track [per unit modal mass], and readout matrices."""

    k: np.ndarray
    c: np.ndarray
    rail_at_fasteners: np.ndarray   # (n_f, n_rail): rail displacement at each fastener from the rail DOFs
    slab_at_fasteners: np.ndarray   # (n_f, n_slab_dof): slab displacement from the slab DOFs
    base_at_fasteners: np.ndarray   # (n_f, n_base_dof): base displacement from the base DOFs
    n_rail: int
    n_slab_dof: int
    n_base_dof: int

    @cached_property
    def cholesky(self) -> tuple:
        """The Cholesky factor of ``k`` (``scipy.linalg.cho_factor``), made by the first static solve and
        reused by every other; a job that solves none (the frequency diagnosis) does without its n_dof^2
        doubles (15 MB on the paper's track)."""
        return cho_factor(self.k)

    @property
    def n_dof(self) -> int:
        return self.k.shape[0]

    def split(self, q: np.ndarray, track: TrackModel):
        """Split a DOF vector into (rail (n_dst,), slabs (n_s, n_sm), bases (n_b, n_bm)) kernel arrays."""
        return split_dofs(q, Sizes(self.n_rail, self.n_slab_dof, track.n_slabs, track.n_bases, track.n_dst))


def assemble(track: TrackModel) -> TrackSystem:
    """Assemble the modal track matrices from the model's mode values and overlap integrals."""
    n_f = track.n_dst
    nr = track.n_rail_modes
    n_sm = track.psi_f.shape[1]
    n_bm = track.chi_f.shape[1]
    ns = track.n_slabs * n_sm
    nb = track.n_bases * n_bm
    n = nr + ns + nb
    rail = track.rail_shape(track.fastener_x)[:, :nr]
    slab = np.zeros((n_f, ns))
    base = np.zeros((n_f, nb))
    for i in range(n_f):
        j, b = track.fastener_slab[i], track.fastener_base[i]
        slab[i, j * n_sm:(j + 1) * n_sm] = track.psi_f[i]
        base[i, b * n_bm:(b + 1) * n_bm] = track.chi_f[i]
    # Fasteners act on the relative rail-slab displacement: k_p (rail - slab)^T (rail - slab), by blocks.
    k = np.zeros((n, n))
    rs = slice(nr, nr + ns)
    k[:nr, :nr] = rail.T @ rail
    k[:nr, rs] = -(rail.T @ slab)
    k[rs, :nr] = k[:nr, rs].T
    k[rs, rs] = slab.T @ slab
    c = k * track.c_fastener
    k *= track.k_fastener
    k[np.arange(nr), np.arange(nr)] += track.rail_omega2[:nr]
    si = nr + np.arange(ns)
    k[si, si] += np.tile(track.slab_omega2, track.n_slabs) + track.k_scc * np.tile(track.slab_scc_diag, track.n_slabs)
    c[si, si] += track.c_scc * np.tile(track.slab_scc_diag, track.n_slabs)
    bi = nr + ns + np.arange(nb)
    k[bi, bi] += np.tile(track.base_omega2, track.n_bases) + track.k_sub * np.tile(track.base_sub_diag, track.n_bases)
    c[bi, bi] += track.c_sub * np.tile(track.base_sub_diag, track.n_bases)
    for b in range(track.n_bases):
        sl = slice(nr + ns + b * n_bm, nr + ns + (b + 1) * n_bm)
        k[sl, sl] += track.k_scc * track.base_scc[b]
        c[sl, sl] += track.c_scc * track.base_scc[b]
    for p in range(track.couple_slab.size):
        j, b = track.couple_slab[p], track.couple_base[p]
        rs = slice(nr + j * n_sm, nr + (j + 1) * n_sm)
        cb = slice(nr + ns + b * n_bm, nr + ns + (b + 1) * n_bm)
        k[rs, cb] -= track.k_scc * track.couple_matrix[p]
        k[cb, rs] -= track.k_scc * track.couple_matrix[p].T
        c[rs, cb] -= track.c_scc * track.couple_matrix[p]
        c[cb, rs] -= track.c_scc * track.couple_matrix[p].T
    return TrackSystem(k, c, rail, slab, base, nr, ns, nb)


def rail_load_vector(track: TrackModel, system: TrackSystem, x_loads: np.ndarray, p_loads: np.ndarray) -> np.ndarray:
    """Generalised forces of point loads ``p_loads`` [N] on the rail at ``x_loads`` [m]."""
    f = np.zeros(system.n_dof)
    f[:system.n_rail] = track.rail_shape(np.asarray(x_loads))[:, :system.n_rail].T @ np.asarray(p_loads)
    return f


def static_solve(system: TrackSystem, f: np.ndarray) -> np.ndarray:
    """Static track displacement (modal) under generalised forces f."""
    return cho_solve(system.cholesky, f)


def subgrade_stress_readout(track: TrackModel, system: TrackSystem) -> np.ndarray:
    """(n_f, n_dof) matrix giving the static subgrade-surface stress [Pa] under each fastener.

    sigma_i = k_s w_b(x_i) / b, with k_s and b per rail (see :mod:`vtdaf.model.track`).
    """
    r = np.zeros((track.n_dst, system.n_dof))
    r[:, system.n_rail + system.n_slab_dof:] = track.k_sub / track.base_width_m * system.base_at_fasteners
    return r


def stress_influence_modes(track: TrackModel, system: TrackSystem, fasteners: np.ndarray) -> np.ndarray:
    """The stress influence lines of ``fasteners`` in rail modal coordinates, (n_rail, len(fasteners)) [Pa/N
    per unit mode value]: the static subgrade stress under fastener i for a unit load on the rail at x is
    ``track.rail_shape(x)[:, :n_rail] @ y[:, i]``.  By the symmetry of the stiffness matrix (Maxwell-Betti),
    one solve per fastener readout replaces one solve per load position."""
    r = subgrade_stress_readout(track, system)[fasteners]
    y = static_solve(system, r.T)  # (n_dof, n_fasteners)
    return y[:system.n_rail]


def stress_influence_lines(track: TrackModel, system: TrackSystem, rail_grid_shapes: np.ndarray,
                           fasteners: np.ndarray) -> np.ndarray:
    """Static subgrade stress under ``fasteners`` for a unit load on the rail at each grid point.

    ``rail_grid_shapes`` are the rail mode values at the grid points (``track.rail_shape(x_grid)``).
    Returns ``g`` of shape (n_grid, len(fasteners)) [Pa/N] (:func:`stress_influence_modes` at the grid).
    """
    return rail_grid_shapes[:, :system.n_rail] @ stress_influence_modes(track, system, fasteners)


# --- stability of Zhai's explicit method ---

def _largest_stable_step(radius, hi: float, n_iter: int) -> float:
    """Bisection on [0, hi] for the largest step whose one-step map has spectral radius ``radius(h)`` <= 1."""
    lo = 0.0
    for _ in range(n_iter):
        mid = 0.5 * (lo + hi)
        if radius(mid) <= 1.0 + 1e-10:
            lo = mid
        else:
            hi = mid
    return lo


@lru_cache(maxsize=256)
def critical_omega_dt(xi: float) -> float:
    """Largest w dt for which Zhai's method (psi = phi = 1/2) is stable at damping ratio xi (2.0 when xi = 0):
    the one-DOF case of :func:`_zhai_radius_projected`."""
    return _largest_stable_step(lambda h: _zhai_radius_projected(np.ones(1), np.array([[2.0 * xi]]), h), 2.5, 60)


def _zhai_radius_projected(w2: np.ndarray, c: np.ndarray, dt: float) -> float:
    """Spectral radius of one step of Zhai's method (psi = phi = 1/2) for x'' + C x' + diag(w2) x = 0."""
    m = w2.size
    eye = np.eye(m)
    kk = np.diag(w2)
    # State (x, v, a, a_prev) -> next state; a_next = -K x_next - C v_next.
    t = np.zeros((4 * m, 4 * m))
    t[:m, :m] = eye
    t[:m, m:2 * m] = dt * eye
    t[:m, 2 * m:3 * m] = dt * dt * eye
    t[:m, 3 * m:] = -0.5 * dt * dt * eye
    t[m:2 * m, m:2 * m] = eye
    t[m:2 * m, 2 * m:3 * m] = 1.5 * dt * eye
    t[m:2 * m, 3 * m:] = -0.5 * dt * eye
    t[2 * m:3 * m] = -kk @ t[:m] - c @ t[m:2 * m]
    t[3 * m:, 2 * m:3 * m] = eye
    return float(np.max(np.abs(np.linalg.eigvals(t))))


def stable_time_step(track: TrackModel, system: TrackSystem, car: HalfCar | None,
                     x_wheels: np.ndarray | None, load_factor: float = 2.0, track_mode: int = TRACK_FULL,
                     n_modes: int = 24, safety: float = 0.95, inv_mass: np.ndarray | None = None) -> StabilityLimit:
    """Stable time step of the coupled system from its highest natural frequencies.

    The contact is linearised at ``load_factor`` times the static wheel load (the Hertz stiffness grows as
    P^(1/3), so a dynamic load twice the static one stiffens the contact by 26 %).  The ``n_modes`` highest
    modes of the undamped system are found by Lanczos; the damping matrix projected on them keeps their
    coupling, and the largest step whose one-step map of Zhai's method has spectral radius <= 1 is found
    by bisection.  ``safety`` covers what the projection leaves out (the coupling to lower modes).

    ``track_mode`` follows :mod:`vtdaf.model.kernels.layout`: 0 the whole track, 1 the rail alone on a rigid
    substructure, 2 a rigid rail (the wheels on their contacts only).  ``inv_mass`` (one value per DOF of
    ``system``): the track's modes made heavier by :mod:`vtdaf.model.mass_scaling` (modal masses 1 /
    ``inv_mass``); None for the track as it is.
    """
    w2, cp, w_max, xi, where = _highest_modes(track, system, car, x_wheels, load_factor, track_mode, n_modes,
                                              inv_mass=inv_mass)
    lo = _largest_stable_step(lambda h: _zhai_radius_projected(w2, cp, h), 2.0 / w_max, 50)
    return StabilityLimit(safety * lo, w_max, xi, where)


def verified_time_step(track: TrackModel, system: TrackSystem, car: HalfCar | None, x_wheels: np.ndarray | None,
                       dt_s: float, load_factor: float = 2.0, track_mode: int = TRACK_FULL, n_modes: int = 24,
                       safety: float = 0.95) -> StabilityLimit | None:
    """``dt_s`` [s] checked against the same criterion as :func:`stable_time_step` with one spectral radius
    instead of its bisection: the limit ``StabilityLimit(dt_s, ...)`` when the one-step map at
    ``dt_s / safety`` has spectral radius <= 1 (then ``dt_s`` is at most the step :func:`stable_time_step`
    finds, to the bisection's resolution), None when it has not.  For the many short evaluations of a
    calibration, where the bisection would cost more than the runs."""
    w2, cp, w_max, xi, where = _highest_modes(track, system, car, x_wheels, load_factor, track_mode, n_modes,
                                              dense_max=DENSE_MODES_MAX)
    if _zhai_radius_projected(w2, cp, dt_s / safety) <= 1.0 + 1e-10:
        return StabilityLimit(float(dt_s), w_max, xi, where)
    return None


#: Largest system :func:`verified_time_step` solves densely (LAPACK's MRRR on the formed matrix for the
#: highest modes only; ARPACK's Lanczos above), where that is the faster (measured: the test track's 304 DOFs
#: in 0.012 s against ARPACK's 0.2 s; the paper's 1,354 take 0.8 s densely, 0.3 s by ARPACK).
DENSE_MODES_MAX = 800


def _highest_modes(track, system, car, x_wheels, load_factor, track_mode, n_modes, dense_max=0, inv_mass=None):
    """The ``n_modes`` highest modes of the linearised coupled system (the part :func:`stable_time_step` and
    :func:`verified_time_step` share): their ω² [rad²/s²], the damping projected on them, the highest ω
    [rad/s], its damping ratio and the subsystem it lives in.  Systems of at most ``dense_max`` DOFs are
    solved densely (the matrix formed, its ``n_modes`` highest modes by LAPACK).  With ``inv_mass`` the track's
    modal masses are 1 / ``inv_mass`` (the wheels' are the car's)."""
    k, c, nr = system.k, system.c, system.n_rail
    dofs = {TRACK_FULL: np.arange(system.n_dof), TRACK_RIGID_SUBSTRUCTURE: np.arange(nr),
            TRACK_RIGID_RAIL: np.arange(0)}[track_mode]
    k = k[np.ix_(dofs, dofs)]
    c = c[np.ix_(dofs, dofs)]
    nt = dofs.size
    d = None if inv_mass is None else np.sqrt(np.asarray(inv_mass, dtype=float)[dofs])
    if d is not None:  # a scaled modal mass m: the coordinates m^(1/2) q, whose stiffness is m^-1/2 K m^-1/2
        k = d[:, None] * k * d[None, :]
        c = d[:, None] * c * d[None, :]
    labels = (["rail"] * nr + ["slab"] * system.n_slab_dof + ["base"] * system.n_base_dof)[:nt]
    n_w = 0 if car is None else N_WHEELS
    if car is not None:
        kh = hertz_stiffness(load_factor * car.static_wheel_load, car.veh[VEH_G_HERTZ])
        phi = track.rail_shape(x_wheels)[:, :nr] if track_mode != TRACK_RIGID_RAIL else np.zeros((N_WHEELS, 0))
        if d is not None:
            phi = phi * d[None, :phi.shape[1]]
        s_w = 1.0 / np.sqrt(car.veh[VEH_MW])        # wheels: mass-normalised coordinates
        labels += ["wheel"] * N_WHEELS
    n_r = min(nr, nt)

    def stiffness(x):
        # M^-1/2 K M^-1/2 x of the track plus the wheels on their linearised contacts (primary springs to
        # bogies held still), without forming the matrix
        y = np.zeros_like(x)
        y[:nt] = k @ x[:nt]
        if n_w:
            xw = x[nt:] * s_w
            rel = xw - phi @ x[:n_r]
            y[:n_r] -= kh * (phi.T @ rel)
            y[nt:] = (kh * rel + car.veh[VEH_KPZ] * xw) * s_w
        return y

    def damping(x):
        y = np.zeros_like(x)
        y[:nt] = c @ x[:nt]
        if n_w:
            y[nt:] = car.veh[VEH_CPZ] * x[nt:] * s_w * s_w
        return y

    n = nt + n_w
    if n <= n_modes + 1:
        dense = np.column_stack([stiffness(e) for e in np.eye(n)])
        w2, vec = np.linalg.eigh(dense)
    elif n <= dense_max:
        from scipy.linalg import eigh

        full = stiffness(np.eye(n))  # the operator applied to every unit vector at once: the matrix
        w2, vec = eigh(0.5 * (full + full.T), subset_by_index=[n - n_modes, n - 1], driver="evr")
    else:
        op = LinearOperator((n, n), matvec=stiffness, dtype=float)
        # a fixed start vector: ARPACK's own is random, and the stable step is written to the model stage's
        # table (results/model/time_steps.parquet), which must not change from one run to the next
        v0 = np.random.default_rng(20261215).standard_normal(n)
        w2, vec = eigsh(op, k=n_modes, which="LA", tol=1e-10, v0=v0)
    w2 = np.maximum(w2, 0.0)
    cp = vec.T @ np.column_stack([damping(v) for v in vec.T])
    i_max = int(np.argmax(w2))
    w_max = float(np.sqrt(w2[i_max]))
    xi = float(cp[i_max, i_max] / (2 * w_max)) if w_max > 0 else 0.0
    where = labels[int(np.argmax(np.abs(vec[:, i_max])))]
    return w2, cp, w_max, xi, where
