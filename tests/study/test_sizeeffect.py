import numpy as np
import pytest

from icefrac_study.sizeeffect import fit_size_effect, nominal_strength, size_effect_law


def test_fit_recovers_known_parameters_from_noisy_points():
    rng = np.random.default_rng(7)
    sizes = np.repeat([3.0, 12.0, 30.0, 80.0], 3)
    exact = size_effect_law(sizes, 0.8, 9.0, 0.4e6)
    noisy = exact * (1 + 0.01 * rng.standard_normal(sizes.size))
    fit = fit_size_effect(sizes, noisy, 0.4e6)
    assert fit.b == pytest.approx(0.8, rel=0.03)
    assert fit.d0_m == pytest.approx(9.0, rel=0.1)
    assert fit.rms_relative_error < 0.02
    assert fit(30.0) == pytest.approx(size_effect_law(30.0, fit.b, fit.d0_m, 0.4e6))


def test_fit_is_exact_on_exact_points():
    sizes = np.array([3.0, 12.0, 30.0, 80.0])
    fit = fit_size_effect(sizes, size_effect_law(sizes, 1.3, 25.0, 0.4e6), 0.4e6)
    assert (fit.b, fit.d0_m) == (pytest.approx(1.3, rel=1e-6), pytest.approx(25.0, rel=1e-6))


def test_strengths_rising_with_size_cannot_be_fitted():
    with pytest.raises(ValueError, match="do not decrease"):
        fit_size_effect([3.0, 30.0], [1e5, 2e5], 0.4e6)


def test_nominal_strength_is_force_over_ligament_section():
    assert nominal_strength(1.75e6, 30.0, 1.75) == pytest.approx(1.75e6 / (1.75 * 30.0))
