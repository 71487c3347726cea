"""The explicit kernel: the car and the modal track stepped together (numba, arrays in, preallocated arrays out).

Nothing here reads files, prints or allocates per step.  :mod:`vtdaf.model.prepared` fills the argument
groups of :mod:`vtdaf.model.kernels.layout` (:meth:`vtdaf.model.simulate.Model.prepared` the ``Track``,
:func:`vtdaf.model.prepared.run_args` the ``Run``; :func:`vtdaf.model.simulate.kernel_args` hands both to a
caller), checks the time step and shapes the outputs.  The indices, the sign convention and the units are
the layout's; the car's accelerations are :mod:`vtdaf.model.kernels.car`'s, the per-step records
:mod:`vtdaf.model.kernels.records`'.

Time integration: Zhai's explicit two-step method ([Zhai2020] sec. 2.6; W. Zhai, Int. J. Numer. Meth. Eng.
39 (1996) 4199-4214) with psi = phi = 1/2::

    X_{n+1} = X_n + V_n dt + (1/2 + psi) A_n dt^2 - psi A_{n-1} dt^2
    V_{n+1} = V_n + (1 + phi) A_n dt - phi A_{n-1} dt

and psi = phi = 0 on the first step.
"""

from __future__ import annotations

import numpy as np
# The kernel calls scipy.fft.dst.  Only numba's compiler needs scipy.fft (scipy imports it on first access) and
# rocket-fft's registrations: a process that loads the kernels from the cache needs rocket-fft's C library
# alone (vtdaf.model.kernels.native_fft).
import scipy

from vtdaf.model.kernels.cache import cached_njit
from vtdaf.model.kernels.car import _car_accelerations, _interp
from vtdaf.model.kernels.layout import (FASTMATH, HIST_PER_FASTENER, HIST_WHEEL_COLS, LOAD_CONSTANT, LOAD_VEHICLE,
                                        N_VEH_DOF, N_WHEELS, STATUS_BLOWUP, STATUS_NONFINITE, STATUS_OK, TP_BASE_W,
                                        TP_CF, TP_CP, TP_CS, TP_KF, TP_KP, TP_KS, TP_LENGTH, TP_RAIL_SCALE,
                                        TP_SLAB_W, TP_SPACING, TRACK_FULL, TRACK_RIGID_RAIL, VEH_G_HERTZ, Z_WHEEL,
                                        Work)
from vtdaf.model.kernels.records import _record_wheels, _window_fasteners


@cached_njit(fastmath=FASTMATH)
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


@cached_njit(fastmath=FASTMATH)
def _accelerations(t, st, run, trk, w):
    """Accelerations of every DOF at time t [s] for the state ``st``
    (:class:`~vtdaf.model.kernels.layout.State`), into ``w.ar``, ``w.as_``, ``w.ab``, ``w.av``; fastener
    forces, wheel loads and rail-under-wheel displacements are left in ``w.f_fast``, ``w.p_out`` and
    ``w.wr_out`` (:class:`~vtdaf.model.kernels.layout.Work`).

    Only slabs ``act[0] <= j < act[1]``, bases ``act[2] <= b < act[3]`` (and the fasteners
    ``act[4] <= i < act[5]`` on those slabs) get new accelerations: the rest of the substructure is at rest
    far from the car and holds its state (see ``solver.active_window_m``).

    One continuous base (a single base under several slabs) is one body: it is always active and all its
    modes get accelerations.  The SCC forces of the slabs that hold their state are then constant; their
    generalised forces on the base come summed in ``w.frozen_scc`` (n_bm,) (see :func:`_frozen_scc`), so
    that a step costs the active slabs only, not all of them."""
    qr, vr, qs, vs, qb, vb, zv, vv = st.qr, st.vr, st.qs, st.vs, st.qb, st.vb, st.zv, st.vv
    ar, as_, ab, av = w.ar, w.as_, w.ab, w.av
    f_fast, p_out, wr_out, act, frozen_scc = w.f_fast, w.p_out, w.wr_out, w.act, w.frozen_scc
    phi_w, work_n, work_n2, us, ub = w.phi_w, w.work_n, w.work_n2, w.us, w.ub
    load_mode, track_mode, x_c0, speed = run.load_mode, run.track_mode, run.x_c0, run.speed
    wheel_off, veh, p_const, ramp = run.wheel_off, run.veh, run.p_const, run.ramp
    tp, rail_w2, n_rm, psi_f, chi_f, f_slab = trk.tp, trk.rail_w2, trk.n_rm, trk.psi_f, trk.chi_f, trk.f_slab
    c_slab, c_base, c_mat = trk.c_slab, trk.c_base, trk.c_mat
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
        for c in range(n_w // N_WHEELS):
            lo = N_WHEELS * c
            _wheel_shapes(x_w[lo:lo + N_WHEELS], length, scale, n_rm, qr, phi_w[lo:lo + N_WHEELS],
                          wr_out[lo:lo + N_WHEELS])
    else:
        wr_out[:] = 0.0
    for j in range(n_w):
        wr = wr_out[j]
        if load_mode == LOAD_CONSTANT:
            p_out[j] = p_const[j]
        else:
            eta = _interp(run.profile, run.prof_x0, run.prof_dx, x_w[j])
            if ramp > 0.0:
                fade = (x_w[j] - (x_c0 + wheel_off[j])) / ramp
                if fade < 1.0:
                    eta *= max(fade, 0.0)
            dz = zv[N_VEH_DOF * (j // N_WHEELS) + Z_WHEEL + j % N_WHEELS] - wr - eta
            # written so that a NaN compression gives a NaN force (caught by the guard), not contact loss
            p_out[j] = 0.0 if dz <= 0.0 else (dz / veh[VEH_G_HERTZ]) ** 1.5

    # --- vehicle: the half cars, not coupled to one another (each hangs on its own wheels) ---
    if load_mode == LOAD_VEHICLE:
        for c in range(n_w // N_WHEELS):
            d, lo = N_VEH_DOF * c, N_WHEELS * c
            _car_accelerations(zv[d:d + N_VEH_DOF], vv[d:d + N_VEH_DOF], veh, p_out[lo:lo + N_WHEELS],
                               av[d:d + N_VEH_DOF])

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
    # selective mass scaling (vtdaf.model.mass_scaling): a heavier mode, the same forces; a branch apart, so
    # that the unscaled model runs exactly the arithmetic it ran before
    inv_r = run.inv_mass_rail
    scaled = inv_r.shape[0] > 0
    if scaled:
        for k in range(n_rm):
            ar[k] *= inv_r[k]

    if track_mode != TRACK_FULL:
        return

    # --- slabs: fastener loads, SCC self term (diagonal), bending ---
    slab_w2, slab_diag, base_w2, base_sub = trk.slab_w2, trk.slab_diag, trk.base_w2, trk.base_sub
    base_scc = trk.base_scc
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
    # --- slab-base coupling through the SCC layer, overlap p: C_p ub on the slab, C_p^T us on the base ---
    # Each side gets the force when it is active.  On one continuous base the held slabs' share is the
    # constant frozen_scc, so there an overlap pushes on the base only when its slab is active.
    one_base = n_b == 1 and n_s > 1
    if one_base:
        for q in range(n_bm):
            ab[0, q] += frozen_scc[q]
    for p in range(c_slab.shape[0]):
        j = c_slab[p]
        b = c_base[p]
        slab_on = s_lo <= j < s_hi
        base_on = b_lo <= b < b_hi and (slab_on or not one_base)
        if not (slab_on or base_on):
            continue
        for m in range(n_sm):
            acc = 0.0
            if base_on:
                # both directions in one pass, so that C_p (10 x 480 values on one sine base) is read once
                usm = kf * qs[j, m] + cf * vs[j, m]
                for q in range(n_bm):
                    acc += c_mat[p, m, q] * ub[b, q]
                    ab[b, q] += c_mat[p, m, q] * usm
            else:
                for q in range(n_bm):
                    acc += c_mat[p, m, q] * ub[b, q]
            if slab_on:
                as_[j, m] += acc
    if scaled:
        inv_s, inv_b = run.inv_mass_slab, run.inv_mass_base
        for j in range(s_lo, s_hi):
            for m in range(n_sm):
                as_[j, m] *= inv_s[j, m]
        for b in range(b_lo, b_hi):
            for m in range(n_bm):
                ab[b, m] *= inv_b[b, m]


@cached_njit(fastmath=FASTMATH)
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


@cached_njit()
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


@cached_njit()
def _update_active(x_c, tail, active_w, slab_x0, slab_len, base_x0, base_len, slab_f_start, act):
    """Slabs, bases and fasteners within ``active_w`` of a car centre, the lead car's at ``x_c`` and the last
    car's at ``x_c + tail`` (tail <= 0; 0 for one car) (everything when active_w <= 0)."""
    if active_w <= 0.0:
        act[0], act[1] = 0, slab_x0.shape[0]
        act[2], act[3] = 0, base_x0.shape[0]
    else:
        # one car: x_c - active_w as such (an added 0.0 lets LLVM contract the caller's x_c0 + v t otherwise,
        # which moves a slab's entry by a step in some runs)
        lo = x_c - active_w if tail == 0.0 else x_c + tail - active_w
        act[0], act[1] = _active_range(slab_x0, slab_len, lo, x_c + active_w)
        act[2], act[3] = _active_range(base_x0, base_len, lo, x_c + active_w)
    act[4] = slab_f_start[act[0]]
    act[5] = slab_f_start[act[1]]


@cached_njit(fastmath=FASTMATH)
def _point_value(shapes, i, body, x):
    """Value at fastener i of a beam's modal field x[body]: sum_m shapes[i, m] x[body, m]."""
    acc = 0.0
    for m in range(shapes.shape[1]):
        acc += shapes[i, m] * x[body, m]
    return acc


@cached_njit()
def work_arrays(st, run, trk):
    """The :class:`~vtdaf.model.kernels.layout.Work` arrays of one right-hand-side evaluation for this state,
    zeroed; everything active."""
    n = trk.psi_f.shape[0]
    n_w = run.wheel_off.shape[0]
    act = np.zeros(6, dtype=np.int64)
    act[1], act[3], act[5] = st.qs.shape[0], st.qb.shape[0], n
    return Work(ar=np.zeros(st.qr.shape[0]), as_=np.zeros(st.qs.shape), ab=np.zeros(st.qb.shape),
                av=np.zeros(st.zv.shape[0]), f_fast=np.zeros(n), p_out=np.zeros(n_w), wr_out=np.zeros(n_w),
                act=act, frozen_scc=np.zeros(st.qb.shape[1]), phi_w=np.zeros((n_w, st.qr.shape[0])),
                work_n=np.zeros(n), work_n2=np.zeros(max(n, n_w)), us=np.zeros(st.qs.shape),
                ub=np.zeros(st.qb.shape))


@cached_njit(fastmath=FASTMATH)
def run_kernel(n_steps, dt, run, trk, st, out):
    """Integrate the coupled system over ``n_steps`` steps of ``dt`` [s].

    ``run`` (:class:`~vtdaf.model.kernels.layout.Run`) and ``trk`` (:class:`~vtdaf.model.kernels.layout.Track`)
    are read only.  ``st`` (:class:`~vtdaf.model.kernels.layout.State`) holds the initial state on entry and
    the final state on return.  ``out`` (:class:`~vtdaf.model.kernels.layout.Outputs`), preallocated by the
    caller (:func:`~vtdaf.model.kernels.layout.output_arrays`):

    * ``peaks[2 c, i]``, ``peaks[2 c + 1, i]``: peak subgrade-surface stress [Pa] at fastener i that belongs
      to the front and the rear bogie of car c (0 leads), within ``run.window_m`` of a car centre; -inf where
      never evaluated.  The stress at an instant belongs to the bogie nearest the fastener: car c's while the
      fastener lies within half a car pitch of its centre (the lead car's ahead of that, the last car's
      behind), its front bogie while the car centre has not passed the fastener, its rear bogie after.  For
      one car this is the paper's front/rear split at the car centre;
    * ``max_disp``, ``max_vel``, ``max_acc``: peak ``|displacement|`` [m], ``|velocity|`` [m/s], ``|acceleration|``
      [m/s^2] of the base under each fastener while within the window;
    * ``extremes``: [max wheel force, min wheel force, max rail displacement under a wheel, max fastener
      force, max SCC stress, max subgrade stress];
    * ``hist``: every ``run.hist_stride``-th step, the columns described by ``HIST_*`` in
      :mod:`vtdaf.model.kernels.layout`.

    Returns (status, step): status 0 on success, 1 on a non-finite value, 2 when a wheel displacement
    exceeds ``run.blowup_m``; step is the step at which it stopped.
    """
    qr, vr, qs, vs, qb, vb, zv, vv = st.qr, st.vr, st.qs, st.vs, st.qb, st.vb, st.zv, st.vv
    peaks, extremes, hist = out.peaks, out.extremes, out.hist
    max_disp, max_vel, max_acc = out.max_disp, out.max_vel, out.max_acc
    x_c0, speed, load_mode, track_mode = run.x_c0, run.speed, run.load_mode, run.track_mode
    car_off = run.car_off
    n_cars = car_off.shape[0]
    tail = car_off[n_cars - 1]
    # car pitch (the territories of the cars are half a pitch either side of their centres)
    pitch = car_off[0] - car_off[1] if n_cars > 1 else 1.0
    active_w, window_m, blowup_m = run.active_w, run.window_m, run.blowup_m
    monitored, hist_stride = run.monitored, run.hist_stride
    tp, n_rm, psi_f, chi_f, f_slab, f_base = trk.tp, trk.n_rm, trk.psi_f, trk.chi_f, trk.f_slab, trk.f_base
    c_slab, c_mat, slab_f_start = trk.c_slab, trk.c_mat, trk.slab_f_start
    slab_x0, slab_len, base_x0, base_len = trk.slab_x0, trk.slab_len, trk.base_x0, trk.base_len
    n = psi_f.shape[0]
    n_sm = psi_f.shape[1]
    n_bm = chi_f.shape[1]
    n_s = qs.shape[0]
    n_b = qb.shape[0]
    n_w = run.wheel_off.shape[0]
    n_dof_r = qr.shape[0]
    n_dof_v = zv.shape[0]
    spacing = tp[TP_SPACING]
    ks = tp[TP_KS]
    cs = tp[TP_CS]
    kf = tp[TP_KF]
    cf = tp[TP_CF]
    bw = tp[TP_BASE_W]
    sw = tp[TP_SLAB_W]

    w = work_arrays(st, run, trk)
    ar, as_, ab, av = w.ar, w.as_, w.ab, w.av
    f_fast, p_out, wr_out, act, frozen_scc = w.f_fast, w.p_out, w.wr_out, w.act, w.frozen_scc
    # the previous step's accelerations, for the two-step formula
    ar0 = np.zeros(n_dof_r)
    as0 = np.zeros((n_s, n_sm))
    ab0 = np.zeros((n_b, n_bm))
    av0 = np.zeros(n_dof_v)
    _update_active(x_c0, tail, active_w, slab_x0, slab_len, base_x0, base_len, slab_f_start, act)
    # one continuous base under jointed slabs: the held slabs' SCC forces on it, renewed when the set changes
    one_base = n_b == 1 and n_s > 1
    frozen_set = np.zeros(2, dtype=np.int64)
    if one_base:
        _frozen_scc(qs, vs, kf, cf, c_slab, c_mat, act, frozen_scc)
        frozen_set[0], frozen_set[1] = act[0], act[1]

    _accelerations(0.0, st, run, trk, w)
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
            for d in range(n_dof_v):
                zv[d] += vv[d] * dt + a1 * av[d] + a2 * av0[d]
                vv[d] += b1 * av[d] + b2 * av0[d]
                av0[d] = av[d]
        t = step * dt
        if integrate_sub:
            _update_active(x_c0 + speed * t, tail, active_w, slab_x0, slab_len, base_x0, base_len, slab_f_start,
                           act)
            if one_base and (act[0] != frozen_set[0] or act[1] != frozen_set[1]):
                _frozen_scc(qs, vs, kf, cf, c_slab, c_mat, act, frozen_scc)
                frozen_set[0], frozen_set[1] = act[0], act[1]
        _accelerations(t, st, run, trk, w)

        # --- guards: a NaN or a runaway ends the run; checked on the cheap wheel quantities ---
        bad = False
        for j in range(n_w):
            if not np.isfinite(p_out[j]) or not np.isfinite(wr_out[j]):
                bad = True
        if bad:
            return STATUS_NONFINITE, step
        for j in range(n_w):
            iw = N_VEH_DOF * (j // N_WHEELS) + Z_WHEEL + j % N_WHEELS
            if abs(wr_out[j]) > blowup_m or (integrate_vehicle and abs(zv[iw]) > blowup_m):
                return STATUS_BLOWUP, step

        # --- outputs ---
        x_c = x_c0 + speed * t
        _record_wheels(p_out, wr_out, extremes)
        if integrate_sub:
            i_lo, i_hi = _window_fasteners(x_c, tail, window_m, spacing, n)
            for i in range(i_lo, i_hi + 1):
                b = f_base[i]
                wb = _point_value(chi_f, i, b, qb)
                vb_i = _point_value(chi_f, i, b, vb)
                sig = (ks * wb + cs * vb_i) / bw
                # _record_peak's rule, written out: called here it costs a tenth of the step (15.5 against
                # 14.0 us); tests/test_low_speed.py holds the two kernels to the same peaks on a smooth rail.
                x_f = (i + 0.5) * spacing
                if n_cars == 1:
                    bg = 0 if x_f >= x_c else 1
                else:
                    # the car whose territory (half a pitch either side of its centre) holds the fastener
                    c = int(np.floor((x_c + 0.5 * pitch - x_f) / pitch))
                    c = min(max(c, 0), n_cars - 1)
                    bg = 2 * c if x_f >= x_c + car_off[c] else 2 * c + 1
                if sig > peaks[bg, i]:
                    peaks[bg, i] = sig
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
            for j in range(N_WHEELS):  # the lead car's wheels
                hist[n_hist, 2 + j] = p_out[j]
                hist[n_hist, 2 + N_WHEELS + j] = wr_out[j]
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


def accelerations_once(t, st, run, trk):
    """One evaluation of the kernel's right-hand side at time t [s] and state ``st``, everything active (for
    tests against the assembled matrices); returns the :class:`~vtdaf.model.kernels.layout.Work` arrays,
    accelerations in ``ar``, ``as_``, ``ab``, ``av``."""
    w = work_arrays(st, run, trk)
    _accelerations(t, st, run, trk, w)
    return w

