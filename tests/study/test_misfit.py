"""The misfit's minimum and its bootstrap interval, on features whose law is known."""
import numpy as np
import pytest

from icefrac_study.misfit import FINE, deviations, fit, pooled_variance

STRENGTH = np.linspace(3e5, 5e5, 4)
LMIN = np.linspace(0.2, 0.3, 4)
NAMES = ("time", "pitch", "loudness")
SCATTER = np.array([0.05, 0.08, 0.3])   # seed-to-seed scatter of each feature (log units)


def law(strength, lmin):
    """Features linear in the parameters (so that the interpolation between grid points is
    exact), as a time ∝ ft, a pitch ∝ 1/lmin and a loudness ∝ ft/lmin move near 0.4 MPa and
    0.25 m."""
    s, l = strength / 4e5 - 1.0, lmin / 0.25 - 1.0
    return np.stack([s + 0.1 * l, -l, s - l], axis=-1)


def simulated(rng, seeds=3, scatter=SCATTER):
    mean = law(*np.meshgrid(STRENGTH, LMIN, indexing="ij"))
    return mean[:, :, None, :] + rng.normal(0.0, 1.0, (4, 4, seeds, 3)) * scatter


def test_noise_free_linear_features_give_the_truth_between_grid_points():
    rng = np.random.default_rng(1)
    runs = simulated(rng, scatter=SCATTER)
    exact = law(*np.meshgrid(STRENGTH, LMIN, indexing="ij"))
    runs += exact[:, :, None, :] - runs.mean(axis=2, keepdims=True)  # means on the law
    found = fit(STRENGTH, LMIN, {"floe": runs}, {"floe": law(4.1e5, 0.265)}, NAMES)
    assert found.strength_pa == pytest.approx(4.1e5, abs=(STRENGTH[-1] - STRENGTH[0]) / (FINE - 1))
    assert found.lmin_m == pytest.approx(0.265, abs=(LMIN[-1] - LMIN[0]) / (FINE - 1))
    assert found.chi2_min < 1e-3 and found.terms == 3 and found.left_out == {"floe": []}


def test_the_68_percent_interval_holds_the_truth_about_as_often():
    rng = np.random.default_rng(2)
    inside, widths, n = np.zeros(2), [], 30
    for _ in range(n):
        truth = rng.uniform([3.4e5, 0.22], [4.6e5, 0.28])
        observed = law(*truth) + rng.normal(0.0, 1.0, 3) * SCATTER
        found = fit(STRENGTH, LMIN, {"floe": simulated(rng)}, {"floe": observed}, NAMES)
        inside += [found.strength_interval[0] <= truth[0] <= found.strength_interval[1],
                   found.lmin_interval[0] <= truth[1] <= found.lmin_interval[1]]
        widths.append(found.strength_interval[1] - found.strength_interval[0])
    # 68 % of 30: 20.4, binomial standard deviation 2.6; within 2.5 of them
    assert np.all((inside >= 14) & (inside <= 27)), inside
    # the time pins ft to about 5 % (its scatter, less what the other two add): a 68 %
    # interval some 0.04 MPa wide, not the whole grid
    assert 0.02e6 < np.median(widths) < 0.08e6


def test_a_feature_that_does_not_scatter_is_left_out_and_a_missing_point_skipped():
    rng = np.random.default_rng(3)
    runs = simulated(rng)
    runs[..., 1] = 0.5                      # the pitch never changes
    runs[0, 0] = np.nan                     # nothing ran at the first grid point
    found = fit(STRENGTH, LMIN, {"floe": runs}, {"floe": law(4e5, 0.25)}, NAMES,
                derived={"energy": np.outer(STRENGTH ** 2, np.ones(4))})
    assert found.left_out == {"floe": ["pitch"]} and found.terms == 2
    assert np.isnan(found.chi2[0, 0]) and np.isnan(found.chi2_fine[0, 0])
    best, lo, hi = found.derived["energy"]
    assert lo <= best <= hi
    assert best == pytest.approx(np.interp(found.strength_pa, STRENGTH, STRENGTH ** 2))


def test_the_pooled_scatter_and_the_deviations_are_a_seeds_own():
    rng = np.random.default_rng(4)
    runs = simulated(rng, seeds=5, scatter=np.array([0.1, 0.1, 0.1]))
    variance, dof = pooled_variance(runs)
    np.testing.assert_array_equal(dof, [16 * 4] * 3)
    assert np.all(np.abs(np.sqrt(variance) - 0.1) < 0.02)
    spread = deviations(runs).std(axis=0)
    assert np.all(np.abs(spread - 0.1) < 0.02)
    assert deviations(runs[:, :, :1]).shape == (0, 3)   # one seed: no scatter known
