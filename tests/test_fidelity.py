"""vtdaf.stats.fidelity: the (v, λ) surface against the paper's Eqs. 23-24, on synthetic fit tables whose
offsets from Eqs. 23-24 are known, with Eqs. 17-24 written out here by hand."""

import numpy as np
import pandas as pd
import pytest

from vtdaf import tables
from vtdaf.stats import fidelity


def _eq23_24(v, lam):
    """The paper's Eqs. 17-24 with its printed coefficients (written again, not taken from vtdaf)."""
    i_mu_v = 0.0 if v <= 100 else (0.0041 * v - 0.41 if v <= 300 else 0.002 * v + 0.22)
    i_beta_v = 0.0003 * v if v <= 100 else (0.0035 * v - 0.32 if v <= 350 else 0.0021 * v + 0.17)
    i_mu_lam = 1.08 * (lam - 0.632) + 0.003 * np.exp((lam - 0.632) / 0.07)
    i_beta_lam = 3.91 * lam - 6.94 * lam ** 2 + 5.09 * lam ** 3
    return 0.2403 * i_mu_v * i_mu_lam + 0.1994 * i_mu_v + 1.0, 0.1187 * i_beta_v * i_beta_lam


SPEEDS, LAMS = (100.0, 150.0, 300.0, 400.0), (0.0, 0.25, 0.632, 0.99)


def _fits(mu_off, beta_off, seeds=3):
    """Fit rows whose seed mean is Eq. 23 x (1 + mu_off(v, λ)), Eq. 24 x (1 + beta_off(v, λ)); seeds at ±d."""
    rows = []
    for v in SPEEDS:
        for lam in LAMS:
            mu, beta = _eq23_24(v, lam)
            for s in range(seeds):
                d = 0.002 * (s - (seeds - 1) / 2)
                rows.append({"v_kmh": v, "lam": lam, "seed": s, "gumbel_lsq_mu": mu * (1 + mu_off(v, lam)) + d,
                             "gumbel_lsq_beta": beta * (1 + beta_off(v, lam)) + d})
    return pd.DataFrame(rows)


def test_cells_are_the_surface_with_known_offsets():
    fits = _fits(lambda v, lam: 0.01 * (v / 100), lambda v, lam: -0.1 if lam == 0.99 else 0.05)
    cells = fidelity.surface_cells(fits, mu_col="gumbel_lsq_mu", beta_col="gumbel_lsq_beta")
    assert list(cells.columns) == list(tables.SURFACE_CELLS.columns)
    # v >= 150 and λ > 0 only: 3 speeds x 3 λ
    assert len(cells) == 9 and cells["v_kmh"].min() == 150.0 and cells["lam"].min() == 0.25
    for r in cells.itertuples():
        mu, beta = _eq23_24(r.v_kmh, r.lam)
        assert r.mu_paper == pytest.approx(mu, rel=1e-12) and r.beta_paper == pytest.approx(beta, rel=1e-12)
        assert r.mu_rel == pytest.approx(0.01 * r.v_kmh / 100, rel=1e-9)
        assert r.beta_rel == pytest.approx(-0.1 if r.lam == 0.99 else 0.05, rel=1e-9)
        assert r.n_seeds == 3 and r.mu_sd == pytest.approx(0.002)
        if mu - 1 >= 0.04:
            assert r.dyn_rel == pytest.approx((mu * (1 + 0.01 * r.v_kmh / 100) - 1) / (mu - 1) - 1, rel=1e-9)
        else:
            assert np.isnan(r.dyn_rel)


def test_summary_shares_rms_and_worst_cell():
    mu_off = {150.0: 0.015, 300.0: -0.025, 400.0: 0.04}
    fits = _fits(lambda v, lam: mu_off.get(v, 0.0), lambda v, lam: -0.2 if (v, lam) == (300.0, 0.25) else 0.1)
    cells = fidelity.surface_cells(fits, mu_col="gumbel_lsq_mu", beta_col="gumbel_lsq_beta")
    s = fidelity.surface_summary(cells).set_index("quantity")
    rel = np.array([0.015] * 3 + [-0.025] * 3 + [0.04] * 3)
    # 150 and 300 km/h within 3 %, 400 km/h not: 6 of 9
    assert s.loc["share_mu_within_3pct", "value"] == pytest.approx(6 / 9)
    assert s.loc["rms_mu_rel", "value"] == pytest.approx(np.sqrt(np.mean(rel ** 2)), rel=1e-9)
    assert s.loc["worst_mu_rel", "value"] == pytest.approx(0.04, rel=1e-9)
    assert s.loc["worst_mu_rel", "v_kmh"] == 400.0
    assert s.loc["share_beta_within_15pct", "value"] == pytest.approx(8 / 9)
    w = s.loc["worst_beta_rel"]
    assert w["value"] == pytest.approx(-0.2, rel=1e-9) and (w["v_kmh"], w["lam"]) == (300.0, 0.25)
    at_v = fidelity.surface_summary(cells)
    at_v = at_v[at_v["quantity"] == "rms_mu_rel_at_v"].set_index("v_kmh")["value"]
    assert at_v.to_dict() == pytest.approx({150.0: 0.015, 300.0: 0.025, 400.0: 0.04}, rel=1e-9)


def test_comparison_rows_name_every_cell_and_summary():
    fits = _fits(lambda v, lam: 0.0, lambda v, lam: 0.0, seeds=1)
    cells = fidelity.surface_cells(fits, mu_col="gumbel_lsq_mu", beta_col="gumbel_lsq_beta")
    summary = fidelity.surface_summary(cells)
    rows = pd.DataFrame(fidelity.comparison_rows(cells, summary))
    assert len(rows) == 2 * len(cells) + len(summary)
    cell = rows[rows["where"] == "Eq. 23 surface v=300 lam=0.99"].iloc[0]
    assert cell["paper"] == pytest.approx(_eq23_24(300.0, 0.99)[0]) and cell["ours"] == pytest.approx(cell["paper"])
    assert rows["where"].is_unique
    assert rows[rows["where"] == "Eqs. 23-24 surface share_mu_within_3pct"]["ours"].iloc[0] == 1.0
    assert np.isnan(cells["mu_sd"]).all()  # one seed: no spread


def test_missing_column_is_named():
    with pytest.raises(ValueError, match="'mu'"):
        fidelity.surface_cells(pd.DataFrame({"v_kmh": [400.0], "lam": [0.5], "beta": [0.1]}))
