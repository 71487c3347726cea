"""The half car, as both kernels step it: the irregularity under a wheel and the car's accelerations.

:func:`vtdaf.model.kernels.explicit.run_kernel` (the car on the modal track) and
:func:`vtdaf.model.kernels.quasi_static_track.run_low_speed_kernel` (the car on the quasi-static track) call
these for every car at every step, so that the two integrators move the same car on the same profile.
"""

from __future__ import annotations

from vtdaf.model.kernels.cache import cached_njit
from vtdaf.model.kernels.layout import (BOGIE_STRIDE, FASTMATH, PHI_BOGIE1, PHI_CAR, VEH_CPZ, VEH_CSZ, VEH_GRAVITY,
                                        VEH_JC, VEH_JT, VEH_KPZ, VEH_KSZ, VEH_LC, VEH_LT, VEH_MC, VEH_MT, VEH_MW,
                                        Z_BOGIE1, Z_CAR, Z_WHEEL)


@cached_njit()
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


@cached_njit(fastmath=FASTMATH)
def _car_accelerations(zv, vv, veh, p, av):
    """Accelerations of the ten vehicle DOFs (indices Z_*, PHI_*) into ``av`` [m/s^2, rad/s^2] for
    displacements ``zv``, velocities ``vv`` and wheel/rail forces ``p`` (4,) [N]: gravity, one primary
    spring-damper per wheel, one secondary per bogie ([Zhai2020] sec. 2.2, the half car of paper Sec. 2.1)."""
    mc, jc, mt, jt, mw = veh[VEH_MC], veh[VEH_JC], veh[VEH_MT], veh[VEH_JT], veh[VEH_MW]
    kpz, cpz, ksz, csz = veh[VEH_KPZ], veh[VEH_CPZ], veh[VEH_KSZ], veh[VEH_CSZ]
    lc, lt, g = veh[VEH_LC], veh[VEH_LT], veh[VEH_GRAVITY]
    fc = mc * g
    mcb = 0.0
    for b in range(2):
        db = lc if b == 0 else -lc
        iz = Z_BOGIE1 + BOGIE_STRIDE * b
        ip = PHI_BOGIE1 + BOGIE_STRIDE * b
        zt = zv[iz]
        bt = zv[ip]
        fs = ksz * (zv[Z_CAR] + db * zv[PHI_CAR] - zt) + csz * (vv[Z_CAR] + db * vv[PHI_CAR] - vv[iz])
        fc -= fs
        mcb -= db * fs
        ft = mt * g + fs
        mtb = 0.0
        for k in range(2):
            dw = lt if k == 0 else -lt
            iw = Z_WHEEL + 2 * b + k
            fp = kpz * (zt + dw * bt - zv[iw]) + cpz * (vv[iz] + dw * vv[ip] - vv[iw])
            ft -= fp
            mtb -= dw * fp
            av[iw] = (mw * g + fp - p[2 * b + k]) / mw
        av[iz] = ft / mt
        av[ip] = mtb / jt
    av[Z_CAR] = fc / mc
    av[PHI_CAR] = mcb / jc

