"""Selective mass scaling of the low-speed runs (vtdaf.model.mass_scaling, solver.low_speed_mass_scaling_Hz).

Checked against what this code does not make: the assembled stiffness and damping matrices (the kernel's
accelerations over the scaled masses), scipy's generalised symmetric eigen-solver (the highest frequency of
the scaled track), and the unscaled explicit run at solver.dt_s (the reference the 5 km/h acceptance is
held to: every fastener's DAF within 1e-5, mu - 1 and beta within 5 %).
"""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from vtdaf.model import mass_scaling
from vtdaf.model import prepared as prep_mod
from vtdaf.model import simulate as sim
from vtdaf.model import system as sy
from vtdaf.model.kernels.explicit import accelerations_once
from vtdaf.model.kernels.layout import LOAD_CONSTANT, LOAD_VEHICLE, N_VEH_DOF, TRACK_FULL, State
from vtdaf.model.params import ConfigError, from_dict
from vtdaf.model.prepared import SimulationError
from vtdaf.stats.scenario_fit import run_scenario

SHORT = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 22.0, "run_length_m": 24.0}}
SCALED = {**SHORT, "solver": {**SHORT["solver"], "low_speed_mass_scaling_Hz": 600.0,
                              "low_speed_explicit_dt_s": 2.3e-4}}
REFERENCE = {**SHORT, "solver": {**SHORT["solver"], "low_speed_mass_scaling_Hz": 0.0,
                                 "low_speed_explicit_dt_s": 0.0}}


@pytest.fixture(scope="module")
def scaled():
    return sim.build_model(from_dict(SCALED))


def test_the_modes_above_the_cut_off_are_made_heavy_enough_to_vibrate_at_it(scaled):
    """Each mode's own frequency sqrt(K_ii / m_i) is its own below 600 Hz and 600 Hz above; the rail's short
    modes and the slabs' and bases' bending modes are among the scaled, the bases' rigid-body modes not."""
    system = scaled.system
    inv = scaled.low_speed_inv_mass()
    k_ii = np.diag(system.k)
    own_hz = np.sqrt(k_ii * inv) / (2 * np.pi)
    unscaled = np.sqrt(k_ii) / (2 * np.pi) <= 600.0
    np.testing.assert_allclose(own_hz[~unscaled], 600.0, rtol=1e-12)
    assert np.array_equal(inv[unscaled], np.ones(unscaled.sum()))
    nr, ns = system.n_rail, system.n_slab_dof
    assert 0 < np.sum(~unscaled[:nr]) < nr and np.sum(~unscaled[nr:nr + ns]) > 0
    assert np.all(unscaled[nr + ns::scaled.track.chi_f.shape[1]])  # each base's first (rigid-body) mode
    rail, slab, base = scaled.prepared(full=False).low_speed_inv_mass
    assert rail.shape == (scaled.track.n_dst,) and np.all(rail[nr:] == 1.0)
    assert np.array_equal(np.concatenate([rail[:nr], slab.ravel(), base.ravel()]), inv)


def test_the_kernel_divides_the_assembled_forces_by_the_scaled_masses(scaled):
    """accelerations_once with the scaled masses at a random track state equals -M^-1 (K q + C v) of
    system.assemble (no car, no wheel force)."""
    tr, system = scaled.track, scaled.system
    rng = np.random.default_rng(11)
    n = system.n_dof
    size = np.ones(n)
    size[:system.n_rail] = 1.0 / (1.0 + np.arange(system.n_rail)) ** 2
    q, v = rng.standard_normal(n) * size * 1e-3, rng.standard_normal(n) * size * 1e-2
    qr, qs, qb = system.split(q, tr)
    vr, vs, vb = system.split(v, tr)
    state = State(qr, vr, qs, vs, qb, vb, np.zeros(N_VEH_DOF), np.zeros(N_VEH_DOF))
    run, track = sim.kernel_args(scaled, 10.0, np.zeros(4), 1.0, ramp_m=0.0, load_mode=LOAD_CONSTANT,
                                 p_const=np.zeros(4), x_c0=0.5 * tr.length_m)
    rail, slab, base = scaled.prepared(full=False).low_speed_inv_mass
    w = accelerations_once(0.0, state, run._replace(inv_mass_rail=rail, inv_mass_slab=slab, inv_mass_base=base),
                           track)
    got = np.concatenate([w.ar[:system.n_rail], w.as_.ravel(), w.ab.ravel()])
    inv = scaled.low_speed_inv_mass()
    expected = -inv * (system.k @ q + system.c @ v)
    terms = inv * (np.abs(system.k) @ np.abs(q) + np.abs(system.c) @ np.abs(v))
    assert np.max(np.abs(got - expected) / terms) < 1e-9
    assert np.min(inv) < 0.5  # the scaling is not a no-op here


def test_the_scaled_tracks_highest_frequency_is_the_generalised_eigenvalue(scaled):
    """The track alone (no car): the highest natural frequency stable_time_step finds on the scaled track
    equals the largest eigenvalue of K x = w^2 M x (scipy.linalg.eigh with M = diag(m_i)), and is below the
    unscaled track's."""
    system = scaled.system
    inv = scaled.low_speed_inv_mass()
    w2 = scipy.linalg.eigh(system.k, np.diag(1.0 / inv), eigvals_only=True)
    lim = sy.stable_time_step(scaled.track, system, None, None, inv_mass=inv)
    assert lim.omega_max_rad_s == pytest.approx(np.sqrt(w2[-1]), rel=1e-8)
    plain = sy.stable_time_step(scaled.track, system, None, None)
    assert plain.omega_max_rad_s == pytest.approx(np.sqrt(np.linalg.eigvalsh(system.k)[-1]), rel=1e-8)
    assert lim.omega_max_rad_s < 0.8 * plain.omega_max_rad_s and lim.dt_max_s > 1.25 * plain.dt_max_s


def test_a_5kmh_run_on_the_scaled_track_meets_the_acceptance_against_the_reference(scaled):
    """lambda = 0.99 at 5 km/h: the run at 2.3e-4 s on the track scaled above 600 Hz against the explicit run
    at solver.dt_s = 1e-4 s without scaling: every DAF within 1e-5, mu - 1 and beta within 5 %.  The step is
    unstable without the scaling (refused, naming the key) and stable with it."""
    reference = run_scenario(sim.build_model(from_dict(REFERENCE)), 5.0, 0.99, 0)
    fast = run_scenario(scaled, 5.0, 0.99, 0)
    assert reference.run.dt_s == 1e-4 and fast.run.dt_s == 2.3e-4
    d = np.abs(fast.daf["daf"].to_numpy() - reference.daf["daf"].to_numpy())
    assert np.max(d) < 1e-5
    assert abs((fast.fit.mu - 1) / (reference.fit.mu - 1) - 1) < 0.05
    assert abs(fast.fit.beta / reference.fit.beta - 1) < 0.05
    assert scaled.stability().dt_max_s < 2.3e-4 < scaled.stability(scaled=True).dt_max_s
    unscaled = sim.build_model(from_dict({**SCALED, "solver": {**SCALED["solver"], "low_speed_mass_scaling_Hz": 0.0}}))
    with pytest.raises(SimulationError, match=r"solver.low_speed_explicit_dt_s = 0.00023 s is unstable"):
        unscaled.prepared()


def test_every_inverse_mass_one_runs_the_unscaled_arithmetic_bit_for_bit(scaled):
    """The kernel's scaled branch with every 1 / m_i = 1 gives the unscaled run's peaks exactly (x * 1.0 is
    x), at 300 km/h, where the config scales nothing."""
    from vtdaf.model.scenario import irregularity

    _, eta = irregularity(scaled.cfg, scaled.track.length_m, 0.632, 0)
    plain = sim.run_dynamic(scaled, 300.0, eta, 0.025)
    prep = scaled.prepared(full=False)
    ones = tuple(np.ones_like(a) for a in prep.low_speed_inv_mass)
    lim = scaled.stability()
    n = prep_mod.n_steps_of(scaled.cfg, 300.0, scaled.cfg.solver.dt_s)
    state = sim.initial_state(scaled, 0.0, 0.025, eta, 300.0 * prep_mod.KMH, scaled.cfg.solver.ramp_length_m,
                              TRACK_FULL, LOAD_VEHICLE, np.zeros(4))
    same = prep_mod.integrate(prep, 300.0, scaled.cfg.solver.dt_s, n, state, eta, 0.025, profile_x0=0.0,
                              ramp_m=scaled.cfg.solver.ramp_length_m, track_mode=TRACK_FULL, load_mode=LOAD_VEHICLE,
                              p_const=np.zeros(4), monitored=None, lim=lim, label="ones", inv_mass=ones)
    assert np.array_equal(plain.peak_front_Pa, same.peak_front_Pa)
    assert np.array_equal(plain.peak_rear_Pa, same.peak_rear_Pa)


def test_the_prepared_file_carries_the_scaling_and_its_runs_equal_the_models(scaled, tmp_path):
    """prepared.save/load keeps the inverse masses and the scaled stable step; the 5 km/h run on the loaded
    file is the built model's run bit for bit; the time-step table says which speeds run scaled."""
    from vtdaf.model.scenario import irregularity

    path = tmp_path / "prepared.npz"
    prep_mod.save(scaled.prepared(), path)
    back = prep_mod.load(path, scaled.cfg)
    assert back.low_speed_stability == scaled.stability(scaled=True)
    assert all(np.array_equal(a, b) for a, b in zip(back.low_speed_inv_mass, scaled.prepared().low_speed_inv_mass))
    _, eta = irregularity(scaled.cfg, scaled.track.length_m, 0.5, 0)
    a = prep_mod.run(back, 5.0, eta, 0.025)
    b = sim.run_dynamic(scaled, 5.0, eta, 0.025)
    assert a.dt_s == b.dt_s == 2.3e-4
    assert np.array_equal(a.peak_front_Pa, b.peak_front_Pa) and np.array_equal(a.peak_rear_Pa, b.peak_rear_Pa)
    cols = prep_mod.time_step_columns(back, [5, 300])
    assert list(cols["mass_scaling_Hz"]) == [600.0, 0.0] and list(cols["dt_s"]) == [2.3e-4, 1e-4]
    assert list(cols["stable_dt_s"]) == [scaled.stability(scaled=True).dt_max_s, scaled.stability().dt_max_s]
    plain = dataclasses.replace(scaled, cfg=from_dict(REFERENCE), _stability={})
    assert plain.prepared().low_speed_inv_mass is None and plain.prepared().low_speed_stability is None


def test_a_bad_cut_off_is_refused_naming_the_key():
    with pytest.raises(ConfigError, match=r"solver.low_speed_mass_scaling_Hz: got -1.0; allowed: >= 0"):
        from_dict({"solver": {"low_speed_mass_scaling_Hz": -1.0}})
    with pytest.raises(ValueError, match="must be > 0 Hz"):
        mass_scaling.inverse_modal_masses(None, 0.0)
