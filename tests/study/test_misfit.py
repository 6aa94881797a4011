"""The posterior's best fit and intervals, on features whose law is known."""
import numpy as np
import pytest
from scipy.stats import t as student_t

from icefrac_study.misfit import (FINE_SPEEDS_PER_STEP, UnsupportedFit, fine_speeds, fit,
                                  pooled_covariance, shared_packing_correlation,
                                  shrink_correlations)
from icefrac_study.simulate import SPEEDS_M_S, make_grid

GRID = make_grid(np.linspace(3e5, 5e5, 4), np.linspace(0.2, 0.3, 4))
POINTS = np.array(GRID.points)
SPEEDS = np.array([150.0, 430.0, 1200.0])
NAMES = ("time", "pitch", "loudness", "energy_time")
SCATTER = np.array([0.08, 0.05, 0.15, 0.2])     # seed-to-seed scatter (log units)
CORRELATION = np.array([[1.0, 0.3, 0.5, 0.2], [0.3, 1.0, 0.6, 0.0],
                        [0.5, 0.6, 1.0, 0.1], [0.2, 0.0, 0.1, 1.0]])


def law(strength, lmin, speed):
    """Features of a known law, curved enough that interpolating between grid points
    errs by about the seeds' scatter: a time that goes with ft, a pitch with the crack
    speed over lmin, a loudness with ft v^2.5 / lmin, an energy time with the size effect."""
    s, m, v = np.broadcast_arrays(np.log(strength / 4e5), np.log(lmin / 0.25),
                                  np.log(np.atleast_1d(speed) / 430.0))
    return np.stack([0.9 * s + 0.3 * m + 0.5 * s ** 2, v - 0.8 * m + 2.0 * s * m,
                     2.5 * v + s - 1.1 * m + 3.0 * m ** 2, 0.6 * s + 1.5 * m + 6.0 * m ** 2],
                    axis=-1)


def draws(rng, n):
    return rng.multivariate_normal(np.zeros(4), CORRELATION * np.outer(SCATTER, SCATTER), n)


def simulated(rng, seeds=3, shared=0.8, speeds=SPEEDS):
    """Runs at every grid point: runs at the same lmin and seed share a part ``shared``
    of their scatter's variance (their packing), as the floe's do."""
    common = {(lmin, k): draws(rng, 1)[0] for lmin in GRID.lmin_m for k in range(seeds)}
    out = np.empty((len(POINTS), seeds, len(speeds), 4))
    for p, (strength, lmin) in enumerate(POINTS):
        for k in range(seeds):
            deviation = np.sqrt(shared) * common[(lmin, k)] + np.sqrt(1 - shared) * draws(rng, 1)[0]
            out[p, k] = law(strength, lmin, speeds) + deviation
    return out


def test_noise_free_linear_features_give_the_truth_between_grid_points():
    def linear(strength, lmin):
        s, m = strength / 4e5 - 1.0, lmin / 0.25 - 1.0
        return np.stack([s + 0.1 * m, -m, s - m], axis=-1)
    rng = np.random.default_rng(1)
    runs = linear(POINTS[:, 0], POINTS[:, 1])[:, None, None, :] \
        + rng.normal(0.0, 0.05, (len(POINTS), 3, 1, 3))
    runs -= runs.mean(axis=1, keepdims=True) - linear(POINTS[:, 0], POINTS[:, 1])[:, None, None]
    found = fit(POINTS, [GRID], {"floe": runs}, {"floe": linear(4.1e5, 0.265)},
                NAMES[:3])
    assert found.strength_pa == pytest.approx(4.1e5, rel=0.01)
    assert found.lmin_m == pytest.approx(0.265, rel=0.01)
    assert found.interval95["strength"][0] < 4.1e5 < found.interval95["strength"][1]
    assert found.chi2_min < 0.1 and found.terms == 3 and found.crack_speed == {"floe": None}


def test_a_scatter_measured_from_few_runs_gives_intervals_of_heavier_tails():
    """The seeds' covariance is measured from ν degrees of freedom, not known: along each
    parameter of a linear law the posterior is then a t of ν - 1, whose 95 % interval is
    wider against its 68 % one than a Gaussian's (1.96)."""
    grid = make_grid(np.linspace(3e5, 5e5, 3), np.linspace(0.2, 0.3, 3))
    points = np.array(grid.points)

    def linear(strength, lmin):
        s, m = np.log(strength / 4e5), np.log(lmin / 0.25)
        return np.stack([s + 0.2 * m, 0.3 * s - m, s - m, 0.5 * s + 0.5 * m], axis=-1)
    scatter = np.array([0.02, 0.015, 0.03, 0.02])
    exact = linear(points[:, 0], points[:, 1])[:, None, None]
    runs = exact + np.random.default_rng(7).normal(0.0, 1.0, (len(points), 2, 1, 4)) * scatter
    runs -= runs.mean(axis=1, keepdims=True) - exact        # 2 seeds: ν = 9 points × 1
    observed = linear(4.1e5, 0.255) + 1.5 * scatter * np.array([1.0, -1.0, 0.5, 0.3])
    found = fit(points, [grid], {"floe": runs}, {"floe": observed}, NAMES)
    heavier = student_t.ppf(0.975, 8) / student_t.ppf(0.84, 8)        # 2.19
    for name in ("strength", "lmin"):
        (lo, hi), (lo95, hi95) = found.interval68[name], found.interval95[name]
        assert grid.axes[name][0] < lo95 and hi95 < grid.axes[name][-1]   # not cut by the grid
        assert (hi95 - lo95) / (hi - lo) == pytest.approx(heavier, rel=0.03), name


def test_intervals_hold_the_truth_as_often_as_they_claim():
    """30 truths off the grid points, each its own record at its own crack speed: the
    68 % intervals should hold about 20 of them, the 95 % about 28.5."""
    rng = np.random.default_rng(2)
    n = 30
    inside68, inside95, widths = np.zeros(3), np.zeros(3), []
    for _ in range(n):
        truth = rng.uniform([3.1e5, 0.205], [4.9e5, 0.295])
        speed = np.exp(rng.uniform(np.log(170.0), np.log(1050.0)))
        observed = law(*truth, speed)[0] + draws(rng, 1)[0]
        found = fit(POINTS, [GRID], {"floe": simulated(rng)}, {"floe": observed}, NAMES, SPEEDS)
        for k, (interval, value) in enumerate(
                ((found.interval68["strength"], truth[0]), (found.interval68["lmin"], truth[1]),
                 (found.crack_speed["floe"][1:3], speed))):
            inside68[k] += interval[0] <= value <= interval[1]
        for k, (interval, value) in enumerate(
                ((found.interval95["strength"], truth[0]), (found.interval95["lmin"], truth[1]),
                 (found.crack_speed["floe"][3:5], speed))):
            inside95[k] += interval[0] <= value <= interval[1]
        widths.append(np.diff(found.interval68["lmin"])[0])
    # binomial: 68 % of 30 is 20.4 ± 2.6, 95 % of 30 is 28.5 ± 1.2
    assert np.all((inside68 >= 15) & (inside68 <= 26)), inside68
    assert np.all(inside95 >= 25), inside95
    # not by claiming the whole grid: lmin's 68 % interval is narrower than half of it
    assert np.median(widths) < 0.05


def test_the_seeds_scatter_its_correlations_and_the_shared_packing_are_measured():
    rng = np.random.default_rng(4)
    runs = simulated(rng, seeds=6, shared=0.6, speeds=SPEEDS[:1])
    cov, dof, dev, present = pooled_covariance(runs)
    assert dof == 16 * 5
    np.testing.assert_allclose(np.sqrt(np.diag(cov[0])), SCATTER, rtol=0.2)
    shrunk = shrink_correlations(cov[0], dev[:, :, 0], present)
    corr = shrunk / np.outer(np.sqrt(np.diag(shrunk)), np.sqrt(np.diag(shrunk)))
    assert corr[0, 2] == pytest.approx(0.5, abs=0.25) and corr[1, 2] == pytest.approx(0.6, abs=0.25)
    rho = shared_packing_correlation(dev, present, POINTS[:, 1])
    np.testing.assert_allclose(rho, 0.6, atol=0.2)
    # independent runs: nothing shared, no correlation kept where there is none
    independent = simulated(rng, seeds=6, shared=0.0, speeds=SPEEDS[:1])
    cov, _, dev, present = pooled_covariance(independent)
    assert np.all(shared_packing_correlation(dev, present, POINTS[:, 1]) < 0.2)


def test_a_missing_point_far_from_the_fit_is_done_without_one_next_to_it_is_refused():
    rng = np.random.default_rng(3)
    runs = simulated(rng)
    truth = (3.3e5, 0.21)
    observed = law(*truth, 430.0)[0]
    far = runs.copy()
    far[len(POINTS) - 1] = np.nan                     # the corner (0.5 MPa, 0.3 m)
    found = fit(POINTS, [GRID], {"floe": far}, {"floe": observed}, NAMES, SPEEDS,
                derived={"energy": POINTS[:, 0] ** 2}, missing=[tuple(POINTS[-1])])
    assert np.isneginf(found.log_posterior[-1, -1]) and np.isfinite(found.log_posterior[0, 0])
    best, lo, hi, lo95, hi95 = found.derived["energy"]
    assert lo95 <= lo <= best <= hi <= hi95
    assert best == pytest.approx(found.strength_pa ** 2, rel=0.02)
    near = runs.copy()
    near[0] = np.nan                                   # the corner the truth sits by
    with pytest.raises(UnsupportedFit, match=r"grid points \(strength 300000 Pa, lmin 0.2 m\)"):
        fit(POINTS, [GRID], {"floe": near}, {"floe": observed}, NAMES, SPEEDS,
            missing=[tuple(POINTS[0])])


def test_the_fit_is_evaluated_at_every_speed_heard_and_between_them():
    """The speeds heard are rounded to four digits, not geometric: the fine
    speeds must pass through each (a geometric fine grid missed them by up to
    half a percent of a step, and blended two speeds' scatters)."""
    heard = np.log(SPEEDS_M_S)
    fine = fine_speeds(heard)
    assert fine.size == FINE_SPEEDS_PER_STEP * (heard.size - 1) + 1
    assert np.array_equal(fine[::FINE_SPEEDS_PER_STEP], heard)
    assert np.all(np.diff(fine) > 0)
    assert np.array_equal(fine_speeds(heard[:1]), heard[:1])
