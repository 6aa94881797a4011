"""A feature's mean over the parameters between the points run, with its own error.

The runs at a point give a mean of K seeds; between the points the mean is
not known, only guessed. The guess here is Gaussian-process regression with
a linear trend (universal kriging; Rasmussen and Williams 2006, *Gaussian
Processes for Machine Learning*, §2.7): the mean is m(x) = h(x)ᵀβ + g(x),
h = (1, x), β with a flat prior, g a Gaussian process of covariance
σ² α exp(−½ Σ_d ((x_d − x'_d)/ℓ_d)²), and the points' means are m plus the
seeds' scatter, of covariance σ² B (σ² the seeds' variance, B the points'
structure: 1/K on the diagonal, and correlations between points whose runs
share a packing, :mod:`.misfit`). α and ℓ are those that make the points'
means most probable (the restricted likelihood, which does not count β's
fit as evidence). What it gives beside the mean is the variance of the
mean's guess: small next to many points, large between sparse ones and
beyond them — the interpolation error an interval needs.

One process serves several targets that share x, B, α and ℓ, each with its
own σ² and β: one feature of the records of the same runs made at several
crack speeds.

Its own check: every point left out in turn and predicted from the others
(Dubrule 1983, "Cross validation of kriging in a unique neighborhood", Math.
Geol. 15, 687–699: the error e_p = (Py)_p / P_pp, of variance 1/P_pp). When
those errors are larger than the process says (their mean square in units of
their variance, c, above 1), every predicted variance is multiplied by c.
"""
import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import minimize

#: Bounds of the length scales, in units of the box the inputs are scaled to.
LENGTH_BOUNDS = (0.05, 20.0)
#: Bounds of α, the process's variance in units of the seeds' σ².
RATIO_BOUNDS = (1e-4, 1e6)
#: The coarse grid the search for the most probable α and ℓ starts from.
START_RATIOS = (1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4)
START_LENGTHS = (0.1, 0.2, 0.4, 0.8, 1.6, 3.2)


def _trend(x):
    return np.column_stack([np.ones(len(x)), x])


def _correlation(a, b, lengths):
    d = (a[:, None, :] - b[None, :, :]) / lengths
    r = np.sqrt(5.0 * np.sum(d * d, axis=-1))
    return (1.0 + r + r * r / 3.0) * np.exp(-r)


class GaussianProcess:
    """Surrogates of targets ``y`` (points, targets) at inputs ``x`` (points,
    dimensions; scaled to about a unit box), the points' means of seeds of
    variance ``variance`` (targets,) and structure ``structure`` (points,
    points): their scatter's covariance is variance × structure."""

    def __init__(self, x, y, variance, structure):
        self.x = np.asarray(x, float)
        self.y = np.asarray(y, float).reshape(len(self.x), -1)
        self.variance = np.asarray(variance, float).reshape(-1)
        self.structure = np.asarray(structure, float)
        self.h = _trend(self.x)
        self.ratio, self.lengths = self._most_probable()
        self._factor()
        self.calibration = max(1.0, self.loo_mean_square())

    def _matrix(self, ratio, lengths):
        return ratio * _correlation(self.x, self.x, lengths) + self.structure

    def _neg_log_restricted_likelihood(self, log_params):
        ratio, lengths = np.exp(log_params[0]), np.exp(log_params[1:])
        try:
            factor = cho_factor(self._matrix(ratio, lengths), lower=True)
            kinv_h = cho_solve(factor, self.h)
            a_factor = cho_factor(self.h.T @ kinv_h, lower=True)
        except np.linalg.LinAlgError:
            return 1e300
        beta = cho_solve(a_factor, self.h.T @ cho_solve(factor, self.y))
        r = self.y - self.h @ beta
        quad = np.sum(r * cho_solve(factor, r), axis=0) / self.variance
        logdet = 2.0 * np.sum(np.log(np.diag(factor[0])))
        logdet_a = 2.0 * np.sum(np.log(np.diag(a_factor[0])))
        return 0.5 * (np.sum(quad) + self.y.shape[1] * (logdet + logdet_a))

    def _most_probable(self):
        # the likelihood has several hills: start from the best of a coarse
        # grid of α and of one length scale for all dimensions
        dims = self.x.shape[1]
        bounds = [tuple(np.log(RATIO_BOUNDS))] + [tuple(np.log(LENGTH_BOUNDS))] * dims
        starts = [np.array([np.log(ratio)] + [np.log(length)] * dims)
                  for ratio in START_RATIOS for length in START_LENGTHS]
        x0 = min(starts, key=self._neg_log_restricted_likelihood)
        found = minimize(self._neg_log_restricted_likelihood, x0, method="L-BFGS-B",
                         bounds=bounds)
        best = found.x if found.fun <= self._neg_log_restricted_likelihood(x0) else x0
        return float(np.exp(best[0])), np.exp(best[1:])

    def _factor(self):
        self._k = cho_factor(self._matrix(self.ratio, self.lengths), lower=True)
        self._kinv_h = cho_solve(self._k, self.h)
        self._a = cho_factor(self.h.T @ self._kinv_h, lower=True)
        self.beta = cho_solve(self._a, self.h.T @ cho_solve(self._k, self.y))
        self._kinv_r = cho_solve(self._k, self.y - self.h @ self.beta)

    def loo_mean_square(self):
        """Mean of e_p² / var(e_p) over the points and targets, each point left
        out in turn (module docstring); about 1 when the process is right
        about its errors."""
        n = len(self.x)
        if n <= self.h.shape[1] + 1:
            return 1.0
        kinv = cho_solve(self._k, np.eye(n))
        p = kinv - self._kinv_h @ cho_solve(self._a, self._kinv_h.T)
        diag = np.diag(p)
        if np.any(diag <= 0):
            return 1.0
        errors = (p @ self.y) / diag[:, None]
        return float(np.mean(errors ** 2 * diag[:, None] / self.variance))

    def predict(self, x):
        """Mean and variance of each target's mean at inputs ``x`` (M,
        dimensions): two (M, targets) arrays."""
        x = np.atleast_2d(np.asarray(x, float))
        k_star = self.ratio * _correlation(x, self.x, self.lengths)
        h_star = _trend(x)
        mean = h_star @ self.beta + k_star @ self._kinv_r
        r = h_star - k_star @ self._kinv_h
        unit = (self.ratio - np.sum(k_star * cho_solve(self._k, k_star.T).T, axis=1)
                + np.sum(r * cho_solve(self._a, r.T).T, axis=1))
        return mean, self.calibration * np.maximum(unit, 0.0)[:, None] * self.variance
