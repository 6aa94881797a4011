"""Energy terms of the balance (pure numpy): link dissipation and the jack's work."""
import numpy as np
import pytest

from icefloe import energy


def test_damage_dissipation_limits():
    """Nothing before the peak, the whole triangle at the breaking strain, and in
    between the area under the curve less what the secant gives back."""
    ft, E, d, A, l = 0.4e6, 5e9, 1.5, 2.0, 1.1
    ep = ft / E
    eb = d * ep
    assert energy.damage_dissipation([0.5 * ep], [ep], [eb], [ft], [A], [l]) == 0.0
    assert energy.damage_dissipation([eb], [ep], [eb], [ft], [A], [l]) == pytest.approx(
        0.5 * ft * eb * A * l)
    k = 0.5 * (ep + eb)
    sigma = ft * (eb - k) / (eb - ep)
    under = 0.5 * ft * ep + 0.5 * (ft + sigma) * (k - ep)
    assert energy.damage_dissipation([k], [ep], [eb], [ft], [A], [l]) == pytest.approx(
        (under - 0.5 * sigma * k) * A * l)


def test_jack_work_of_a_spring_against_a_wall():
    """A spring pushing a fixed wall: the stroke's work is what the spring holds."""
    k, h = 2.0e9, 1e-4
    w = energy.JackWork([k], h)
    c0 = c = 1e-6                         # already pushing: the spring holds ½ k c0²
    for delta in (1e-6, 2e-6, 3e-6):      # no motion: compression grows by each shift
        w.shift([k * c], [delta])
        c += delta
    assert w.hydraulic == pytest.approx(0.5 * k * (c * c - c0 * c0))
    assert w.on_floe([c]) == pytest.approx(-0.5 * k * c0 * c0)
    w.block([5.0, -5.0], [1e-3, 2e-3])
    assert w.normalising == pytest.approx(-5e-3)


def test_balance_record():
    rec = energy.balance(100.0, 40.0, 5.0, {"broken": 30.0, "damaged": 4.0, "crushed": 1.0}, 19.0)
    assert rec["dissipated_by_links_j"] == 35.0 and rec["dissipated_broken_j"] == 30.0
    assert rec["sum_of_terms_j"] == 99.0
    assert rec["relative_imbalance"] == pytest.approx(0.01)
