"""The misfit between observed and simulated features over the grid, its minimum and interval.

For observation o and feature f (transformed, :func:`icefrac_study.features.transform`),
y_of is the observed value and s_of(θ, k) the simulated one at grid point
θ = (ft, lmin) and seed k; m_of(θ) is the mean over the K(θ) seeds that ran.
The seeds scatter: v_of, the variance of s_of about m_of pooled over all grid
points, says how far a record of this test lies from the model's mean at
the true parameters. An observation is one more such draw, so y − m has the
variance v (1 + 1/K), and

    χ²(θ) = Σ_o Σ_f (y_of − m_of(θ))² / (v_of (1 + 1/K(θ)))

weighs every feature by its scatter. Between grid points the means m_of and
1/K are interpolated linearly in (ft, lmin) and χ² computed from them on a
fine grid; its minimum is the best fit θ̂.

The interval comes from the scatter too, by a residual bootstrap: a
replicate observation is the model's mean at θ̂ plus one seed's deviation
from its grid point's mean, drawn from all the runs (so it scatters as the
seeds do, with their correlations and their long tails: the crack speed
moves every amplitude and the centroid at once); the replicate's grid means
get K such deviations averaged (the means are K seeds' too); refitting each
replicate gives θ*, and the 16th–84th percentiles of θ* are the 68 %
interval. A Gaussian Δχ² = 1 rule would be too narrow here: the features
respond nonlinearly and the grid means themselves are noisy. When the best
fit is worse than the scatter allows (χ²_min above its F − 2 degrees of
freedom: the model does not reach the observation) the deviations are
scaled up by √(χ²_min/(F − 2)) (Birge's ratio), so that the interval widens
rather than claims what the fit cannot give.

A feature that does not scatter (v = 0) carries no weight and is left out,
and so is one that no grid point ran twice for.
"""
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.interpolate import RegularGridInterpolator

#: Points of the fine grid per parameter.
FINE = 81
#: Bootstrap replicates of the interval, and their seed (the interval is reproducible).
REPLICATES = 400
BOOTSTRAP_SEED = 20240
#: The interval's percentiles: 68 %, one standard deviation of a normal law.
PERCENTILES = (16.0, 84.0)


@dataclass
class Fit:
    """What :func:`fit` found. Arrays over the grid are (strength, lmin);
    ``chi2_fine`` is over (``strength_fine``, ``lmin_fine``); ``replicates``
    (R, 2) the bootstrap's (strength, lmin); ``derived`` {quantity: (at the
    best fit, lo, hi)}."""

    strength_pa: float
    lmin_m: float
    strength_interval: tuple
    lmin_interval: tuple
    chi2_min: float
    terms: int
    scale: float
    chi2: np.ndarray
    strength_fine: np.ndarray
    lmin_fine: np.ndarray
    chi2_fine: np.ndarray
    replicates: np.ndarray
    variance: dict
    left_out: dict
    at_edge: list
    derived: dict = field(default_factory=dict)


def seed_means(samples):
    """Mean over the seeds axis (second to last) of the runs that are there;
    NaN where none is."""
    counts = np.sum(np.isfinite(samples), axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nansum(samples, axis=-2) / counts


def pooled_variance(samples):
    """Variance about each grid point's mean pooled over the points, per feature:
    ``samples`` (points…, seeds, features) with NaN for a run that is missing.
    Returns (variance (features,), degrees of freedom (features,))."""
    values = samples.reshape(-1, samples.shape[-2], samples.shape[-1])
    squares = np.nansum((values - seed_means(values)[:, None, :]) ** 2, axis=1)
    dof = np.sum(np.maximum(np.sum(np.isfinite(values), axis=1) - 1, 0), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sum(squares, axis=0) / dof, dof


def deviations(samples):
    """Every run's deviation from its grid point's mean, (runs, features),
    scaled by √(K/(K − 1)) to a seed's own scatter (a deviation from a mean
    of K that includes it is smaller); runs at points with one seed carry none."""
    values = samples.reshape(-1, samples.shape[-2], samples.shape[-1])
    counts = np.sum(np.isfinite(values[..., 0]), axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.sqrt(counts / (counts - 1.0))
        out = ((values - seed_means(values)[:, None, :]) * scale[:, None, None]).reshape(
            -1, samples.shape[-1])
    return out[np.isfinite(out).all(axis=1)]


class _Surface:
    """χ² on the fine grid from grid-point means, by linear interpolation
    written as one matrix: fine values = weights @ grid values."""

    def __init__(self, strength_pa, lmin_m):
        self.fine = (np.linspace(strength_pa[0], strength_pa[-1], FINE),
                     np.linspace(lmin_m[0], lmin_m[-1], FINE))
        mesh = np.stack(np.meshgrid(*self.fine, indexing="ij"), axis=-1)
        points = strength_pa.size * lmin_m.size
        unit = np.eye(points).reshape(strength_pa.size, lmin_m.size, points)
        # each fine point takes at most four grid points: a sparse matrix
        self.weights = sparse.csr_matrix(
            RegularGridInterpolator((strength_pa, lmin_m), unit)(mesh).reshape(-1, points))

    def chi2(self, observed, means, inflation, variance):
        """χ² on the fine grid, (FINE, FINE); NaN where a grid point it is
        interpolated from has no runs."""
        total = 0.0
        for name, y in observed.items():
            grid = means[name].reshape(self.weights.shape[1], -1)
            missing = ~np.isfinite(grid).all(axis=1)
            at = self.weights @ np.where(missing[:, None], 0.0, grid)
            spread = self.weights @ np.where(missing, 0.0, inflation[name].ravel())
            with np.errstate(invalid="ignore", divide="ignore"):
                term = np.sum((y - at) ** 2 / variance[name], axis=1) / spread
            uses_missing = np.asarray(self.weights[:, missing].sum(axis=1)).ravel() > 0
            total = total + np.where(uses_missing, np.nan, term)
        return np.reshape(total, (FINE, FINE))

    def at(self, index, grid_values):
        """Grid values (points…, features) interpolated at a fine-grid index."""
        row = self.weights[np.ravel_multi_index(index, (FINE, FINE))].toarray().ravel()
        values = grid_values.reshape(self.weights.shape[1], -1)
        return row @ np.where(row[:, None] > 0, values, 0.0)   # points it does not use may be NaN


def fit(strength_pa, lmin_m, simulated, observed, names, derived=None):
    """The best (strength, lmin) and its interval.

    ``strength_pa`` (S,), ``lmin_m`` (L,): the grid; ``simulated`` {observation:
    (S, L, seeds, features) transformed features, NaN where a run is
    missing}; ``observed`` {observation: (features,)}; ``names`` the
    features' names; ``derived`` {quantity: (S, L) grid-point values} of
    quantities that follow from the parameters (the micro-fracture energy,
    the mean spacing), given at the best fit and over the replicates.
    """
    strength_pa, lmin_m = np.asarray(strength_pa, float), np.asarray(lmin_m, float)
    surface = _Surface(strength_pa, lmin_m)
    means, counts, inflation, variance, pools, observed_used, left_out = ({} for _ in range(7))
    for name, samples in simulated.items():
        var, dof = pooled_variance(samples)
        use = np.isfinite(var) & (var > 0) & (dof > 0)
        left_out[name] = [n for n, ok in zip(names, use) if not ok]
        counts[name] = np.sum(np.isfinite(samples[..., 0]), axis=-1)
        means[name] = seed_means(samples)[..., use]
        inflation[name] = np.where(counts[name] > 0, 1.0 + 1.0 / np.maximum(counts[name], 1),
                                   np.nan)
        variance[name] = var[use]
        pools[name] = deviations(samples[..., use])
        observed_used[name] = np.asarray(observed[name], float)[use]
    terms = sum(v.size for v in variance.values())
    chi2_fine = surface.chi2(observed_used, means, inflation, variance)
    if not np.isfinite(chi2_fine).any():
        raise ValueError("no grid point has runs for every observation: nothing to fit")
    best = np.unravel_index(np.nanargmin(chi2_fine), chi2_fine.shape)
    chi2_min = float(chi2_fine[best])
    scale = max(1.0, chi2_min / (terms - 2)) if terms > 2 else 1.0
    replicates = _bootstrap(surface, best, means, counts, inflation, variance, pools,
                            np.sqrt(scale))
    lo = np.minimum(np.percentile(replicates, PERCENTILES[0], axis=0),
                    [surface.fine[0][best[0]], surface.fine[1][best[1]]])
    hi = np.maximum(np.percentile(replicates, PERCENTILES[1], axis=0),
                    [surface.fine[0][best[0]], surface.fine[1][best[1]]])
    at_edge = [name for name, k, axis in (("strength", 0, strength_pa), ("lmin", 1, lmin_m))
               if lo[k] <= axis[0] or hi[k] >= axis[-1]]
    chi2 = np.full((strength_pa.size, lmin_m.size), 0.0)
    for name, y in observed_used.items():
        chi2 = chi2 + np.sum((y - means[name]) ** 2 / variance[name], axis=-1) / inflation[name]
    result = Fit(strength_pa=float(surface.fine[0][best[0]]),
                 lmin_m=float(surface.fine[1][best[1]]),
                 strength_interval=(float(lo[0]), float(hi[0])),
                 lmin_interval=(float(lo[1]), float(hi[1])), chi2_min=chi2_min, terms=terms,
                 scale=scale, chi2=chi2, strength_fine=surface.fine[0],
                 lmin_fine=surface.fine[1], chi2_fine=chi2_fine, replicates=replicates,
                 variance=variance, left_out=left_out, at_edge=at_edge)
    for quantity, values in (derived or {}).items():
        on_fine = np.reshape(surface.weights @ np.asarray(values, float).ravel(), (FINE, FINE))
        at = on_fine[_indices(surface, replicates)]
        result.derived[quantity] = (float(on_fine[best]),
                                    float(min(np.nanpercentile(at, PERCENTILES[0]),
                                              on_fine[best])),
                                    float(max(np.nanpercentile(at, PERCENTILES[1]),
                                              on_fine[best])))
    return result


def _bootstrap(surface, best, means, counts, inflation, variance, pools, stretch):
    """(REPLICATES, 2) best fits of replicate observations (module docstring)."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    truth = {name: surface.at(best, grid) for name, grid in means.items()}
    for name, pool in pools.items():
        if not len(pool):
            raise ValueError(f"{name}: no grid point ran two seeds, the scatter is unknown")
    found = np.empty((REPLICATES, 2))
    for r in range(REPLICATES):
        observed, replicate_means = {}, {}
        for name, pool in pools.items():
            k = counts[name]
            draws = pool[rng.integers(len(pool), size=k.shape + (k.max(),))]
            taken = np.arange(k.max()) < k[..., None]   # a point's own number of seeds
            noise = np.sum(draws * taken[..., None], axis=-2) / np.maximum(k, 1)[..., None]
            replicate_means[name] = means[name] + stretch * noise
            observed[name] = truth[name] + stretch * pool[rng.integers(len(pool))]
        chi2 = surface.chi2(observed, replicate_means, inflation, variance)
        index = np.unravel_index(np.nanargmin(chi2), chi2.shape)
        found[r] = surface.fine[0][index[0]], surface.fine[1][index[1]]
    return found


def _indices(surface, points):
    """Fine-grid indices of (strength, lmin) points that lie on it."""
    return (np.searchsorted(surface.fine[0], points[:, 0]),
            np.searchsorted(surface.fine[1], points[:, 1]))
