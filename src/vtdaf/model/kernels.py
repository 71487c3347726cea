"""Time-stepping kernels of the vehicle-track coupled model (numba, arrays in, preallocated arrays out).

Nothing here reads files, prints or allocates per step.  :mod:`vtdaf.model.simulate` prepares the arrays,
checks the time step and turns the outputs into tables.

Sign convention: vertical displacements positive downward (as in [Zhai2020]), forces positive in
compression, gravity positive.  A body's point a distance ``d`` ahead of its centre moves by ``Z + d * beta``.

Vehicle DOFs (half car on one rail): 0 car bounce, 1 car pitch, 2/3 front bogie bounce/pitch, 4/5 rear bogie
bounce/pitch, 6-9 wheels 1-4 (wheel 1 leads).  Vehicle parameter vector ``veh``:
``[m_c, J_c, m_t, J_t, m_w, K_pz, C_pz, K_sz, C_sz, L_c, L_t, G, g]`` (half-car masses and inertias,
one spring per axle box and per bogie side).

Time integration: Zhai's explicit two-step method ([Zhai2020] sec. 2.6; W. Zhai, Int. J. Numer. Meth. Eng.
39 (1996) 4199-4214) with psi = phi = 1/2::

    X_{n+1} = X_n + V_n dt + (1/2 + psi) A_n dt^2 - psi A_{n-1} dt^2
    V_{n+1} = V_n + (1 + phi) A_n dt - phi A_{n-1} dt

and psi = phi = 0 on the first step.
"""

from __future__ import annotations

import numpy as np
import rocket_fft  # noqa: F401  (registers scipy.fft for numba)
import scipy.fft
from numba import njit

# Indices into the scalar track parameter vector ``tp``.
TP_LENGTH, TP_RAIL_SCALE, TP_KP, TP_CP, TP_KF, TP_CF, TP_KS, TP_CS, TP_SPACING, TP_SLAB_W, TP_BASE_W = range(11)
N_TP = 11

# Track modes: the full track, a rigid substructure (slabs and bases held), or a rigid rail.
TRACK_FULL, TRACK_RIGID_SUBSTRUCTURE, TRACK_RIGID_RAIL = 0, 1, 2
# Load modes: the car with Hertz contact, or constant forces moving with the wheel positions.
LOAD_VEHICLE, LOAD_CONSTANT = 0, 1

# Status codes returned by the kernel.
STATUS_OK, STATUS_NONFINITE, STATUS_BLOWUP = 0, 1, 2

# Columns of the history array: time, car position, then per wheel P and rail displacement, then per
# monitored fastener six columns.
HIST_WHEEL_COLS = 2 + 8
HIST_PER_FASTENER = 6


# Reassociation lets LLVM vectorise the many short modal sums; no-NaN/no-Inf flags are deliberately left
# out so that the kernel's NaN guard still sees a NaN.
FASTMATH = {"reassoc", "contract", "nsz", "arcp"}


@njit(cache=True, fastmath=FASTMATH)
def _wheel_shapes(x_w, length, scale, n_modes, q, out, wr):
    """Rail mode values sin(k pi x / L) * scale at the four wheels, by the Chebyshev recurrence, and the rail
    displacement under each wheel, sum_k out[j, k] q[k].  The four recurrences run side by side, since
    each alone is latency-bound."""
    th0 = np.pi * x_w[0] / length
    th1 = np.pi * x_w[1] / length
    th2 = np.pi * x_w[2] / length
    th3 = np.pi * x_w[3] / length
    c0, c1, c2, c3 = 2.0 * np.cos(th0), 2.0 * np.cos(th1), 2.0 * np.cos(th2), 2.0 * np.cos(th3)
    p0 = p1 = p2 = p3 = 0.0
    s0, s1, s2, s3 = np.sin(th0), np.sin(th1), np.sin(th2), np.sin(th3)
    w0 = w1 = w2 = w3 = 0.0
    for k in range(n_modes):
        out[0, k] = s0 * scale
        out[1, k] = s1 * scale
        out[2, k] = s2 * scale
        out[3, k] = s3 * scale
        w0 += s0 * q[k]
        w1 += s1 * q[k]
        w2 += s2 * q[k]
        w3 += s3 * q[k]
        n0 = c0 * s0 - p0
        n1 = c1 * s1 - p1
        n2 = c2 * s2 - p2
        n3 = c3 * s3 - p3
        p0, p1, p2, p3 = s0, s1, s2, s3
        s0, s1, s2, s3 = n0, n1, n2, n3
    wr[0] = w0 * scale
    wr[1] = w1 * scale
    wr[2] = w2 * scale
    wr[3] = w3 * scale


@njit(cache=True)
def _interp(profile, x0, dx, x):
    """Linear interpolation of a profile sampled at x0 + k dx (clamped at its ends)."""
    u = (x - x0) / dx
    n = profile.shape[0]
    if u <= 0.0:
        return profile[0]
    if u >= n - 1:
        return profile[n - 1]
    k = int(u)
    f = u - k
    return profile[k] * (1.0 - f) + profile[k + 1] * f


@njit(cache=True, fastmath=FASTMATH)
def _accelerations(t, qr, vr, qs, vs, qb, vb, zv, vv,
                   ar, as_, ab, av,
                   x_c0, speed, wheel_off, veh, p_const, load_mode, track_mode,
                   profile, prof_x0, prof_dx, ramp,
                   tp, rail_w2, n_rm, psi_f, chi_f, f_slab, f_base,
                   slab_w2, base_w2, slab_diag, c_slab, c_base, c_mat, base_scc, base_sub,
                   phi_w, work_n, work_n2, us, ub, f_fast, p_out, wr_out, act, frozen_scc):
    """Accelerations of every DOF at time t; fastener forces, wheel loads and rail-under-wheel displacements
    are left in ``f_fast``, ``p_out`` and ``wr_out``.

    Only slabs ``act[0] <= j < act[1]``, bases ``act[2] <= b < act[3]`` (and the fasteners
    ``act[4] <= i < act[5]`` on those slabs) get new accelerations: the rest of the substructure is at rest
    far from the car and holds its state (see ``solver.active_window_m``).

    One continuous base (a single base under several slabs) is one body: it is always active and all its
    modes get accelerations.  The SCC forces of the slabs that hold their state are then constant; their
    generalised forces on the base come summed in ``frozen_scc`` (n_bm,) (see :func:`_frozen_scc`), so
    that a step costs the active slabs only, not all of them."""
    length = tp[TP_LENGTH]
    scale = tp[TP_RAIL_SCALE]
    kp = tp[TP_KP]
    cp = tp[TP_CP]
    kf = tp[TP_KF]
    cf = tp[TP_CF]
    ks = tp[TP_KS]
    cs = tp[TP_CS]
    n = work_n.shape[0]
    n_w = wheel_off.shape[0]
    x_c = x_c0 + speed * t

    # --- wheel/rail contact (paper Eqs. 2-3) ---
    x_w = work_n2[:n_w]
    for j in range(n_w):
        x_w[j] = x_c + wheel_off[j]
    if track_mode != TRACK_RIGID_RAIL:
        _wheel_shapes(x_w, length, scale, n_rm, qr, phi_w, wr_out)
    else:
        wr_out[:] = 0.0
    for j in range(n_w):
        wr = wr_out[j]
        if load_mode == LOAD_CONSTANT:
            p_out[j] = p_const[j]
        else:
            eta = _interp(profile, prof_x0, prof_dx, x_w[j])
            if ramp > 0.0:
                fade = (x_w[j] - (x_c0 + wheel_off[j])) / ramp
                if fade < 1.0:
                    eta *= max(fade, 0.0)
            dz = zv[6 + j] - wr - eta
            # written so that a NaN compression gives a NaN force (caught by the guard), not contact loss
            p_out[j] = 0.0 if dz <= 0.0 else (dz / veh[11]) ** 1.5

    # --- vehicle (half car) ---
    if load_mode == LOAD_VEHICLE:
        mc, jc, mt, jt, mw = veh[0], veh[1], veh[2], veh[3], veh[4]
        kpz, cpz, ksz, csz, lc, lt, g = veh[5], veh[6], veh[7], veh[8], veh[9], veh[10], veh[12]
        fc = mc * g
        mcb = 0.0
        for b in range(2):
            db = lc if b == 0 else -lc
            zt = zv[2 + 2 * b]
            bt = zv[3 + 2 * b]
            fs = ksz * (zv[0] + db * zv[1] - zt) + csz * (vv[0] + db * vv[1] - vv[2 + 2 * b])
            fc -= fs
            mcb -= db * fs
            ft = mt * g + fs
            mtb = 0.0
            for w in range(2):
                dw = lt if w == 0 else -lt
                iw = 6 + 2 * b + w
                fp = kpz * (zt + dw * bt - zv[iw]) + cpz * (vv[2 + 2 * b] + dw * vv[3 + 2 * b] - vv[iw])
                ft -= fp
                mtb -= dw * fp
                av[iw] = (mw * g + fp - p_out[2 * b + w]) / mw
            av[2 + 2 * b] = ft / mt
            av[3 + 2 * b] = mtb / jt
        av[0] = fc / mc
        av[1] = mcb / jc

    if track_mode == TRACK_RIGID_RAIL:
        return

    # --- rail/fastener coupling through the sine transforms ---
    # Rail part of the fastener forces: DST-III of kp q + cp v (the last mode enters at double weight).
    for k in range(n):
        work_n[k] = 0.0
    for k in range(n_rm):
        work_n[k] = kp * qr[k] + cp * vr[k]
    work_n[n - 1] *= 2.0
    rail_at_f = scipy.fft.dst(work_n, type=3)
    n_sm = psi_f.shape[1]
    n_bm = chi_f.shape[1]
    n_s = qs.shape[0]
    n_b = qb.shape[0]
    if track_mode == TRACK_FULL:
        for j in range(n_s):
            for m in range(n_sm):
                us[j, m] = kp * qs[j, m] + cp * vs[j, m]
    for i in range(n):
        f = 0.5 * scale * rail_at_f[i]
        if track_mode == TRACK_FULL:
            j = f_slab[i]
            for m in range(n_sm):
                f -= psi_f[i, m] * us[j, m]
        f_fast[i] = f
    gen = scipy.fft.dst(f_fast, type=2)
    for k in range(n_rm):
        q_w = 0.0
        for j in range(n_w):
            q_w += p_out[j] * phi_w[j, k]
        ar[k] = -rail_w2[k] * qr[k] + q_w - 0.5 * scale * gen[k]

    if track_mode != TRACK_FULL:
        return

    # --- slabs: fastener loads, SCC self term (diagonal), bending ---
    s_lo, s_hi, b_lo, b_hi, f_lo, f_hi = act[0], act[1], act[2], act[3], act[4], act[5]
    for j in range(s_lo, s_hi):
        for m in range(n_sm):
            as_[j, m] = -slab_w2[m] * qs[j, m] - slab_diag[m] * (kf * qs[j, m] + cf * vs[j, m])
    for i in range(f_lo, f_hi):
        j = f_slab[i]
        fi = f_fast[i]
        for m in range(n_sm):
            as_[j, m] += fi * psi_f[i, m]
    # --- bases: bending, subgrade (diagonal), SCC self term over the slab-covered length ---
    for b in range(n_b):
        for m in range(n_bm):
            ub[b, m] = kf * qb[b, m] + cf * vb[b, m]
    for b in range(b_lo, b_hi):
        for m in range(n_bm):
            acc = -base_w2[m] * qb[b, m] - base_sub[m] * (ks * qb[b, m] + cs * vb[b, m])
            for p in range(n_bm):
                acc -= base_scc[b, m, p] * ub[b, p]
            ab[b, m] = acc
    # --- slab-base coupling through the SCC layer (acting on whichever side is active) ---
    if n_b == 1 and n_s > 1:
        # one continuous base: the held slabs' part is in frozen_scc; each active pair's matrix read once
        for q in range(n_bm):
            ab[0, q] += frozen_scc[q]
        for p in range(c_slab.shape[0]):
            j = c_slab[p]
            if s_lo <= j < s_hi:
                for m in range(n_sm):
                    acc = 0.0
                    usm = kf * qs[j, m] + cf * vs[j, m]
                    for q in range(n_bm):
                        acc += c_mat[p, m, q] * ub[0, q]
                        ab[0, q] += c_mat[p, m, q] * usm
                    as_[j, m] += acc
        return
    for p in range(c_slab.shape[0]):
        j = c_slab[p]
        b = c_base[p]
        if s_lo <= j < s_hi:
            for m in range(n_sm):
                acc = 0.0
                for q in range(n_bm):
                    acc += c_mat[p, m, q] * ub[b, q]
                as_[j, m] += acc
        if b_lo <= b < b_hi:
            for m in range(n_sm):
                usm = kf * qs[j, m] + cf * vs[j, m]
                for q in range(n_bm):
                    ab[b, q] += c_mat[p, m, q] * usm


@njit(cache=True, fastmath=FASTMATH)
def _frozen_scc(qs, vs, kf, cf, c_slab, c_mat, act, out):
    """Generalised forces [N/sqrt(kg)] on the modes of one continuous base from the SCC springs of the slabs
    outside the active set ``act[0] <= j < act[1]``, which hold their state: sum_p C_p^T (k_f q_j + c_f v_j)."""
    for q in range(out.shape[0]):
        out[q] = 0.0
    for p in range(c_slab.shape[0]):
        j = c_slab[p]
        if act[0] <= j < act[1]:
            continue
        for m in range(c_mat.shape[1]):
            usm = kf * qs[j, m] + cf * vs[j, m]
            for q in range(c_mat.shape[2]):
                out[q] += c_mat[p, m, q] * usm


@njit(cache=True)
def _active_range(x0, length, lo, hi):
    """Indices [first, last + 1) of the beams starting at ``x0`` (sorted) that overlap [lo, hi]."""
    n = x0.shape[0]
    first = 0
    while first < n and x0[first] + length < lo:
        first += 1
    last = first
    while last < n and x0[last] <= hi:
        last += 1
    return first, last


@njit(cache=True)
def _update_active(x_c, active_w, slab_x0, slab_len, base_x0, base_len, slab_f_start, act):
    """Slabs, bases and fasteners within ``active_w`` of the car centre (everything when active_w <= 0)."""
    if active_w <= 0.0:
        act[0], act[1] = 0, slab_x0.shape[0]
        act[2], act[3] = 0, base_x0.shape[0]
    else:
        act[0], act[1] = _active_range(slab_x0, slab_len, x_c - active_w, x_c + active_w)
        act[2], act[3] = _active_range(base_x0, base_len, x_c - active_w, x_c + active_w)
    act[4] = slab_f_start[act[0]]
    act[5] = slab_f_start[act[1]]


@njit(cache=True, fastmath=FASTMATH)
def _point_value(shapes, i, body, x):
    """Value at fastener i of a beam's modal field x[body]: sum_m shapes[i, m] x[body, m]."""
    acc = 0.0
    for m in range(shapes.shape[1]):
        acc += shapes[i, m] * x[body, m]
    return acc


@njit(cache=True, fastmath=FASTMATH)
def run_kernel(n_steps, dt, x_c0, speed, wheel_off, veh, p_const, load_mode, track_mode,
               profile, prof_x0, prof_dx, ramp,
               tp, rail_w2, n_rm, psi_f, chi_f, f_slab, f_base,
               slab_w2, base_w2, slab_diag, c_slab, c_base, c_mat, base_scc, base_sub,
               slab_x0, slab_len, base_x0, base_len, slab_f_start, active_w,
               window_m, monitored, hist_stride, blowup_m,
               qr, vr, qs, vs, qb, vb, zv, vv,
               peak_front, peak_rear, max_disp, max_vel, max_acc, extremes, hist):
    """Integrate the coupled system over ``n_steps`` steps of ``dt`` [s].

    State arrays (``qr``... ``vv``) hold the initial state on entry and the final state on return.
    Outputs, all preallocated by the caller:

    * ``peak_front[i]``, ``peak_rear[i]``: peak subgrade-surface stress [Pa] at fastener i while the car
      centre is behind it (front bogie) or past it (rear bogie), both within ``window_m`` of the centre;
      -inf where never evaluated;
    * ``max_disp``, ``max_vel``, ``max_acc``: peak ``|displacement|`` [m], ``|velocity|`` [m/s], ``|acceleration|``
      [m/s^2] of the base under each fastener while within the window;
    * ``extremes``: [max wheel force, min wheel force, max rail displacement under a wheel, max fastener
      force, max SCC stress, max subgrade stress];
    * ``hist``: every ``hist_stride``-th step, the columns described by ``HIST_*`` in this module.

    Returns (status, step): status 0 on success, 1 on a non-finite value, 2 when a wheel displacement
    exceeds ``blowup_m``; step is the step at which it stopped.
    """
    n = psi_f.shape[0]
    n_sm = psi_f.shape[1]
    n_bm = chi_f.shape[1]
    n_s = qs.shape[0]
    n_b = qb.shape[0]
    n_w = wheel_off.shape[0]
    n_dof_r = qr.shape[0]
    spacing = tp[TP_SPACING]
    ks = tp[TP_KS]
    cs = tp[TP_CS]
    kf = tp[TP_KF]
    cf = tp[TP_CF]
    bw = tp[TP_BASE_W]
    sw = tp[TP_SLAB_W]

    ar = np.zeros(n_dof_r)
    as_ = np.zeros((n_s, n_sm))
    ab = np.zeros((n_b, n_bm))
    av = np.zeros(10)
    ar0 = np.zeros(n_dof_r)
    as0 = np.zeros((n_s, n_sm))
    ab0 = np.zeros((n_b, n_bm))
    av0 = np.zeros(10)
    phi_w = np.zeros((n_w, n_dof_r))
    work_n = np.zeros(n)
    work_n2 = np.zeros(n)
    us = np.zeros((n_s, n_sm))
    ub = np.zeros((n_b, n_bm))
    f_fast = np.zeros(n)
    p_out = np.zeros(n_w)
    wr_out = np.zeros(n_w)
    act = np.zeros(6, dtype=np.int64)
    _update_active(x_c0, active_w, slab_x0, slab_len, base_x0, base_len, slab_f_start, act)
    # one continuous base under jointed slabs: the held slabs' SCC forces on it, renewed when the set changes
    one_base = n_b == 1 and n_s > 1
    frozen_scc = np.zeros(n_bm)
    frozen_set = np.zeros(2, dtype=np.int64)
    if one_base:
        _frozen_scc(qs, vs, kf, cf, c_slab, c_mat, act, frozen_scc)
        frozen_set[0], frozen_set[1] = act[0], act[1]

    _accelerations(0.0, qr, vr, qs, vs, qb, vb, zv, vv, ar, as_, ab, av,
                   x_c0, speed, wheel_off, veh, p_const, load_mode, track_mode,
                   profile, prof_x0, prof_dx, ramp,
                   tp, rail_w2, n_rm, psi_f, chi_f, f_slab, f_base,
                   slab_w2, base_w2, slab_diag, c_slab, c_base, c_mat, base_scc, base_sub,
                   phi_w, work_n, work_n2, us, ub, f_fast, p_out, wr_out, act, frozen_scc)
    for e in range(extremes.shape[0]):
        extremes[e] = -np.inf
    extremes[1] = np.inf
    n_hist = 0
    integrate_vehicle = load_mode == LOAD_VEHICLE
    integrate_rail = track_mode != TRACK_RIGID_RAIL
    integrate_sub = track_mode == TRACK_FULL

    for step in range(1, n_steps + 1):
        if step == 1:
            a1, a2, b1, b2 = 0.5 * dt * dt, 0.0, dt, 0.0
        else:
            a1, a2, b1, b2 = dt * dt, -0.5 * dt * dt, 1.5 * dt, -0.5 * dt
        # Zhai's predictor for every DOF; the previous accelerations are kept for the two-step formula.
        if integrate_rail:
            for k in range(n_rm):
                qr[k] += vr[k] * dt + a1 * ar[k] + a2 * ar0[k]
                vr[k] += b1 * ar[k] + b2 * ar0[k]
                ar0[k] = ar[k]
        if integrate_sub:
            # The active set is the one whose accelerations were last evaluated.
            for j in range(act[0], act[1]):
                for m in range(n_sm):
                    qs[j, m] += vs[j, m] * dt + a1 * as_[j, m] + a2 * as0[j, m]
                    vs[j, m] += b1 * as_[j, m] + b2 * as0[j, m]
                    as0[j, m] = as_[j, m]
            for b in range(act[2], act[3]):
                for m in range(n_bm):
                    qb[b, m] += vb[b, m] * dt + a1 * ab[b, m] + a2 * ab0[b, m]
                    vb[b, m] += b1 * ab[b, m] + b2 * ab0[b, m]
                    ab0[b, m] = ab[b, m]
        if integrate_vehicle:
            for d in range(10):
                zv[d] += vv[d] * dt + a1 * av[d] + a2 * av0[d]
                vv[d] += b1 * av[d] + b2 * av0[d]
                av0[d] = av[d]
        t = step * dt
        if integrate_sub:
            _update_active(x_c0 + speed * t, active_w, slab_x0, slab_len, base_x0, base_len, slab_f_start, act)
            if one_base and (act[0] != frozen_set[0] or act[1] != frozen_set[1]):
                _frozen_scc(qs, vs, kf, cf, c_slab, c_mat, act, frozen_scc)
                frozen_set[0], frozen_set[1] = act[0], act[1]
        _accelerations(t, qr, vr, qs, vs, qb, vb, zv, vv, ar, as_, ab, av,
                       x_c0, speed, wheel_off, veh, p_const, load_mode, track_mode,
                       profile, prof_x0, prof_dx, ramp,
                       tp, rail_w2, n_rm, psi_f, chi_f, f_slab, f_base,
                       slab_w2, base_w2, slab_diag, c_slab, c_base, c_mat, base_scc, base_sub,
                       phi_w, work_n, work_n2, us, ub, f_fast, p_out, wr_out, act, frozen_scc)

        # --- guards: a NaN or a runaway ends the run; checked on the cheap wheel quantities ---
        bad = False
        for j in range(n_w):
            if not np.isfinite(p_out[j]) or not np.isfinite(wr_out[j]):
                bad = True
        if bad:
            return STATUS_NONFINITE, step
        for j in range(n_w):
            if abs(wr_out[j]) > blowup_m or (integrate_vehicle and abs(zv[6 + j]) > blowup_m):
                return STATUS_BLOWUP, step

        # --- outputs ---
        x_c = x_c0 + speed * t
        for j in range(n_w):
            if p_out[j] > extremes[0]:
                extremes[0] = p_out[j]
            if p_out[j] < extremes[1]:
                extremes[1] = p_out[j]
            if wr_out[j] > extremes[2]:
                extremes[2] = wr_out[j]
        if integrate_sub:
            i_lo = int(np.ceil((x_c - window_m) / spacing - 0.5))
            i_hi = int(np.floor((x_c + window_m) / spacing - 0.5))
            if i_lo < 0:
                i_lo = 0
            if i_hi > n - 1:
                i_hi = n - 1
            for i in range(i_lo, i_hi + 1):
                b = f_base[i]
                wb = _point_value(chi_f, i, b, qb)
                vb_i = _point_value(chi_f, i, b, vb)
                sig = (ks * wb + cs * vb_i) / bw
                if (i + 0.5) * spacing >= x_c:
                    if sig > peak_front[i]:
                        peak_front[i] = sig
                else:
                    if sig > peak_rear[i]:
                        peak_rear[i] = sig
                if abs(wb) > max_disp[i]:
                    max_disp[i] = abs(wb)
                if abs(vb_i) > max_vel[i]:
                    max_vel[i] = abs(vb_i)
                a_i = abs(_point_value(chi_f, i, b, ab))
                if a_i > max_acc[i]:
                    max_acc[i] = a_i
                if f_fast[i] > extremes[3]:
                    extremes[3] = f_fast[i]
                j = f_slab[i]
                s_scc = (kf * (_point_value(psi_f, i, j, qs) - wb) + cf * (_point_value(psi_f, i, j, vs) - vb_i)) / sw
                if s_scc > extremes[4]:
                    extremes[4] = s_scc
                if sig > extremes[5]:
                    extremes[5] = sig
        if step % hist_stride == 0 and n_hist < hist.shape[0]:
            hist[n_hist, 0] = t
            hist[n_hist, 1] = x_c
            for j in range(n_w):
                hist[n_hist, 2 + j] = p_out[j]
                hist[n_hist, 6 + j] = wr_out[j]
            for mi in range(monitored.shape[0]):
                i = monitored[mi]
                col = HIST_WHEEL_COLS + HIST_PER_FASTENER * mi
                hist[n_hist, col] = f_fast[i]
                if integrate_sub:
                    b = f_base[i]
                    j = f_slab[i]
                    wb = _point_value(chi_f, i, b, qb)
                    vb_i = _point_value(chi_f, i, b, vb)
                    hist[n_hist, col + 1] = (kf * (_point_value(psi_f, i, j, qs) - wb)
                                             + cf * (_point_value(psi_f, i, j, vs) - vb_i)) / sw
                    hist[n_hist, col + 2] = (ks * wb + cs * vb_i) / bw
                    hist[n_hist, col + 3] = wb
                    hist[n_hist, col + 4] = vb_i
                    hist[n_hist, col + 5] = _point_value(chi_f, i, b, ab)
            n_hist += 1
    return STATUS_OK, n_steps


@njit(cache=True)
def accelerations_once(t, qr, vr, qs, vs, qb, vb, zv, vv, x_c0, speed, wheel_off, veh, p_const,
                       load_mode, track_mode, profile, prof_x0, prof_dx, ramp,
                       tp, rail_w2, n_rm, psi_f, chi_f, f_slab, f_base,
                       slab_w2, base_w2, slab_diag, c_slab, c_base, c_mat, base_scc, base_sub,
                       ar, as_, ab, av, f_fast, p_out, wr_out):
    """One evaluation of the kernel's right-hand side (for tests against the assembled matrices)."""
    n = psi_f.shape[0]
    phi_w = np.zeros((wheel_off.shape[0], qr.shape[0]))
    us = np.zeros(qs.shape)
    ub = np.zeros(qb.shape)
    _accelerations(t, qr, vr, qs, vs, qb, vb, zv, vv, ar, as_, ab, av,
                   x_c0, speed, wheel_off, veh, p_const, load_mode, track_mode,
                   profile, prof_x0, prof_dx, ramp,
                   tp, rail_w2, n_rm, psi_f, chi_f, f_slab, f_base,
                   slab_w2, base_w2, slab_diag, c_slab, c_base, c_mat, base_scc, base_sub,
                   phi_w, np.zeros(n), np.zeros(n), us, ub, f_fast, p_out, wr_out,
                   np.array([0, qs.shape[0], 0, qb.shape[0], 0, n], dtype=np.int64), np.zeros(qb.shape[1]))
