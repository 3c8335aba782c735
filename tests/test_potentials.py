"""Artificial potentials (eqs. 13-14): value, gradient, saturation."""

import numpy as np
import pytest

from tjhic_drake.controller.potentials import PaperPotential, QuadraticPotential

K_P = np.array([650.0, 650.0, 650.0, 450.0, 450.0, 450.0, 50.0])
SIGMA = np.array([8.0, 8.0, 8.0, 15.0, 22.0, 22.0, 22.0])
rng = np.random.default_rng(1)


def eq_13_literally(y):
    """U = Σ K_pi [(2/σ_i)(log(1 + e^{σ_i y_i}) − log 2) − y_i], written as in the paper."""
    return float(np.sum(K_P * ((2.0 / SIGMA) * (np.logaddexp(0.0, SIGMA * y)
                                                - np.log(2.0)) - y)))


def eq_14_literally(y):
    """∇U = K_p (1 − e^{−σ y}) / (1 + e^{−σ y})."""
    return K_P * (1.0 - np.exp(-SIGMA * y)) / (1.0 + np.exp(-SIGMA * y))


@pytest.fixture
def dut():
    return PaperPotential(K_P, SIGMA)


def test_value_is_eq_13(dut):
    for _ in range(50):
        y = rng.normal(scale=0.3, size=7)
        assert dut.value(y) == pytest.approx(eq_13_literally(y), rel=1e-12, abs=1e-12)


def test_gradient_is_eq_14(dut):
    for _ in range(50):
        y = rng.normal(scale=0.3, size=7)
        np.testing.assert_allclose(dut.gradient(y), eq_14_literally(y), rtol=1e-12,
                                   atol=1e-12)


@pytest.mark.parametrize("potential", [PaperPotential(K_P, SIGMA),
                                       QuadraticPotential(K_P * SIGMA / 2)])
def test_gradient_matches_finite_differences(potential):
    h = 1e-6
    for _ in range(20):
        y = rng.normal(scale=0.2, size=7)
        fd = np.array([(potential.value(y + h * e) - potential.value(y - h * e)) / (2 * h)
                       for e in np.eye(7)])
        np.testing.assert_allclose(potential.gradient(y), fd, rtol=1e-6, atol=1e-6)


def test_zero_at_zero_and_positive_elsewhere(dut):
    assert dut.value(np.zeros(7)) == 0.0
    for _ in range(200):
        y = rng.normal(scale=rng.choice([1e-4, 1e-2, 1.0]), size=7)
        assert dut.value(y) > 0.0


def test_gradient_saturates_at_K_p(dut):
    """|∂U/∂ỹ_i| < K_pi always, → K_pi for large errors; no overflow far away."""
    for scale in (0.1, 1.0, 100.0):
        y = rng.normal(scale=scale, size=7)
        assert np.all(np.abs(dut.gradient(y)) < K_P + 1e-9)
    np.testing.assert_allclose(dut.gradient(np.full(7, 1e3)), K_P, rtol=1e-12)
    np.testing.assert_allclose(dut.gradient(np.full(7, -1e3)), -K_P, rtol=1e-12)
    assert np.isfinite(dut.value(np.full(7, 1e6)))


def test_small_error_stiffness_is_K_p_sigma_over_2(dut):
    h = 1e-7
    stiffness = np.array([(dut.gradient(h * e) - dut.gradient(-h * e))[i] / (2 * h)
                          for i, e in enumerate(np.eye(7))])
    np.testing.assert_allclose(stiffness, K_P * SIGMA / 2, rtol=1e-6)
