"""The reconstructed friction model of [PTMC07] Sec. 4.2 (NOTES 2)."""

from __future__ import annotations

import numpy as np
import pytest

from sehb_cli.physics.friction import FrictionModel

MODEL = FrictionModel()


def test_minimum_over_valid_domain_is_the_papers_mu_min():
    """notes 2: the minimum over 2 to 5 bar and up to 17.75 m/s is 0.301 at 2 bar, 17.75 m/s."""
    p = np.linspace(2e5, 5e5, 61)[:, None]
    v = np.linspace(1.0, 17.75, 68)[None, :]
    mu = MODEL.mu(p, v)
    assert mu.min() == pytest.approx(0.301, abs=0.0005)
    i, j = np.unravel_index(mu.argmin(), mu.shape)
    assert p[i, 0] == 2e5 and v[0, j] == 17.75


def test_range_over_the_valid_pressures():
    """notes 2: about 0.30 to 0.47 over 2 to 5 bar (at service sliding speeds 5 to 17.75 m/s)."""
    p = np.linspace(2e5, 5e5, 31)[:, None]
    v = np.linspace(5.0, 17.75, 31)[None, :]
    mu = MODEL.mu(p, v)
    assert 0.29 < mu.min() < 0.31 and 0.44 < mu.max() < 0.50


def test_cubic_extrapolation_meets_the_power_law():
    for v in (2.0, 10.0, 17.75):
        below, above = MODEL.mu(2e5 - 1e-3, v), MODEL.mu(2e5 + 1e-3, v)
        assert below == pytest.approx(above, abs=1e-6)
    assert MODEL.mu(0.0, 10.0) == pytest.approx(0.3)


def test_never_below_the_minimum_friction_value():
    p = np.linspace(0, 2e5, 50)
    assert np.all(MODEL.mu(p, 17.75) >= 0.3 - 1e-12)


def test_speed_is_clamped_towards_standstill():
    assert MODEL.mu(3e5, 0.0) == MODEL.mu(3e5, MODEL.speed_clamp)


def test_validity_flag():
    assert MODEL.in_validity(2e5) and MODEL.in_validity(5e5)
    assert not MODEL.in_validity(1.99e5) and not MODEL.in_validity(5.01e5)


def test_held_at_the_edge_above_the_fitted_range():
    """Departure: above pressure_max mu keeps its edge value instead of the extrapolated power law."""
    for v in (5.0, 17.75):
        assert MODEL.mu(18e5, v) == pytest.approx(MODEL.mu(5e5, v))
        assert MODEL.power_law(18e5, v)[0] < 0.2  # what extrapolation would give
