"""Eisenmann's dynamic factor at points worked by hand."""

import numpy as np
import pytest

from vtdaf.inspection import empirical as emp


def test_eisenmann_values():
    # Below 60 km/h η = 1: 1 + 2·0.1 = 1.2; at 200 km/h η = 1 + 140/140 = 2: 1 + 2·0.2·2 = 1.8.
    assert emp.eisenmann_daf(40.0, 2, 0.1) == pytest.approx(1.2)
    assert emp.eisenmann_daf(200.0, 2, 0.2) == pytest.approx(1.8)
    assert emp.eisenmann_daf(130.0, 3, 0.3) == pytest.approx(1 + 0.9 * 1.5)
    v = np.array([0.0, 59.9, 60.0, 130.0])
    np.testing.assert_allclose(emp.eisenmann_speed_factor(v), [1.0, 1.0, 1.0, 1.5])


def test_eisenmann_refuses_beyond_its_range():
    with pytest.raises(ValueError, match="0 <= v <= 200 km/h"):
        emp.eisenmann_daf(300.0, 2, 0.1)
    with pytest.raises(ValueError, match="delta must be > 0"):
        emp.eisenmann_daf(100.0, 2, 0.0)
