"""The model beside the field columns of the paper's Table 4 (vtdaf.stats.field_validation and `snakemake
validation`): the instrument's low-pass against the Butterworth closed form, a case's track against the
train it must hold, and a small `snakemake -j2 validation` run (tests/validation_small.yaml: both vehicles as
one car and as two, 300 km/h, two seeds) whose table is recomputed here from the run files it comes from, and
whose line comparison is recomputed from the table with Table 4's ranges typed from the paper."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from workflow_helpers import needs_snakemake, snakemake

from vtdaf import io, paper, tables
from vtdaf.figures.common import is_blank
from vtdaf.model.params import from_dict
from vtdaf.stats import field_validation as fv

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "validation_small.yaml"

# Table 4 of the paper, its field columns as printed (speed range [km/h]; displacement [mm], velocity [mm/s],
# acceleration [m/s^2]; Line 3's stress [kPa]); Line 3's displacement row repeats its stress row (left out).
TABLE4 = {"line1": ((74, 424), {"displacement_mm": (0.0, 0.3), "velocity_mm_s": (0.2, 30.9),
                                "acceleration_m_s2": (0.0, 6.6)}),
          "line2": ((45, 389), {"displacement_mm": (0.01, 0.41), "velocity_mm_s": (0.17, 4.64),
                                "acceleration_m_s2": (0.01, 6.02)}),
          "line3": ((150, 360), {"stress_kPa": (0.9, 19.3), "velocity_mm_s": (0.7, 11.2),
                                 "acceleration_m_s2": (0.11, 3.70)})}


def test_table4_field_ranges_are_the_papers():
    for line, (speeds, ranges) in TABLE4.items():
        f = paper.TABLE4_FIELD[line]
        assert f["speed_kmh"] == speeds
        for q in fv.FIELD_QUANTITIES:
            assert f[q] == ranges.get(q), (line, q)


@pytest.mark.parametrize("f_Hz", [10.0, 80.0, 240.0])
def test_instrument_low_pass_against_the_butterworth_closed_form(f_Hz):
    """A steady sine through the 80 Hz 4th-order low-pass keeps 1 / sqrt(1 + (f / f_c)^8) of its amplitude
    (the analogue Butterworth; at 10 kHz the bilinear map moves it by under 1 %)."""
    fs = 1e4
    t = np.arange(int(2.0 * fs)) / fs
    x = np.sin(2 * np.pi * f_Hz * t)
    y = fv.Instrument(80.0, 4).filter(x, fs)
    amplitude = np.max(np.abs(y[t > 1.0]))
    assert amplitude == pytest.approx(1.0 / np.sqrt(1.0 + (f_Hz / 80.0) ** 8), rel=0.01)


def test_instrument_starts_from_rest_at_the_first_sample():
    """A constant signal passes unchanged from its first sample (no start-up transient)."""
    y = fv.Instrument().filter(np.full(500, 3.0), 1e4)
    np.testing.assert_allclose(y, 3.0, rtol=1e-9)


def test_a_case_track_holds_its_train_with_the_single_cars_margins():
    """One car: the paper's track and start; eight CRH-2 cars: about 660 m, every wheel on the track."""
    one = fv.case_config(from_dict(), "crh380a_m2", 1)
    assert (one.track.n_slabs, one.solver.start_offset_m) == (54, pytest.approx(43.09))
    assert one.vehicle == from_dict().vehicle
    eight = fv.case_config(from_dict(), "crh2", 8)
    length = eight.track_length_m
    assert 640.0 < length < 700.0
    assert eight.vehicle.preset == "crh2" and eight.train.cars == 8
    tail = eight.solver.start_offset_m - 7 * eight.vehicle.car_length_m - 20.0
    head = eight.solver.start_offset_m + eight.solver.run_length_m + 7 * eight.vehicle.car_length_m
    assert tail > 20.0 and length - head > 40.0


def test_sample_fasteners_put_the_monitored_one_first():
    stretch = np.arange(100, 420)
    s = fv.sample_fasteners(stretch, 16)
    assert s[0] == 260 and len(set(s)) == s.size and s.size in (16, 17)
    assert s.min() == 100 and s.max() == 419


@pytest.fixture(scope="module")
def validation_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("validation")
    r = snakemake("--directory", str(d), "--configfile", str(SMALL), "-j2", "validation")
    assert r.returncode == 0, r.stderr[-3000:]
    return d / "results" / "validation"


def _stats_from_peaks(peaks: pd.DataFrame) -> pd.DataFrame:
    """The four statistics recomputed here from a run file's per-fastener columns."""
    rows = []
    cols = {("stress_kPa", "none"): ("stress_max_Pa", 1e-3), ("static_stress_kPa", "none"): ("sigma0_max_Pa", 1e-3),
            ("displacement_mm", "none"): ("base_disp_max_m", 1e3), ("velocity_mm_s", "none"): ("base_vel_max_m_s", 1e3),
            ("acceleration_m_s2", "none"): ("base_acc_max_m_s2", 1.0),
            ("velocity_mm_s", "lowpass_80Hz"): ("base_vel_filtered_max_m_s", 1e3),
            ("acceleration_m_s2", "lowpass_80Hz"): ("base_acc_filtered_max_m_s2", 1.0)}
    for key, g in peaks.groupby(["vehicle", "cars", "v_kmh", "lam", "seed"]):
        for (q, flt), (col, k) in cols.items():
            part = g[g["sampled"]] if flt != "none" else g
            v = part[col].to_numpy() * k
            mon = float(g.loc[g["monitored"], col].iloc[0]) * k
            for stat, value in (("monitored", mon), ("median", np.median(v)), ("p95", np.percentile(v, 95)),
                                ("max", v.max())):
                rows.append((*key, q, flt, stat, value))
        rows.append((*key, "wheel_force_kN", "none", "max", g["wheel_force_max_N"].iloc[0] / 1e3))
        rows.append((*key, "rail_displacement_mm", "none", "max", g["rail_disp_max_m"].iloc[0] * 1e3))
    return pd.DataFrame(rows, columns=["vehicle", "cars", "v_kmh", "lam", "seed", "quantity", "filter", "statistic",
                                       "value"])


@needs_snakemake
@pytest.mark.workflow
def test_the_validation_table_is_its_run_files_statistics(validation_run):
    table = io.read_table(validation_run / "validation.parquet", tables.VALIDATION)
    assert set(table["vehicle"]) == {"crh380a_m2", "crh2"} and set(table["cars"]) == {1, 2}
    assert io.read_units(validation_run / "validation.parquet")["v_kmh"] == "km/h"
    peaks = pd.concat([io.read_table(p, tables.VALIDATION_PEAKS)
                       for p in sorted((validation_run / "cases").rglob("*_peaks.parquet"))], ignore_index=True)
    per_run = peaks.groupby(["vehicle", "cars", "seed"])
    assert per_run.ngroups == 8 and (per_run["monitored"].sum() == 1).all()
    assert per_run["sampled"].sum().between(5, 6).all()  # five spread over the stretch, and the monitored one
    mine = _stats_from_peaks(peaks)
    keys = ["vehicle", "cars", "v_kmh", "lam", "seed", "quantity", "filter", "statistic"]
    both = table.merge(mine, on=keys, suffixes=("", "_here"), validate="one_to_one")
    assert len(both) == len(table) == len(mine)
    np.testing.assert_allclose(both["value"], both["value_here"], rtol=1e-12)
    # every statistic is a physical value: a passage loads the foundation beyond its static state
    st = table.set_index(keys)["value"]
    for veh in ("crh380a_m2", "crh2"):
        for cars in (1, 2):
            k = (veh, cars, 300.0, 0.632, 0)
            assert st[(*k, "stress_kPa", "none", "median")] > st[(*k, "static_stress_kPa", "none", "median")] > 10.0
            # the causal 4th-order Butterworth overshoots a step by 11 %: a filtered peak stays below 1.15 x
            assert st[(*k, "velocity_mm_s", "lowpass_80Hz", "max")] <= st[(*k, "velocity_mm_s", "none", "max")] * 1.15


@needs_snakemake
@pytest.mark.workflow
def test_the_line_comparison_is_recomputed_from_the_table(validation_run):
    table = io.read_table(validation_run / "validation.parquet", tables.VALIDATION)
    lines = io.read_table(validation_run / "field_lines.parquet", tables.VALIDATION_LINES)
    assert set(lines["line"]) == {"line1", "line2", "line3"}
    for row in lines.itertuples(index=False):
        (v0, v1), ranges = TABLE4[row.line]
        assert (row.field_low, row.field_high) == ranges[row.quantity]
        sub = table[(table["v_kmh"] >= v0) & (table["v_kmh"] <= v1) & (table["vehicle"] == row.vehicle)
                    & (table["cars"] == row.cars) & (table["lam"] == row.lam) & (table["quantity"] == row.quantity)
                    & (table["filter"] == row.filter) & (table["statistic"] == row.statistic)]["value"].to_numpy()
        assert row.n_runs == sub.size == 2
        assert row.model_max == pytest.approx(sub.max(), rel=1e-15)
        inside = np.mean((sub >= ranges[row.quantity][0]) & (sub <= ranges[row.quantity][1]))
        assert row.share_within == inside
    # Line 3's stress range ends at the static stress alone: the model's median lies above it
    l3 = lines[(lines["line"] == "line3") & (lines["quantity"] == "stress_kPa") & (lines["statistic"] == "median")]
    assert (l3["above_by"] > 0).all()
    assert not is_blank(validation_run / "validation.png")


@needs_snakemake
@pytest.mark.workflow
def test_the_default_target_runs_no_validation_and_a_bad_vehicle_is_refused(tmp_path):
    r = snakemake("--directory", str(tmp_path), "-n", "--quiet", "rules")
    assert r.returncode == 0 and "validation_case" not in r.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("validation:\n  vehicles: [crh9]\n")
    r = snakemake("--directory", str(tmp_path), "--configfile", str(bad), "-n", "validation")
    assert r.returncode != 0 and "validation.vehicles: unknown vehicle 'crh9'" in r.stderr + r.stdout
