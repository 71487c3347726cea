"""vtdaf.paper holds the paper's printed numbers: every one of them occurs in the paper's text, and the
other modules take theirs from it (spot checks of the readers)."""

import math
import re
from pathlib import Path

import pytest

from vtdaf import paper

PAPER_TEXT = Path(__file__).resolve().parents[2] / "shared" / "paper" / "seed-paper-redacted.txt"

_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
#: Constants stored in SI where the paper prints another unit: the factor to the printed unit.
PRINTED_UNIT = {"static_axle_load_N": 1e-3}  # printed in kN


def _numbers(text: str) -> set[float]:
    """Every number of the text: digit groups joined ("1.711 8", "34,934"), powers of ten ("3.217×10^{-5}",
    "1.176×10 ⁵") and per cents (also as fractions)."""
    text = text.replace("−", "-")
    variants = {text, re.sub(r"(?<=\d) (?=\d)", "", text), text.replace(",", "")}
    out: set[float] = set()
    for t in variants:
        for m in re.finditer(r"(-?\d+(?:\.\d+)?)\s*×\s*10\s*\^?\{?\s*([-⁻]?[\d⁰¹²³⁴⁵⁶⁷⁸⁹]+)\}?", t):
            out.add(float(m.group(1)) * 10.0 ** int(m.group(2).translate(_SUPERSCRIPTS)))
        for m in re.finditer(r"-?\d+(?:\.\d+)?(%)?", t):
            x = float(m.group(0).rstrip("%"))
            out.add(x)
            out.add(-x)
            if m.group(1):
                out.add(x / 100.0)
                out.add(-x / 100.0)
    return out


def _constants(obj, key=""):
    """(key, number) of every number in a constant of vtdaf.paper (dicts, tuples, nested)."""
    if isinstance(obj, bool) or isinstance(obj, str):
        return
    if isinstance(obj, (int, float)):
        yield key, float(obj)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _constants(k, key)
            yield from _constants(v, k if isinstance(k, str) else key)
    elif isinstance(obj, (tuple, list)):
        for v in obj:
            yield from _constants(v, key)


CONSTANTS = sorted(name for name in vars(paper) if name.isupper() and not name.startswith("_"))


@pytest.fixture(scope="module")
def printed():
    if not PAPER_TEXT.exists():
        pytest.skip(f"the paper's text is not at {PAPER_TEXT}")
    return _numbers(PAPER_TEXT.read_text())


def test_the_module_holds_the_tables_and_equations():
    assert {"TABLE1_VEHICLE", "TABLE2_TRACK", "TABLE3_SEGMENTS", "TABLE7", "TABLE8", "TABLE9", "EQ13_BOUNDARY",
            "EQ17", "EQ21", "EQ22", "MU_CHAR_HIGH", "FIG13_QUANTILES", "COMPARISON_VALUES"} <= set(CONSTANTS)
    assert len(paper.TABLE9) == 30 and len(paper.TABLE7) == 10 and len(paper.TABLE1_VEHICLE) == 14


@pytest.mark.parametrize("name", CONSTANTS)
def test_every_number_occurs_in_the_paper(name, printed):
    missing = []
    for key, x in _constants(getattr(paper, name)):
        x_printed = x * PRINTED_UNIT.get(key, 1.0)
        if not any(math.isclose(x_printed, y, rel_tol=1e-9, abs_tol=1e-12) for y in printed):
            missing.append((key, x))
    assert missing == [], f"{name}: not in the paper's text: {missing}"


def test_a_number_that_is_not_printed_is_found_missing(printed):
    # the check can fail: Eq. 23 at λ = 0 (1.0354) and the 1.036 once typed for it are not in the text
    assert not any(math.isclose(1.0354, y, rel_tol=1e-9) for y in printed)
    assert not any(math.isclose(1.036, y, rel_tol=1e-9) for y in printed)


def test_the_comparison_labels_cover_every_printed_result():
    v = paper.COMPARISON_VALUES
    assert len(v) == 2 + 3 + 4 + 5 + 4 + 4 + 5 + 8 + 30 + 4 + 6 + 1 + 1 + 1
    assert v["Eq. 17 slope (100,300]"] == 0.0041 and v["Eq. 18 slope (0,100]"] == 0.0003
    assert v["Table 9 prediction v=400 lam=0.99 p=0.95"] == 2.16 == v["Sec. 4.3 phi(400,0.99,0.95)"]
    assert v["Fig. 13 p=0.95 lam in [0.75,1)"] == 1.91 and v["Table 8 beta min relative residual"] == -0.0542


def test_the_readers_take_their_numbers_from_it():
    from vtdaf.inspection import management
    from vtdaf.model import irregularity
    from vtdaf.model.params import SPEC, from_dict
    from vtdaf.stats import predictor_curves

    cfg = from_dict()
    assert cfg.vehicle.car_body_mass_kg == 34934.0 + 8000.0
    assert SPEC["vehicle"]["primary_stiffness_N_m"].paper == paper.TABLE1_VEHICLE["primary_stiffness_N_m"]
    assert cfg.subgrade.stiffness_N_m2 == paper.TABLE2_TRACK["subgrade"]["stiffness_N_m2"]
    assert irregularity.TABLE3_SEGMENTS is paper.TABLE3_SEGMENTS
    coef = predictor_curves.PredictorCoefficients.paper()
    assert (coef.mu_char_high, coef.mu_lam_c, coef.beta_v_slopes) == (1.4397, 0.07, (0.0003, 0.0035, 0.0021))
    assert management.table7.__defaults__[0] is paper.TABLE7
    assert paper.GRID_SPEEDS_KMH == tuple(float(v) for v in _config_grid()["speeds_kmh"])
    assert paper.GRID_LAMS == tuple(float(x) for x in _config_grid()["lams"])


def _config_grid():
    import yaml

    return yaml.safe_load((Path(__file__).resolve().parents[1] / "config.yaml").read_text())["grid"]
