"""Haskell's roughened ramp and the moving crack (eqs. 8–11)."""
import numpy as np
import pytest

from icefrac_acoustics import CrackSource, Medium, haskell_ramp, haskell_rate_spectrum
from icefrac_acoustics.source import crack_delay, moving_crack_factor


@pytest.mark.parametrize("eps, n", [(0.5, 3), (0.9, 1), (0.0, 2)])
def test_fft_of_the_sampled_ramp_matches_eq_11(eps, n):
    T = 1.2 / 430.0
    dt = T / 4000
    t = np.arange(-0.2 * T, 3 * T, dt)
    ramp = haskell_ramp(t, T, eps, n)
    rate = np.diff(ramp) / dt  # the exact mean of G' over each step
    mid = t[:-1] + 0.5 * dt
    omega = 2 * np.pi * np.linspace(0.0, 12 * n / T, 241)  # well past the roughening peak
    # X(ω) = ∫ G'(t) e^{iωt} dt; a step's mean value sits at its midpoint to O(dt²).
    sampled = np.exp(1j * omega[:, None] * mid[None, :]) @ rate * dt
    formula = haskell_rate_spectrum(omega, T, eps, n)
    assert np.max(np.abs(sampled - formula)) / np.max(np.abs(formula)) < 1e-3
    assert formula[0] == pytest.approx(1.0)  # the ramp rises by one


def test_ramp_is_zero_before_and_one_after():
    T = 2e-3
    g = haskell_ramp(np.array([-1e-3, 0.0, T, 2 * T]), T, 0.5, 3)
    assert np.allclose(g, [0.0, 0.0, 1.0, 1.0])


def test_rate_spectrum_is_finite_at_the_roughening_frequency():
    T, n, eps = 3e-3, 3, 0.5
    omega = 2 * n * np.pi / T * np.array([1 - 1e-9, 1.0, 1 + 1e-9])
    values = haskell_rate_spectrum(omega, T, eps, n)
    assert np.all(np.isfinite(values))
    assert np.ptp(np.abs(values)) < 1e-6


def test_moving_crack_factor_is_the_papers_difference_and_a_derivative_when_short():
    omega = 2 * np.pi * np.array([10.0, 500.0, 5000.0])
    tau = 2.5e-3
    assert np.allclose(moving_crack_factor(omega, tau), (1 - np.exp(1j * omega * tau)) / tau)
    assert np.allclose(moving_crack_factor(omega, 0.0), -1j * omega)


def test_crack_running_toward_the_receiver_has_the_shorter_delay():
    toward = crack_delay(1.2, 1.0, 430.0, 1440.0)
    away = crack_delay(1.2, -1.0, 430.0, 1440.0)
    assert 0 < toward < 1.2 / 430.0 < away


@pytest.mark.parametrize("kwargs, field", [
    ({"crack_speed_m_s": 0.0}, "crack_speed_m_s"),
    ({"roughening_amplitude": 1.5}, "roughening_amplitude"),
    ({"roughening_frequency": 0}, "roughening_frequency"),
    ({"roughening_frequency": 2.5}, "roughening_frequency")])
def test_bad_source_parameters_are_named(kwargs, field):
    with pytest.raises(ValueError, match=field):
        CrackSource(**kwargs)


def test_default_medium_and_source_are_the_papers():
    assert CrackSource().crack_speed_m_s == 430.0
    assert Medium.default().ice.thickness_m == 1.75


def test_phasor_powers_equal_the_exponentials_they_replace():
    """synthesis computes e^{iωt} on its uniform, damped frequency grid by
    running products; they must give the moving-crack factor of the plain
    exponentials, and its limit −iω at τ = 0."""
    from icefrac_acoustics.source import uniform_phasor
    n, step, damping = 2049, 2 * np.pi * 10000 / 2048, 17.0
    omega = step * np.arange(n) + 1j * damping
    phasor = uniform_phasor(n, step, damping)
    t = np.array([[-0.02], [0.0], [0.0073]])
    tau = np.array([[2e-3], [0.0], [4e-3]])
    assert np.max(np.abs(phasor(t) - np.exp(1j * omega * t))) < 1e-12
    exact = moving_crack_factor(omega, tau, t)
    assert np.max(np.abs(moving_crack_factor(omega, tau, t, phasor) - exact)) \
        < 1e-11 * np.max(np.abs(exact))
    assert np.allclose(exact[1], -1j * omega)
    with pytest.raises(ValueError, match="last axis of length 1"):
        phasor(np.zeros(3))


def test_rate_spectrum_from_the_phasor_equals_the_direct_one():
    """On the synthesis's damped uniform grid the Haskell spectrum takes its
    exponential from the phasor; it must be the directly computed one."""
    from icefrac_acoustics.source import uniform_phasor
    n, step, damping = 2049, 2 * np.pi * 10000 / 2048, 17.0
    omega = step * np.arange(n) + 1j * damping
    rise = np.array([[0.75], [1.2], [1.5]]) / 430.0
    direct = haskell_rate_spectrum(omega, rise, 0.5, 3)
    fast = haskell_rate_spectrum(omega, rise, 0.5, 3, uniform_phasor(n, step, damping))
    assert np.max(np.abs(fast - direct)) < 1e-11 * np.max(np.abs(direct))
