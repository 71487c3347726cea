"""One continuous concrete base (track.base_continuity = continuous) carried by sine modes (vtdaf.model.track.SineModes).

Per rail (defaults): base m_b = 2500 x 3.1 x 0.3 / 2 = 1162.5 kg/m, EI_b = 1.1334e8 N m^2, subgrade
k_s = 1.7e8 N/m^2, so l_c = (4 EI_b / k_s)^(1/4) = 1.2779 m; SCC k_f = 1.25e9 N/m^2.  The reference is the
free-free FE base over the whole track (solver.continuous_base_shapes = free_free_fe), which works on short
tracks only; the closed forms (paper Eqs. 9-10, the Fourier solution of the infinite layered track) are in
tests/test_system.py, run there with both base representations.
"""

import numpy as np
import pytest
from scipy.integrate import quad

from vtdaf import config as vc
from vtdaf.model import simulate as sim
from vtdaf.model.prepared import SimulationError
from vtdaf.model import system as sy
from vtdaf.model import track as trk
from vtdaf.model.kernels.layout import TRACK_FULL

W = 69.45e3  # static wheel load per rail [N] (Table 1: 138.9 kN per axle)


def _cfg(n_slabs, start_offset_m, run_length_m, **solver):
    return vc.load_config(overrides={
        "track": {"n_slabs": n_slabs, "base_continuity": "continuous"},
        "solver": {"start_offset_m": start_offset_m, "run_length_m": run_length_m, **solver}})


def _bogie_stress(model, xc):
    """Static subgrade stress [Pa] under every fastener for two axles at xc +- 1.25 m, W each."""
    tr, system = model.track, model.system
    q = sy.static_solve(system, sy.rail_load_vector(tr, system, xc + np.array([-1.25, 1.25]), [W, W]))
    return sy.subgrade_stress_readout(tr, system) @ q


# --------------------------------------------------------------------------- modes and overlap integrals


def test_sine_modes_closed_form_and_overlaps():
    """SineModes: unit modal mass, omega_k^2 = EI (k pi / L)^4 / m, and the closed-form overlap over a
    slab footprint equals scipy quad; the FE-slab x sine-base integral of build_track (Gauss quadrature on
    pieces) equals quad of the same product.  306.18 m, 480 modes (k pi / L up to 4.9 rad/m)."""
    length, m, ei = 306.18, 1162.5, 1.1334e8
    modes = trk.sine_modes(length, m, ei, 480)
    k = np.array([1, 7, 240, 480])
    np.testing.assert_allclose(modes.omega2[k - 1], ei * (k * np.pi / length) ** 4 / m, rtol=1e-12)
    full = trk.sine_overlap(modes, 0.0, length)
    np.testing.assert_allclose(full, np.eye(480) / m, rtol=0, atol=1e-12 / m)
    lo, hi = 100.1234, 105.7234  # one slab's footprint
    over = trk.sine_overlap(modes, lo, hi)
    s = modes.scale
    for a, b in ((1, 1), (3, 250), (479, 480), (480, 480)):
        ref = quad(lambda x, a=a, b=b: s * s * np.sin(a * np.pi * x / length) * np.sin(b * np.pi * x / length), lo, hi,
                   limit=200, epsabs=0.0, epsrel=1e-12)[0]
        assert over[a - 1, b - 1] == pytest.approx(ref, rel=1e-10, abs=1e-14 / m)
    # the quadrature route of build_track on the same sine modes agrees with the closed form
    np.testing.assert_allclose(trk._overlap_integral(modes, 0.0, modes, 0.0, lo, hi), over, rtol=0,
                               atol=1e-10 / m)
    # slab FE mode x base sine mode over the footprint
    cfg = _cfg(54, 43.09, 220.0)
    tr = trk.build_track(cfg)
    assert isinstance(tr.base_modes, trk.SineModes) and tr.n_bases == 1
    j, p = 20, 20  # slab 20 and its (only) pair with the base
    assert tr.couple_slab[p] == j
    x0 = tr.slab_x0[j]
    for m_s, k_b in ((0, 0), (5, 300), (9, tr.base_modes.omega2.size - 1)):
        def f(x, m_s=m_s, k_b=k_b):
            return tr.slab_modes.shape(np.array([x - x0]))[0, m_s] * tr.base_modes.shape(np.array([x]))[0, k_b]
        ref = quad(f, x0, x0 + tr.slab_modes.length_m, limit=400, epsabs=0.0, epsrel=1e-11)[0]
        assert tr.couple_matrix[p, m_s, k_b] == pytest.approx(ref, rel=1e-8, abs=1e-12 / np.sqrt(975.0 * 1162.5))


def test_mode_count_follows_characteristic_length():
    """solver.continuous_base_modes = 0 keeps base wavelengths down to l_c = (4 EI_b / k_s)^(1/4):
    n = ceil(2 L / l_c) = ceil(2 x 306.18 / 1.2779) = 480 on the paper's track; with the whole-track
    reading (k_s halved) l_c = 1.5197 m and n = 403; an explicit count is taken as given."""
    ei_b = 0.5 * 3.25e10 * 3.1 * 0.3**3 / 12
    assert trk.characteristic_length_m(ei_b, 1.7e8) == pytest.approx(1.27792, rel=1e-5)
    assert trk.build_track(_cfg(54, 43.09, 220.0)).chi_f.shape[1] == 480
    whole = vc.load_config(overrides={"track": {"base_continuity": "continuous", "layer_values": "whole_track"}})
    assert trk.build_track(whole).chi_f.shape[1] == 403
    assert trk.build_track(_cfg(54, 43.09, 220.0, continuous_base_modes=123)).chi_f.shape[1] == 123
    # the jointed default keeps its 18 free-free FE modes per base
    jointed = trk.build_track(vc.load_config())
    assert isinstance(jointed.base_modes, trk.BeamModes) and jointed.chi_f.shape == (486, 18)


# --------------------------------------------------------------------------- convergence on the paper's track


def test_static_stress_converges_with_base_modes():
    """Paper's track (306.18 m), jointed slabs on one continuous base: the static subgrade stress under a
    bogie (two axles of 69.45 kN, 2.5 m apart) at mid-track, on a slab joint and mid-slab, against 800 modes.
    Worst difference within 10 m of the bogie, relative to the peak; measured: 150 modes 0.8-1.9 %, 300
    modes 2.6e-4 - 9.7e-4, 480 (the derived count) 3.4e-5 - 1.5e-4."""
    models = {n: sim.build_model(_cfg(54, 43.09, 220.0, continuous_base_modes=n)) for n in (150, 300, 0, 800)}
    tr = models[800].track
    err = {}
    for xc in (tr.fastener_x[243], tr.slab_x0[27] - 0.035, tr.slab_x0[27] + 2.8):
        ref = _bogie_stress(models[800], xc)
        assert 1.5e4 < ref.max() < 2.5e4  # ~19 kPa: paper Fig. 5's range
        near = np.abs(tr.fastener_x - xc) < 10.0
        for n in (150, 300, 0):
            e = np.max(np.abs(_bogie_stress(models[n], xc)[near] - ref[near])) / ref.max()
            err[n] = max(err.get(n, 0.0), e)
    assert err[150] > err[300] > err[0]
    assert 5e-3 < err[150] < 3e-2
    assert err[300] < 2e-3
    assert err[0] < 3e-4


# --------------------------------------------------------------------------- against the FE-mode base


@pytest.fixture(scope="module")
def sine_and_fe():
    """18 slabs (102.06 m): the car runs from 45 m, more than 20 m from both ends, where free-free and
    simply supported ends give the same track.  Sine base: 160 modes (the derived count); FE base: 200 on
    0.2 m elements (4 per half wavelength of the last mode; the slab's 10 modes do not notice the coarser
    mesh), which halves the FE eigenproblem."""
    sine = sim.build_model(_cfg(18, 45.0, 26.0))
    fe = sim.build_model(_cfg(18, 45.0, 26.0, continuous_base_shapes="free_free_fe", base_modes=200,
                              fe_element_length_m=0.2))
    assert sine.track.chi_f.shape[1] == 160
    return sine, fe


def test_sine_base_matches_fe_base_statics_and_frequencies(sine_and_fe):
    """Static subgrade stress under a bogie within 10 m of it (at a fastener, at a joint, mid-slab), the
    exact quasi-static peaks at the DAF fasteners and the 10 lowest natural frequencies (43.65-43.7 Hz,
    the track bouncing on the subgrade) of the sine-mode base agree with the FE-mode base.  Measured:
    stresses 1.1e-4, frequencies 1.7e-4 (the half-wavenumber shift between free and pinned ends)."""
    sine, fe = sine_and_fe
    tr = sine.track
    for xc in (tr.fastener_x[81], tr.slab_x0[9] - 0.035, tr.slab_x0[9] + 2.8):
        a, b = _bogie_stress(sine, xc), _bogie_stress(fe, xc)
        near = np.abs(tr.fastener_x - xc) < 10.0
        assert np.max(np.abs(a[near] - b[near])) < 3e-4 * b.max()
    d = sine.daf_fasteners()
    assert d.size == 10
    qs_s, qs_f = sim.quasi_static_reference(sine), sim.quasi_static_reference(fe)
    np.testing.assert_allclose(qs_s.peak_front_Pa[d], qs_f.peak_front_Pa[d], rtol=3e-4)
    np.testing.assert_allclose(qs_s.peak_rear_Pa[d], qs_f.peak_rear_Pa[d], rtol=3e-4)
    f_s = np.sqrt(np.linalg.eigvalsh(sine.system.k)[:10]) / (2 * np.pi)
    f_f = np.sqrt(np.linalg.eigvalsh(fe.system.k)[:10]) / (2 * np.pi)
    assert 43.0 < f_s[0] < 44.0
    np.testing.assert_allclose(f_s, f_f, rtol=5e-4)


def test_sine_base_matches_fe_base_dynamics(sine_and_fe):
    """400 km/h over an irregular rail (lambda = 0.99, seed 3), the car with Hertz contact, dt = 1e-4 s:
    peak subgrade stress (front and rear bogie), peak base displacement and acceleration at the 10 DAF
    fasteners.  Measured: stresses and displacements 1.6e-4, accelerations 4e-4."""
    from vtdaf.model.scenario import irregularity

    sine, fe = sine_and_fe
    _, eta = irregularity(sine.cfg, sine.track.length_m, 0.99, 3)
    rs = sim.run_dynamic(sine, 400.0, eta, sine.cfg.irregularity.dx_m)
    rf = sim.run_dynamic(fe, 400.0, eta, fe.cfg.irregularity.dx_m)
    d = sine.daf_fasteners()
    for a, b, tol in ((rs.peak_front_Pa, rf.peak_front_Pa, 1e-3), (rs.peak_rear_Pa, rf.peak_rear_Pa, 1e-3),
                      (rs.base_disp_max_m, rf.base_disp_max_m, 1e-3), (rs.base_acc_max_m_s2, rf.base_acc_max_m_s2, 5e-3)):
        np.testing.assert_allclose(a[d], b[d], rtol=tol)
    assert rs.peak_front_Pa[d].max() > 1.05 * sim.quasi_static_reference(sine).peak_front_Pa[d].max()


# --------------------------------------------------------------------------- kernel: one body, always active


def test_active_window_on_one_base_paper_track():
    """Paper's track, one sine base (480 modes), 400 km/h over 36 m on an irregular rail (lambda = 0.99):
    the active window (slabs only; the one base is always integrated) against integrating every slab, at
    the fasteners the whole car passes.  Flexural waves run along the one base under the held slabs, so a
    window costs more than on the jointed track (tests/test_params.py: 3e-5 at 40 m).  Measured with the
    default open irregularity band: 1.3e-3 at 40 m, 9.0e-5 at 60 m (the sensitivity variant's window), 1.2e-6
    at 100 m (with the 2 m band: 3.0e-4, 1.3e-5, 6.5e-7; the short waves excite more of the waves that run
    along the one base)."""
    import dataclasses

    from vtdaf.model.scenario import irregularity

    cfg = vc.load_config(overrides={"track": {"base_continuity": "continuous"},
                                        "solver": {"run_length_m": 36.0, "start_offset_m": 140.0}})
    model = sim.build_model(cfg)
    _, eta = irregularity(cfg, model.track.length_m, 0.99, 1)
    idx = model.daf_fasteners()
    peaks = {}
    for w in (0.0, 40.0, 60.0):
        solver = dataclasses.replace(cfg.solver, active_window_m=w)
        run = sim.run_dynamic(dataclasses.replace(model, cfg=dataclasses.replace(cfg, solver=solver)), 400.0, eta,
                              cfg.irregularity.dx_m)
        peaks[w] = np.concatenate([run.peak_front_Pa[idx], run.peak_rear_Pa[idx]])
    assert peaks[0.0].size > 40 and np.all(peaks[0.0] > 1e4)
    err = {w: np.max(np.abs(peaks[w] / peaks[0.0] - 1)) for w in (40.0, 60.0)}
    assert err[40.0] < 2e-3 and err[60.0] < 1.5e-4 and err[60.0] < 0.2 * err[40.0]


# --------------------------------------------------------------------------- stability


def test_stable_time_step_includes_the_base_modes():
    """system.stable_time_step sees the base's sine modes.  With the derived count (80 on 9 slabs, highest
    base mode 1.2 kHz) the rail still governs and the limit is the jointed track's (1.81e-4 s); with 200
    modes the highest base mode, omega^2 = EI_b (200 pi / L)^4 / m_b + (k_s + k_f) / m_b (Lanczos finds it
    within 1 %), governs and the limit drops to Zhai's 2 / omega (x safety 0.95, within 3 %)."""
    jointed = sim.build_model(vc.load_config(overrides={"track": {"n_slabs": 9},
                                                            "solver": {"start_offset_m": 22.0, "run_length_m": 24.0}}))
    derived = sim.build_model(_cfg(9, 22.0, 24.0))
    lim_j = jointed.stability(TRACK_FULL, with_car=False)
    lim_d = derived.stability(TRACK_FULL, with_car=False)
    assert lim_d.governing == "rail" and lim_d.dt_max_s == pytest.approx(lim_j.dt_max_s, rel=1e-3)
    many = sim.build_model(_cfg(9, 22.0, 24.0, continuous_base_modes=200))
    lim = many.stability(TRACK_FULL, with_car=False)
    tr = many.track
    m_b = tr.base_modes.mass_per_length_kg_m
    w_base = np.sqrt(tr.base_modes.omega2[-1] + (tr.k_sub + tr.k_scc) / m_b)
    assert lim.governing == "base"
    assert lim.omega_max_rad_s == pytest.approx(w_base, rel=1e-2)
    assert lim.dt_max_s == pytest.approx(0.95 * 2.0 / lim.omega_max_rad_s, rel=3e-2)
    assert lim.dt_max_s < 0.5 * lim_j.dt_max_s
    with pytest.raises(SimulationError, match="base"):
        sim.run_dynamic(many, 400.0, np.zeros(4), 100.0, dt_s=1.1 * lim.dt_max_s, run_length_m=1.0)
