"""The rounds of a refined identification: where the next grid goes, when one is wanted,
and when the answer settled."""
from types import SimpleNamespace

import numpy as np
import pytest

from icefrac_study.refine import at_edge, next_grid, reasons, settled_round
from icefrac_study.simulate import make_grid

FIRST = make_grid(np.linspace(3e5, 6e5, 4), np.linspace(0.55, 0.85, 4))


def answer(strength, lmin, half68=(5e4, 0.05), half95=(6e4, 0.06)):
    """A fit's best point and intervals, as :mod:`icefrac_study.refine` reads them."""
    best = {"strength": strength, "lmin": lmin}
    return SimpleNamespace(best=best, varied=["strength", "lmin"],
                           interval68={k: (v - h, v + h) for (k, v), h in
                                       zip(best.items(), half68)},
                           interval95={k: (v - h, v + h) for (k, v), h in
                                       zip(best.items(), half95)})


def test_the_next_grid_is_finer_spans_the_interval_and_meets_the_points_run():
    fitted = answer(4.4e5, 0.70)
    grid = next_grid([FIRST], fitted)
    assert grid.step("strength") == pytest.approx(5e4) and grid.step("lmin") == pytest.approx(0.05)
    # the 95 % interval spanned, by at least as many points as the first grid had
    np.testing.assert_allclose(grid.strength_pa, [3.5e5, 4e5, 4.5e5, 5e5])
    np.testing.assert_allclose(grid.lmin_m, [0.6, 0.65, 0.7, 0.75, 0.8])
    # on the first grid's lattice: every other value is one run before
    assert set(grid.strength_pa) & set(FIRST.strength_pa) and set(grid.lmin_m) & set(FIRST.lmin_m)
    assert not reasons(FIRST, fitted)


def test_a_wide_interval_gets_more_points_not_a_grid_that_cuts_it():
    fitted = answer(4.5e5, 0.70, half95=(1.2e5, 0.12))
    grid = next_grid([FIRST], fitted)
    # at most 2N - 1: the first grid's span at the finer step, centred
    assert grid.strength_pa.size == 7 and grid.lmin_m.size == 7
    np.testing.assert_allclose(grid.strength_pa, np.linspace(3e5, 6e5, 7))


def test_a_best_fit_on_the_edge_moves_the_grid_beyond_it_inside_the_models_range():
    fitted = answer(6e5, 0.85)
    assert at_edge(FIRST, fitted) == ["strength", "lmin"]
    assert reasons(FIRST, fitted) == {"strength": "best fit on the grid's edge",
                                      "lmin": "best fit on the grid's edge"}
    grid = next_grid([FIRST], fitted)
    assert grid.strength_pa[-1] > 6e5
    # the crack band refuses lmin >= 0.9 m: the grid stops at the last step short of it,
    # its N values made up below
    np.testing.assert_allclose(grid.lmin_m, [0.7, 0.75, 0.8, 0.85])
    np.testing.assert_allclose(grid.strength_pa, np.linspace(5e5, 8e5, 7))


def test_an_interval_narrower_than_the_spacing_or_at_the_edge_wants_a_round():
    assert reasons(FIRST, answer(4.4e5, 0.70, half68=(5e4, 0.04))) == {
        "lmin": "68 % interval narrower than the grid's spacing"}
    assert reasons(FIRST, answer(4.4e5, 0.60, half95=(6e4, 0.06))) == {
        "lmin": "95 % interval reaches the grid's edge"}


def test_the_answer_settled_in_the_first_round_whose_best_fit_stays_inside():
    fits = [answer(5.5e5, 0.60), answer(4.5e5, 0.69), answer(4.45e5, 0.705), answer(4.4e5, 0.70)]
    assert settled_round(fits) == 1
    assert settled_round(fits[:1]) == 0


def test_a_later_grid_goes_where_the_interval_reaches_past_every_point_run():
    # round 1 ran a finer grid at the upper end; the fit over both rounds' points
    # then reaches down to the first grid's lower edge, past which nothing was run
    later = make_grid(np.linspace(4e5, 5.5e5, 4), np.linspace(0.7, 0.85, 4))
    fitted = answer(4.5e5, 0.62, half95=(3e4, 0.07))
    fitted.interval95["lmin"] = (0.55, 0.80)
    grid = next_grid([FIRST, later], fitted)
    # 2N - 1 values at half the last step, holding the best fit and reaching
    # beyond the lowest lmin run, not centred where the points were run already
    assert grid.lmin_m[0] < 0.55 <= 0.62 <= grid.lmin_m[-1]
    np.testing.assert_allclose(grid.lmin_m, np.linspace(0.5, 0.65, 7))
    # the strength's interval, inside both grids, is spanned at half the last step
    np.testing.assert_allclose(grid.strength_pa, [4e5, 4.25e5, 4.5e5, 4.75e5, 5e5])
