"""What three other methods for the 5 km/h runs could at best save, on the paper's track.

The explicit kernel at 1.7e-4 s on the track as it is (below its stable 1.805e-4 s; the default until the
mass-scaled track of :mod:`vtdaf.model.mass_scaling` replaced it) is the method to beat.  Each candidate is bounded from below by work it cannot avoid, measured here on the paper's
model (1350 track DOF in modal coordinates), with one BLAS thread as the workflow's jobs have:

* **subcycling the rail alone**: the slabs and bases step at their own stable step, the rail and the wheels at
  the explicit one.  The substructure's share of a step is the full kernel's time per step less that of the
  kernel with a rigid substructure (``track_mode`` 1: the rail, its fasteners and the wheels); its stable step
  is Zhai's critical ω·dt (``system.critical_omega_dt``) over its highest ω with that mode's damping ratio.
  The bound is the best cost ratio with any pair of steps, the coupling between them free.
* **an implicit step for the track and the wheel on its Hertz spring** (Newmark's average acceleration,
  unconditionally stable): each step must solve once with a factor of M + dt/2 C + dt²/4 K.  The track's
  matrices in these coordinates are dense (the rail's modes span the track, so every rail mode meets every
  slab); one ``cho_solve`` of the dense factor is a lower bound on a step.  The step at which the implicit
  run would cost what the explicit run costs is then compared with the closed-form frequency of the
  trapezoidal rule, ω̄ = (2/dt) arctan(ω dt / 2), at the base on the subgrade's resonance and with the
  frequency at which the wheel crosses the profile's samples (v / dx).
* **a truncated modal basis with a static correction**: the track's eigenmodes below a cut-off, the rest as
  static flexibility.  The damping is not proportional (its off-diagonal terms in the eigenbasis, against
  sqrt(c_ii c_jj), are printed), so a step needs one dense damping product over the kept modes; that product
  alone is timed for several cut-offs, with the stable step the cut-off allows: 2 / ω_cut (the undamped
  central-difference limit) or the wheel's on its Hertz spring over a rigid rail, whichever is shorter (a
  static correction adds flexibility under the wheel, which lowers that frequency).  The stresses the DAF
  needs at every fastener and step are another product of the kept modes, left out of the bound.
  What a cut-off costs in accuracy is read off the stress receptance: the subgrade stress under the middle
  fastener for a harmonic unit load on the rail above it, the truncated basis with its static correction
  against the whole track, (K - ω² I + iω C)⁻¹ solved directly, at 1-100 Hz (the band of the 5 km/h wheel
  loads' fluctuations, which are about 1e-3 of the static load: a DAF within 1e-5 asks for the dynamic
  stress within about 1 %).

The cost of a run is the number of steps times the work per step, the same whatever the profile, so these
bounds hold at every λ of the paper's grid.

Run:  python benchmarks/low_speed_candidates.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")   # a workflow job's BLAS: one thread (before numpy loads)

import numpy as np  # noqa: E402
from scipy.linalg import cho_factor, cho_solve, eigh  # noqa: E402

from vtdaf.config import load_config  # noqa: E402
from vtdaf.model.kernels.layout import TRACK_FULL, TRACK_RIGID_RAIL, TRACK_RIGID_SUBSTRUCTURE  # noqa: E402
from vtdaf.model.scenario import irregularity  # noqa: E402
from vtdaf.model.simulate import build_model, run_dynamic  # noqa: E402
from vtdaf.model.system import critical_omega_dt, rail_load_vector, subgrade_stress_readout  # noqa: E402

from machine import machine_line  # noqa: E402  (benchmarks/machine.py)

V_KMH = 5.0
BASE_RESONANCE_HZ = 43.0   # the base on the subgrade (docs/benchmarks.md, "The 5 km/h runs")


def best_time(fn, repeat: int) -> float:
    """Best wall time [s] of ``fn()`` over ``repeat`` calls."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def trapezoidal_frequency_ratio(f_hz: float, dt_s: float) -> float:
    """ω̄/ω of Newmark's average acceleration (the trapezoidal rule) for an undamped mode of ``f_hz`` [Hz]
    at step ``dt_s`` [s]: the closed form ω̄ dt = 2 arctan(ω dt / 2)."""
    w = 2.0 * np.pi * f_hz
    return float(2.0 * np.arctan(0.5 * w * dt_s) / (w * dt_s))


def receptance_error(model, vec: np.ndarray, w2: np.ndarray, keep: np.ndarray, f_hz: np.ndarray) -> float:
    """Largest |σ_trunc - σ_full| / |σ_full| over ``f_hz`` of the subgrade stress under the middle fastener for a
    unit harmonic load on the rail above it: the modes ``keep`` of the eigenbasis ``vec`` (ω² ``w2``) with the
    static correction K⁻¹ - V_k Ω_k⁻² V_kᵀ for the rest, against the full solve."""
    track, system = model.track, model.system
    i_mid = track.n_dst // 2
    f = rail_load_vector(track, system, np.array([track.fastener_x[i_mid]]), np.array([1.0]))
    r = subgrade_stress_readout(track, system)[i_mid]
    vk = vec[:, keep]
    fk, rk = vk.T @ f, vk.T @ r
    ck = vk.T @ system.c @ vk
    # the static correction: what the dropped modes give under a static load, read at the same fastener
    residual = r @ np.linalg.solve(system.k, f) - rk @ (fk / w2[keep])
    worst = 0.0
    for fh in f_hz:
        w = 2.0 * np.pi * fh
        full = r @ np.linalg.solve(system.k - w * w * np.eye(system.n_dof) + 1j * w * system.c, f)
        trunc = rk @ np.linalg.solve(np.diag(w2[keep]) - w * w * np.eye(keep.sum()) + 1j * w * ck, fk) + residual
        worst = max(worst, abs(trunc - full) / abs(full))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--run-length", type=float, default=3.0, help="metres of the timed 5 km/h runs")
    a = ap.parse_args()
    print(machine_line())
    cfg = load_config(overrides={"solver": {"low_speed_explicit_dt_s": 1.7e-4, "low_speed_mass_scaling_Hz": 0.0}})
    model = build_model(cfg)
    system = model.system
    k, c, nr = system.k, system.c, system.n_rail
    lim = model.stability()
    dt = cfg.solver.low_speed_explicit_dt_s
    print(f"paper's track: {system.n_dof} track DOF ({nr} rail, {system.n_slab_dof} slab, {system.n_base_dof} base "
          f"modes); stable explicit step {lim.dt_max_s:.4g} s (ω_max {lim.omega_max_rad_s:.0f} rad/s, "
          f"{lim.governing}); the 5 km/h runs step at {dt:g} s")

    # --- the explicit kernel's time per step, whole track and rail alone
    _, eta = irregularity(cfg, model.track.length_m, 0.632, 0)
    dx = cfg.irregularity.dx_m
    run_dynamic(model, V_KMH, eta, dx, run_length_m=0.2, track_mode=TRACK_RIGID_SUBSTRUCTURE)   # JIT / cache
    per_step = {}
    for mode in (TRACK_FULL, TRACK_RIGID_SUBSTRUCTURE):
        walls = []
        for _ in range(a.repeat):
            r = run_dynamic(model, V_KMH, eta, dx, run_length_m=a.run_length, track_mode=mode, monitored=[])
            walls.append(r.wall_s / r.n_steps)
        per_step[mode] = min(walls)
    t_full, t_rail = per_step[TRACK_FULL], per_step[TRACK_RIGID_SUBSTRUCTURE]
    print(f"explicit kernel, 5 km/h at {dt:g} s: {t_full * 1e6:.1f} µs/step whole track, {t_rail * 1e6:.1f} µs/step "
          f"with a rigid substructure (best of {a.repeat} runs of {r.n_steps} steps)")

    # --- subcycling the rail alone
    ks, cs = k[nr:, nr:], c[nr:, nr:]
    w2s, vs = eigh(ks)
    w_sub = float(np.sqrt(w2s[-1]))
    xi_sub = float(vs[:, -1] @ cs @ vs[:, -1] / (2.0 * w_sub))
    dt_sub = critical_omega_dt(xi_sub) / w_sub
    share = 1.0 - t_rail / t_full
    bound = 1.0 / ((1.0 - share) + share * dt / dt_sub)
    m = int(dt_sub // dt)
    print(f"\nsubcycling the rail: substructure alone {w_sub / (2 * np.pi):.0f} Hz at the top (ξ = {xi_sub:.4f}), "
          f"stable step {dt_sub:.3g} s = {dt_sub / dt:.2f} x {dt:g} s; its share of a step {100 * share:.0f} %")
    print(f"  at best {bound:.2f}x faster (any two steps, the coupling free); with whole substeps the substructure "
          f"could take {m} rail step(s) at {dt:g} s", end="")
    if m < 2:
        dt_r = dt_sub / 2.0
        print(f", or two of {dt_r:.3g} s: {1.0 / ((1.0 - share) * dt / dt_r + share * dt / (2 * dt_r)):.2f}x")
    else:
        print(f": {1.0 / ((1.0 - share) + share / m):.2f}x")

    # --- an implicit step
    nd = system.n_dof
    s_eff = np.eye(nd) + 0.5 * dt * c + 0.25 * dt * dt * k
    t_factor = best_time(lambda: cho_factor(s_eff), a.repeat)
    fac = cho_factor(s_eff)
    rhs = np.random.default_rng(0).standard_normal(nd)
    n_solve = 200
    t_solve = best_time(lambda: [cho_solve(fac, rhs) for _ in range(n_solve)], a.repeat) / n_solve
    t_mv = best_time(lambda: [k @ rhs for _ in range(n_solve)], a.repeat) / n_solve
    fill = float(np.mean(np.abs(k) > 1e-12 * np.abs(k).max()))
    ratio = t_solve / t_full
    dt_even = dt * ratio
    f_cross = V_KMH / 3.6 / dx
    print(f"\nimplicit step: K is {100 * fill:.0f} % filled; factor of the {nd}-DOF matrix {t_factor * 1e3:.0f} ms, "
          f"one solve {t_solve * 1e6:.0f} µs, one product with K {t_mv * 1e6:.0f} µs")
    print(f"  one solve alone is {ratio:.0f} explicit steps: the implicit run costs what the explicit one costs at "
          f"dt = {dt_even * 1e3:.1f} ms at the least")
    print(f"  at that step the trapezoidal rule puts the {BASE_RESONANCE_HZ:.0f} Hz resonance at "
          f"{BASE_RESONANCE_HZ * trapezoidal_frequency_ratio(BASE_RESONANCE_HZ, dt_even):.1f} Hz "
          f"(at {dt:g} s: {100 * (1 - trapezoidal_frequency_ratio(BASE_RESONANCE_HZ, dt)):.1e} % low), and its "
          f"Nyquist frequency {0.5 / dt_even:.1f} Hz is below the {f_cross:.1f} Hz of the profile's samples "
          f"(v / dx = {V_KMH:g} km/h / {dx:g} m)")

    # --- a truncated modal basis
    w2, vec = eigh(k)
    f_modes = np.sqrt(np.maximum(w2, 0.0)) / (2.0 * np.pi)
    dt_wheel = model.stability(TRACK_RIGID_RAIL).dt_max_s
    cm = vec.T @ c @ vec
    dg = np.sqrt(np.abs(np.outer(np.diag(cm), np.diag(cm))))
    off = np.abs(cm - np.diag(np.diag(cm))) / np.where(dg > 0.0, dg, 1.0)
    print(f"\nmodal basis: track modes up to {f_modes.max():.0f} Hz; damping in the eigenbasis not proportional: "
          f"off-diagonal terms up to {off.max():.2f} sqrt(c_ii c_jj)")
    print(f"  the wheel on its Hertz spring over a rigid rail: stable step {dt_wheel:.3g} s")
    print("  cut-off [Hz] | modes kept | dense damping product [µs] | x explicit step | stable step [s] "
          "| best speed-up | stress receptance error 1-100 Hz")
    f_band = np.linspace(1.0, 100.0, 34)
    for fc in (150.0, 200.0, 300.0, 450.0, 600.0):
        keep = f_modes < fc
        nm = int(keep.sum())
        cmk = np.ascontiguousarray(cm[np.ix_(keep, keep)])
        x = rhs[:nm].copy()
        t_c = best_time(lambda: [cmk @ x for _ in range(n_solve)], a.repeat) / n_solve
        dt_m = min(2.0 / (2.0 * np.pi * fc), dt_wheel)
        speed = (t_full / dt) / (t_c / dt_m)
        err = receptance_error(model, vec, w2, keep, f_band)
        print(f"  {fc:12.0f} | {nm:10d} | {t_c * 1e6:26.1f} | {t_c / t_full:15.2f} | {dt_m:15.3g} | {speed:13.2f}x "
              f"| {err:.1e}")
    print("  (best speed-up: the explicit run's cost over a modal run paying the damping product alone, at the "
          "cut-off's stable step)")


if __name__ == "__main__":
    main()
