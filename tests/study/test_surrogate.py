"""The Gaussian-process surrogate: its variance is the size of its errors between the points."""
import numpy as np

from icefrac_study.surrogate import GaussianProcess

GRID = np.linspace(0.0, 1.0, 4)
X = np.array([(a, b) for a in GRID for b in GRID])


def curved(x):
    return np.sin(3.0 * x[:, 0]) + 0.5 * x[:, 1] ** 2 + 0.8 * x[:, 0] * x[:, 1]


def standardised_errors(function, scatter, stated, trials=20, seed=1):
    """Errors of the mean's guess at random points between the grid's, over its
    predicted standard deviation; the means of 3 seeds of ``scatter``, the process
    told their scatter is ``stated``."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(trials):
        y = function(X) + rng.normal(0.0, scatter / np.sqrt(3.0), len(X))
        gp = GaussianProcess(X, y[:, None], [stated ** 2], np.eye(len(X)) / 3.0)
        x = rng.uniform(0.0, 1.0, (30, 2))
        mean, variance = gp.predict(x)
        out.append((mean[:, 0] - function(x)) / np.sqrt(variance[:, 0]))
    return np.concatenate(out)


def test_the_predicted_variance_is_the_size_of_the_errors():
    """Not smaller (an interval would claim too much), and larger by less than a factor
    of two in standard deviation where the seeds' scatter is small against the
    curvature between grid points (the Matérn process expects rougher functions)."""
    for scatter in (0.01, 0.1):
        z = standardised_errors(curved, scatter, scatter)
        assert 0.5 < np.sqrt(np.mean(z ** 2)) < 1.2, scatter
        assert 0.6 < np.mean(np.abs(z) < 1.0) < 0.98, scatter


def test_an_understated_scatter_is_caught_by_leaving_points_out():
    """Told a tenth of the seeds' real scatter, the process's own check (each point
    predicted from the others) finds errors larger than it expects and raises its
    variances; told the truth, it leaves them."""
    rng = np.random.default_rng(2)
    y = curved(X) + rng.normal(0.0, 0.1 / np.sqrt(3.0), len(X))
    assert GaussianProcess(X, y[:, None], [0.1 ** 2], np.eye(len(X)) / 3.0).calibration < 1.3
    assert GaussianProcess(X, y[:, None], [0.01 ** 2], np.eye(len(X)) / 3.0).calibration > 1.5


def test_several_targets_share_the_length_scales_and_keep_their_own_scale():
    rng = np.random.default_rng(3)
    targets = np.stack([curved(X), 3.0 * curved(X)], axis=1) \
        + rng.normal(0.0, 0.02, (len(X), 2)) * [1.0, 3.0]
    gp = GaussianProcess(X, targets, [0.02 ** 2, 0.06 ** 2], np.eye(len(X)))
    x = np.random.default_rng(4).uniform(0.0, 1.0, (40, 2))
    mean, variance = gp.predict(x)
    np.testing.assert_allclose(variance[:, 1], 9.0 * variance[:, 0], rtol=1e-9)
    for k, factor in enumerate((1.0, 3.0)):
        assert np.all(np.abs(mean[:, k] - factor * curved(x)) < 4.0 * np.sqrt(variance[:, k]))
