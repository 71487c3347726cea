"""The low-speed kernel: the half car integrated in time on a quasi-static track.

The kernel of ``solver.low_speed_method = quasi_static_track``.  The car's ten DOFs follow Zhai's method
as in :func:`vtdaf.model.kernels.explicit.run_kernel` (the same equations, :mod:`vtdaf.model.kernels.car`);
the track has no state of its own: it answers the wheel loads at once through tabulated influence lines
(:class:`vtdaf.model.kernels.layout.LowSpeedTables`, built by :mod:`vtdaf.model.low_speed`, which also says
why and what it leaves out), so that the contact forces solve four nonlinear equations every step.
:func:`vtdaf.model.simulate.run_quasi_static_track` fills the arguments and reads the outputs.
"""

from __future__ import annotations

import numpy as np

from vtdaf.model.kernels.cache import cached_njit
from vtdaf.model.kernels.car import _car_accelerations, _interp
from vtdaf.model.kernels.layout import (FASTMATH, HIST_PER_FASTENER, HIST_WHEEL_COLS, N_READ, N_VEH_DOF, N_WHEELS,
                                        RD_BASE, RD_FASTENER, RD_SCC, RD_SUBGRADE, STATUS_BLOWUP,
                                        STATUS_NO_CONVERGENCE, STATUS_NONFINITE, STATUS_OK, VEH_G_HERTZ, VEH_GRAVITY,
                                        VEH_MC, VEH_MT, VEH_MW, Z_WHEEL)
from vtdaf.model.kernels.records import _record_peak, _record_wheels, _window_fasteners


@cached_njit()
def _lagrange4(x, x0, dx, n):
    """Node m and the weights of nodes m-1 ... m+2 of the cubic Lagrange interpolant at x on the grid
    x0 + k dx, k = 0 ... n-1 (m clamped so that the four nodes exist)."""
    u = (x - x0) / dx
    m = int(np.floor(u))
    if m < 1:
        m = 1
    if m > n - 3:
        m = n - 3
    f = u - m
    w0 = -f * (f - 1.0) * (f - 2.0) / 6.0
    w1 = (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0
    w2 = -(f + 1.0) * f * (f - 2.0) / 2.0
    w3 = (f + 1.0) * f * (f - 1.0) / 6.0
    return m, w0, w1, w2, w3


@cached_njit()
def _solve4(a, b):
    """Solve a x = b (4 x 4, partial pivoting) in place: b becomes x, a is overwritten."""
    n = 4
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(a[r, c]) > abs(a[p, c]):
                p = r
        if p != c:
            for k in range(n):
                a[c, k], a[p, k] = a[p, k], a[c, k]
            b[c], b[p] = b[p], b[c]
        for r in range(c + 1, n):
            f = a[r, c] / a[c, c]
            for k in range(c, n):
                a[r, k] -= f * a[c, k]
            b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for k in range(c + 1, n):
            s -= a[c, k] * b[k]
        b[c] = s / a[c, c]


@cached_njit()
def _quasi_static_contact(t, zv, run, tab, p, wr, flex, jac, rhs, eta):
    """Wheel/rail forces ``p`` [N] (in: a first guess) and rail displacements ``wr`` [m] under the wheels at
    time t [s] on the quasi-static track: the four Hertz laws (paper Eq. 2)

        P_j = ((z_j - eta_j - sum_k F_jk P_k) / G)^(3/2)   (0 when the bracket is not positive)

    with F the tabulated flexibility at the car's position, solved by Newton's method.  Returns the
    number of iterations, or -1 without convergence within ``run.max_iter``."""
    n_w = run.wheel_off.shape[0]
    x_c = run.x_c0 + run.speed * t
    g_h = run.veh[VEH_G_HERTZ]
    m, w0, w1, w2, w3 = _lagrange4(x_c, tab.flex_x0, tab.flex_dx, tab.flex.shape[0])
    fl = tab.flex
    for j in range(n_w):
        for k in range(n_w):
            flex[j, k] = (w0 * fl[m - 1, j, k] + w1 * fl[m, j, k] + w2 * fl[m + 1, j, k]
                          + w3 * fl[m + 2, j, k])
        x_j = x_c + run.wheel_off[j]
        e = _interp(run.profile, run.prof_x0, run.prof_dx, x_j)
        if run.ramp > 0.0:
            fade = (x_j - (run.x_c0 + run.wheel_off[j])) / run.ramp
            if fade < 1.0:
                e *= max(fade, 0.0)
        eta[j] = e
    for it in range(run.max_iter):
        for j in range(n_w):
            w = 0.0
            for k in range(n_w):
                w += flex[j, k] * p[k]
            wr[j] = w
            dz = zv[Z_WHEEL + j] - w - eta[j]
            if dz > 0.0:
                h = (dz / g_h) ** 1.5
                dh = 1.5 * h / dz
            else:
                h = 0.0
                dh = 0.0
            rhs[j] = h - p[j]
            for k in range(n_w):
                jac[j, k] = dh * flex[j, k]
            jac[j, j] += 1.0
        _solve4(jac, rhs)
        worst = 0.0
        for j in range(n_w):
            p[j] += rhs[j]
            if not abs(rhs[j]) <= worst:     # a NaN update makes worst NaN: never converged
                worst = abs(rhs[j])
        if not worst <= run.p_tol:
            continue
        for j in range(n_w):
            w = 0.0
            for k in range(n_w):
                w += flex[j, k] * p[k]
            wr[j] = w
        return it + 1
    return -1


@cached_njit(fastmath=FASTMATH)
def run_low_speed_kernel(n_steps, dt, run, tab, zv, vv, out):
    """Integrate the half car over ``n_steps`` steps of ``dt`` [s] on the quasi-static track.

    The car's ten DOFs follow Zhai's method as in :func:`vtdaf.model.kernels.explicit.run_kernel` (same
    equations, same indices); the track answers the wheel loads at once through the tables ``tab``
    (:class:`~vtdaf.model.kernels.layout.LowSpeedTables`), so that the contact forces solve four nonlinear
    equations every step (:func:`_quasi_static_contact`).  ``zv``, ``vv`` (N_VEH_DOF,) hold the initial
    state on entry and the final one on return.  ``out`` (:class:`~vtdaf.model.kernels.layout.Outputs`) as
    in ``run_kernel``: per-fastener peak stresses split front/rear at the car centre and maxima of the
    base readouts within ``run.window_m`` of it; the base velocity and acceleration are finite differences
    in time of the base displacement (three-point backward formulas; 0 until a fastener has been read on
    three consecutive steps); ``extremes`` and ``hist`` in the columns of ``run_kernel``.

    Returns (status, step): STATUS_OK, STATUS_NONFINITE, STATUS_BLOWUP or STATUS_NO_CONVERGENCE.
    """
    peak_front, peak_rear, extremes, hist = out.peaks[0], out.peaks[1], out.extremes, out.hist
    max_disp, max_vel, max_acc = out.max_disp, out.max_vel, out.max_acc
    n_w = run.wheel_off.shape[0]
    n_f = peak_front.shape[0]
    lines, line_start = tab.lines, tab.line_start
    n_loc = lines.shape[1]
    spacing, window_m, monitored, hist_stride = run.spacing, run.window_m, run.monitored, run.hist_stride
    p = np.zeros(n_w)
    wr = np.zeros(n_w)
    flex = np.zeros((n_w, n_w))
    jac = np.zeros((n_w, n_w))
    rhs = np.zeros(n_w)
    eta = np.zeros(n_w)
    av = np.zeros(N_VEH_DOF)
    av0 = np.zeros(N_VEH_DOF)
    rd = np.zeros(N_READ)
    lm = np.zeros(n_w, dtype=np.int64)
    lw = np.zeros((n_w, 4))
    # the base displacement of the last two steps each fastener was read, and that step
    wb1 = np.zeros(n_f)
    wb2 = np.zeros(n_f)
    last = np.full(n_f, -10, dtype=np.int64)
    run_len = np.zeros(n_f, dtype=np.int64)
    n_mon = monitored.shape[0]
    mon_vel, mon_acc, mon_w1, mon_w2 = np.zeros(n_mon), np.zeros(n_mon), np.zeros(n_mon), np.zeros(n_mon)
    mon_rd = np.zeros((n_mon, N_READ))

    # the contact at t = 0, Newton started from the static wheel load (the car's weight over four wheels)
    veh = run.veh
    p_static = (veh[VEH_MC] + 2.0 * veh[VEH_MT] + 4.0 * veh[VEH_MW]) * veh[VEH_GRAVITY] / n_w
    for j in range(n_w):
        p[j] = p_static
    if _quasi_static_contact(0.0, zv, run, tab, p, wr, flex, jac, rhs, eta) < 0:
        return STATUS_NO_CONVERGENCE, 0
    _car_accelerations(zv, vv, run.veh, p, av)
    for e in range(extremes.shape[0]):
        extremes[e] = -np.inf
    extremes[1] = np.inf
    n_hist = 0
    for step in range(1, n_steps + 1):
        if step == 1:
            a1, a2, b1, b2 = 0.5 * dt * dt, 0.0, dt, 0.0
        else:
            a1, a2, b1, b2 = dt * dt, -0.5 * dt * dt, 1.5 * dt, -0.5 * dt
        for d in range(N_VEH_DOF):
            zv[d] += vv[d] * dt + a1 * av[d] + a2 * av0[d]
            vv[d] += b1 * av[d] + b2 * av0[d]
            av0[d] = av[d]
        t = step * dt
        if _quasi_static_contact(t, zv, run, tab, p, wr, flex, jac, rhs, eta) < 0:
            bad = False
            for j in range(n_w):
                if not np.isfinite(p[j]):
                    bad = True
            return (STATUS_NONFINITE if bad else STATUS_NO_CONVERGENCE), step
        _car_accelerations(zv, vv, run.veh, p, av)

        bad = False
        for j in range(n_w):
            if not np.isfinite(p[j]) or not np.isfinite(wr[j]) or not np.isfinite(zv[Z_WHEEL + j]):
                bad = True
        if bad:
            return STATUS_NONFINITE, step
        for j in range(n_w):
            if abs(wr[j]) > run.blowup_m or abs(zv[Z_WHEEL + j]) > run.blowup_m:
                return STATUS_BLOWUP, step

        # --- outputs ---
        x_c = run.x_c0 + run.speed * t
        _record_wheels(p, wr, extremes)
        for j in range(n_w):
            m, w0, w1, w2, w3 = _lagrange4(x_c + run.wheel_off[j], 0.0, tab.line_dx, 1 << 62)
            lm[j] = m
            lw[j, 0], lw[j, 1], lw[j, 2], lw[j, 3] = w0, w1, w2, w3
        i_lo, i_hi = _window_fasteners(x_c, 0.0, window_m, spacing, n_f)
        for i in range(i_lo, i_hi + 1):
            _readouts(lines, line_start[i], n_loc, i, p, lm, lw, rd)
            sig = rd[RD_SUBGRADE]
            wb = rd[RD_BASE]
            _record_peak(i, sig, wb, x_c, spacing, peak_front, peak_rear, max_disp)
            run_len[i] = run_len[i] + 1 if last[i] == step - 1 else 1
            if run_len[i] >= 3:
                vb = (3.0 * wb - 4.0 * wb1[i] + wb2[i]) / (2.0 * dt)
                ab = (wb - 2.0 * wb1[i] + wb2[i]) / (dt * dt)
                if abs(vb) > max_vel[i]:
                    max_vel[i] = abs(vb)
                if abs(ab) > max_acc[i]:
                    max_acc[i] = abs(ab)
            wb2[i] = wb1[i]
            wb1[i] = wb
            last[i] = step
            if rd[RD_FASTENER] > extremes[3]:
                extremes[3] = rd[RD_FASTENER]
            if rd[RD_SCC] > extremes[4]:
                extremes[4] = rd[RD_SCC]
            if sig > extremes[5]:
                extremes[5] = sig
        # the monitored fasteners are read every step (their finite differences need it), in or out of the window
        for mi in range(monitored.shape[0]):
            i = monitored[mi]
            _readouts(lines, line_start[i], n_loc, i, p, lm, lw, rd)
            wb = rd[RD_BASE]
            if step >= 3:
                mon_vel[mi] = (3.0 * wb - 4.0 * mon_w1[mi] + mon_w2[mi]) / (2.0 * dt)
                mon_acc[mi] = (wb - 2.0 * mon_w1[mi] + mon_w2[mi]) / (dt * dt)
            mon_w2[mi] = mon_w1[mi]
            mon_w1[mi] = wb
            for r in range(N_READ):
                mon_rd[mi, r] = rd[r]
        if step % hist_stride == 0 and n_hist < hist.shape[0]:
            hist[n_hist, 0] = t
            hist[n_hist, 1] = x_c
            for j in range(n_w):
                hist[n_hist, 2 + j] = p[j]
                hist[n_hist, 2 + N_WHEELS + j] = wr[j]
            for mi in range(monitored.shape[0]):
                col = HIST_WHEEL_COLS + HIST_PER_FASTENER * mi
                hist[n_hist, col] = mon_rd[mi, RD_FASTENER]
                hist[n_hist, col + 1] = mon_rd[mi, RD_SCC]
                hist[n_hist, col + 2] = mon_rd[mi, RD_SUBGRADE]
                hist[n_hist, col + 3] = mon_rd[mi, RD_BASE]
                hist[n_hist, col + 4] = mon_vel[mi]
                hist[n_hist, col + 5] = mon_acc[mi]
            n_hist += 1
    return STATUS_OK, n_steps


@cached_njit(fastmath=FASTMATH)
def _readouts(lines, start, n_loc, i, p, lm, lw, rd):
    """The N_READ readouts under fastener i for wheel forces ``p`` [N]: sum_k P_k line_i(x_k), each line read by
    the cubic Lagrange weights ``lw[k]`` of its node ``lm[k]`` (global grid indices) into ``rd``."""
    for r in range(N_READ):
        rd[r] = 0.0
    for k in range(p.shape[0]):
        m = lm[k] - start
        if m < 1 or m > n_loc - 3:
            continue
        pk = p[k]
        for r in range(N_READ):
            rd[r] += pk * (lw[k, 0] * lines[i, m - 1, r] + lw[k, 1] * lines[i, m, r]
                           + lw[k, 2] * lines[i, m + 1, r] + lw[k, 3] * lines[i, m + 2, r])
