"""What the observed features say of the parameters: their posterior, its best point and intervals.

For observation o, y_o holds its features (transformed,
:func:`icefrac_study.features.transform`) and s_o(θ, k, v) a simulated
record's, run at parameters θ = (ft, lmin) with seed k and heard at crack
speed v. A record of the ice at θ, of a crack at speed v, is

    y_o = μ_o(θ, v) + ε,    ε ~ N(0, Σ_o(v)),

μ the mean over seeds and Σ their scatter's covariance (pooled over the points
run, its correlations shrunk towards none: Schäfer and Strimmer 2005, Stat.
Appl. Genet. Mol. Biol. 4, 32). Σ is not known but measured, from the ν
degrees of freedom of the runs' deviations: the likelihood that counts its
uncertainty (Sellentin and Heavens 2016, MNRAS 456, L132: the Gaussian's
covariance integrated out given its estimate from ν + 1 runs, under
Jeffreys' prior) is

    p(y | θ, v) ∝ |C|^(−1/2) (1 + χ²/ν)^(−(ν+1)/2),    χ² = rᵀC⁻¹r,

a Gaussian where χ² ≪ ν and heavier-tailed beyond, the more so the fewer
runs measured Σ. Between the points μ is guessed by a Gaussian process per
feature (:mod:`.surrogate`), whose variance s²(θ, v) is the
guess's error; it is taken as correlated between features as the seeds are, so
the likelihood's covariance is C = Σ + S R S (S = diag s, R Σ's correlations).
Runs at the same lmin and seed share their packing and their links' relative
strengths (a floe of strength λ·ft breaks the same links λ times later), so
their scatter is shared too: the points' means are correlated by ρ, measured
from the runs, and the Gaussian process is told so.

The crack speed of a record is not known (the floe does not tell it, nor does
one hydrophone): each observation's v is a parameter of its own, log-uniform
over the speeds its records were made at (:data:`.simulate.SPEEDS_M_S`),
μ, s² and Σ interpolated between them, and integrated out. The prior of θ is
uniform over the region the runs support: the cells of every grid run whose
corners have all their runs. The posterior

    p(θ | y) ∝ Π_o ∫ p(y_o | θ, v) dlog v

is evaluated on a fine grid; its mode is the best fit, the 16th–84th and
2.5th–97.5th percentiles of each parameter's marginal are the 68 % and 95 %
intervals. When the best fit is worse than the scatter allows (χ²_min = min
Σ rᵀC⁻¹r above the 95th percentile of χ² with its degrees of freedom: the
model does not reach the observation), every C is scaled by χ²_min/dof
(Birge's ratio), so that the interval widens rather than claims what the fit
cannot give.
"""
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.special import logsumexp
from scipy.stats import chi2 as chi2_distribution

from .simulate import key_value
from .surrogate import GaussianProcess

#: Points of the fine grid per parameter, at least and at most, and per
#: spacing of the finest grid run.
FINE, MAX_FINE, FINE_PER_STEP = 81, 241, 8
#: Fine crack speeds per interval between two speeds the records were made at.
FINE_SPEEDS_PER_STEP = 4
#: The least scatter a feature is taken to have (log units): no feature of a
#: record is known better than to 1 %.
MIN_SCATTER = 0.01
#: The intervals' percentiles: 68 % and 95 %.
PERCENTILES_68 = (16.0, 84.0)
PERCENTILES_95 = (2.5, 97.5)
#: χ²_min above this quantile of its distribution widens the intervals (Birge).
MISFIT_QUANTILE = 0.95
PARAMETERS = ("strength", "lmin")


class UnsupportedFit(ValueError):
    """The posterior reaches grid points whose runs are missing."""


@dataclass
class Fit:
    """What :func:`fit` found. ``best`` {parameter: value}, ``interval68``
    and ``interval95`` {parameter: (lo, hi)}; ``axes`` the fine grid
    {parameter: values} and ``log_posterior`` on it (strength, lmin), −inf
    where no run supports it; ``crack_speed`` {observation: (best, lo, hi,
    lo95, hi95)} in m/s (None when one speed was heard); ``pulls``
    {observation: {feature: {observed, model, scatter, surrogate, pull}}} at
    the best fit; ``derived`` {quantity: (best, lo, hi, lo95, hi95)}."""

    best: dict
    interval68: dict
    interval95: dict
    varied: list
    chi2_min: float
    terms: int
    dof: int
    scale: float
    axes: dict
    log_posterior: np.ndarray
    crack_speed: dict
    pulls: dict
    left_out: dict
    variance: dict
    shared_packing_correlation: dict
    surrogate_calibration: dict
    derived: dict = field(default_factory=dict)

    @property
    def strength_pa(self):
        return self.best["strength"]

    @property
    def lmin_m(self):
        return self.best["lmin"]

    @property
    def strength_interval(self):
        return self.interval68["strength"]

    @property
    def lmin_interval(self):
        return self.interval68["lmin"]


def seed_means(samples):
    """Mean over the seeds axis (1) of the runs that are there; NaN where none is."""
    counts = np.sum(np.isfinite(samples), axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nansum(samples, axis=1) / counts


def fine_speeds(log_speeds):
    """The log crack speeds a fit is evaluated at: :data:`FINE_SPEEDS_PER_STEP`
    per step between the speeds heard, and each of those itself (the k-th at
    ``k * FINE_SPEEDS_PER_STEP``), so that at a speed heard the fit's scatter
    is its runs' own, not a blend of two neighbours' (the speeds heard are
    rounded, not exactly geometric). The speed's marginal counts every fine
    speed alike, which is a uniform prior in log speed for speeds heard
    equally spaced in log, as :data:`.simulate.SPEEDS_M_S` are."""
    log_speeds = np.asarray(log_speeds, float)
    if log_speeds.size < 2:
        return log_speeds
    steps = [np.linspace(a, b, FINE_SPEEDS_PER_STEP, endpoint=False)
             for a, b in zip(log_speeds[:-1], log_speeds[1:])]
    return np.concatenate(steps + [log_speeds[-1:]])


def pooled_covariance(samples):
    """The seeds' covariance about each point's mean, pooled over the points:
    ``samples`` (points, seeds, …, features), NaN for a missing run. Returns
    (covariance (…, features, features), degrees of freedom)."""
    present = np.isfinite(samples).all(axis=tuple(range(2, samples.ndim)))
    dev = np.where(present[(...,) + (None,) * (samples.ndim - 2)],
                   samples - seed_means(samples)[:, None], 0.0)
    dof = int(np.sum(np.maximum(present.sum(axis=1) - 1, 0)))
    cov = np.einsum("pk...i,pk...j->...ij", dev, dev) / max(dof, 1)
    return cov, dof, dev, present


def shrink_correlations(cov, dev, present):
    """``cov`` with its correlations shrunk towards zero by the amount the
    deviations ``dev`` (points, seeds, features) support (Schäfer and
    Strimmer 2005, target D)."""
    sd = np.sqrt(np.diag(cov))
    w = dev[present] / np.where(sd > 0, sd, 1.0)
    n = len(w)
    if n < 3:
        return np.diag(np.diag(cov))
    products = w[:, :, None] * w[:, None, :]
    r = products.mean(axis=0) * n / (n - 1)
    var_r = products.var(axis=0) * n ** 2 / (n - 1) ** 3
    off = ~np.eye(len(sd), dtype=bool)
    denominator = np.sum(r[off] ** 2)
    shrink = 1.0 if denominator == 0 else float(np.clip(np.sum(var_r[off]) / denominator, 0, 1))
    corr = np.where(off, (1.0 - shrink) * r, 1.0)
    return corr * np.outer(sd, sd)


def _correlations(w, present, covariance):
    """Per speed, the correlations between features of the standardised deviations
    ``w`` (points, seeds, speeds, features), shrunk towards none; none at all for a
    ``"diagonal"`` covariance."""
    features = w.shape[-1]
    if covariance == "diagonal":
        return np.broadcast_to(np.eye(features), (w.shape[2], features, features)).copy()
    out = []
    for s in range(w.shape[2]):
        ws = w[:, :, s]
        cov = np.einsum("pki,pkj->ij", ws * present[..., None], ws * present[..., None]) \
            / max(int(present.sum()) - len(present), 1)
        shrunk = shrink_correlations(cov, ws, present)
        sd = np.sqrt(np.diag(shrunk))
        flat = sd == 0    # a feature that never scatters correlates with none
        sd[flat] = 1.0
        corr = shrunk / np.outer(sd, sd)
        corr[flat, :] = corr[:, flat] = 0.0
        corr[flat, flat] = 1.0
        out.append(corr)
    return np.array(out)


def shared_packing_correlation(dev, present, lmin):
    """Per feature, the correlation of two runs' deviations from their points'
    means when they share lmin and seed (and so their packing) at different
    strengths: ``dev`` (points, seeds, …, features), ``lmin`` (points,).
    Clipped to [0, 0.95]."""
    numerator = denominator = 0.0
    for value in np.unique(lmin):
        group = np.flatnonzero(lmin == value)
        if group.size < 2:
            continue
        d = dev[group] * present[group][(...,) + (None,) * (dev.ndim - 2)]
        total = d.sum(axis=0)
        squares = (d * d).sum(axis=0)
        numerator = numerator + np.sum(total * total - squares, axis=tuple(range(dev.ndim - 2)))
        denominator = denominator + (group.size - 1) * np.sum(
            squares, axis=tuple(range(dev.ndim - 2)))
    if np.isscalar(denominator):
        return np.zeros(dev.shape[-1])
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.clip(np.nan_to_num(numerator / denominator), 0.0, 0.95)


def _structure(present, lmin, rho):
    """Covariance of the points' seed means in units of one seed's variance:
    shared seeds over K_p K_q, times ρ between points of the same lmin."""
    counts = present.sum(axis=1).astype(float)
    shared = present.astype(float) @ present.T.astype(float)
    same = (lmin[:, None] == lmin[None, :]).astype(float)
    factor = np.where(np.eye(len(lmin), dtype=bool), 1.0, rho * same)
    return factor * shared / np.outer(counts, counts)


def fine_axes(points, grids, varied):
    """The fine grid: per parameter, evenly spaced over all points run, finer
    than the finest grid's spacing (FINE_PER_STEP per step)."""
    axes = {}
    for k, name in enumerate(PARAMETERS):
        values = np.unique(points[:, k])
        if name not in varied:
            axes[name] = values[:1]
            continue
        steps = [g.step(name) for g in grids if g.step(name) > 0]
        width = values[-1] - values[0]
        n = int(np.clip(np.ceil(width / (min(steps) / FINE_PER_STEP)) + 1, FINE, MAX_FINE))
        axes[name] = np.linspace(values[0], values[-1], n)
    return axes


def support(axes, grids, complete_points):
    """(supported, inside): on the fine grid, the points inside a cell of some
    grid whose corners all have their runs, and those inside some grid's box."""
    mesh = np.meshgrid(axes["strength"], axes["lmin"], indexing="ij")
    supported = np.zeros(mesh[0].shape, bool)
    inside = np.zeros(mesh[0].shape, bool)
    tol = 1e-9
    for grid in grids:
        values = grid.axes
        box = np.ones(mesh[0].shape, bool)
        for k, name in enumerate(PARAMETERS):
            v = values[name]
            box &= (mesh[k] >= v[0] * (1 - tol)) & (mesh[k] <= v[-1] * (1 + tol))
        inside |= box
        cells = [range(max(values[name].size - 1, 1)) for name in PARAMETERS]
        for i in cells[0]:
            for j in cells[1]:
                s = values["strength"][i:i + 2] if values["strength"].size > 1 else \
                    values["strength"]
                lm = values["lmin"][j:j + 2] if values["lmin"].size > 1 else values["lmin"]
                if not all((key_value(a), key_value(b)) in complete_points
                           for a in s for b in lm):
                    continue
                supported |= ((mesh[0] >= s[0] * (1 - tol)) & (mesh[0] <= s[-1] * (1 + tol))
                              & (mesh[1] >= lm[0] * (1 - tol)) & (mesh[1] <= lm[-1] * (1 + tol)))
    return supported, inside


def _scaled(points, axes, varied):
    """Inputs of the Gaussian processes: log parameters over their range."""
    columns = []
    for k, name in enumerate(PARAMETERS):
        if name in varied:
            lo, hi = np.log(axes[name][0]), np.log(axes[name][-1])
            columns.append((np.log(points[:, k]) - lo) / (hi - lo))
    return np.column_stack(columns)


def _quantiles(values, weights, percentiles):
    """Percentiles of a distribution of masses ``weights`` at ``values``
    (increasing), each mass spread evenly over its cell."""
    cdf = np.concatenate([[0.0], np.cumsum(weights)])
    cdf /= cdf[-1]
    edges = np.concatenate([[values[0]], 0.5 * (values[1:] + values[:-1]), [values[-1]]]) \
        if values.size > 1 else np.array([values[0], values[0]])
    return [float(np.interp(p / 100.0, cdf, edges)) for p in percentiles]


def _batched_quadratic(r, sigma, corr, s2):
    """rᵀC⁻¹r and log det C for C = Σ + S R S, batched: ``r`` (n, F), ``sigma``
    (n, F, F), ``corr`` (n, F, F), ``s2`` (n, F)."""
    s = np.sqrt(s2)
    c = sigma + corr * s[:, :, None] * s[:, None, :]
    lower = np.linalg.cholesky(c)
    z = np.empty_like(r)
    for i in range(r.shape[1]):   # forward substitution, vectorised over the batch
        z[:, i] = (r[:, i] - np.einsum("nj,nj->n", lower[:, i, :i], z[:, :i])) / lower[:, i, i]
    quad = np.sum(z * z, axis=1)
    logdet = 2.0 * np.sum(np.log(np.diagonal(lower, axis1=1, axis2=2)), axis=1)
    return quad, logdet


def fit(points, grids, simulated, observed, names, speeds_m_s=(430.0,), derived=None,
        covariance="full", missing=()):
    """The posterior of (strength, lmin) and what follows from it.

    ``points`` (P, 2): the (strength, lmin) of every point run; ``grids``: the
    :class:`~icefrac_study.simulate.Grid` of each round (their cells are the
    support); ``simulated`` {observation: (P, seeds, speeds, features)}
    transformed features, NaN where a run is missing; ``observed``
    {observation: (features,)}; ``names`` the features' names;
    ``speeds_m_s`` the crack speeds of the speeds axis; ``derived``
    {quantity: (P,) values at the points} given at the best fit and with
    intervals; ``covariance`` "full" or "diagonal" (the seeds' correlations
    between features kept or not); ``missing`` the points whose runs are
    missing, named when the posterior needs them (:class:`UnsupportedFit`).
    """
    points = np.asarray(points, float)
    varied = [name for k, name in enumerate(PARAMETERS) if np.unique(points[:, k]).size > 1]
    if not varied:
        raise ValueError("every point run has the same strength and lmin: nothing to fit")
    axes = fine_axes(points, grids, varied)
    complete = np.ones(len(points), bool)
    for samples in simulated.values():
        complete &= np.isfinite(samples).all(axis=(2, 3)).any(axis=1)
    supported, inside = support(axes, grids, {(key_value(a), key_value(b))
                                              for a, b in points[complete]})
    if not supported.any():
        raise UnsupportedFit("no grid cell has all its runs: nothing to fit"
                             + _naming(missing))
    mesh = np.stack(np.meshgrid(axes["strength"], axes["lmin"], indexing="ij"), -1)
    fine_points = mesh[supported]
    x_fine = _scaled(fine_points, axes, varied)
    log_speeds = np.log(np.asarray(speeds_m_s, float))
    fine_log_speeds = fine_speeds(log_speeds)

    terms_of = {name: _observation_terms(points, np.asarray(samples, float),
                                         np.asarray(observed[name], float), names, axes,
                                         varied, x_fine, log_speeds, fine_log_speeds,
                                         covariance, name)
                for name, samples in simulated.items()}
    terms = sum(int(t.used.sum()) for t in terms_of.values())
    speed_parameters = len(simulated) if log_speeds.size > 1 else 0
    dof = terms - len(varied) - speed_parameters
    chi2_fine = sum(t.quad.min(axis=1) for t in terms_of.values())
    chi2_min = float(chi2_fine.min())
    scale = (max(1.0, chi2_min / dof)
             if dof > 0 and chi2_min > chi2_distribution.ppf(MISFIT_QUANTILE, dof) else 1.0)
    loglike = {name: -0.5 * ((t.scatter_dof + 1) * np.log1p(t.quad / (scale * t.scatter_dof))
                             + t.logdet + t.used.sum() * np.log(scale))
               for name, t in terms_of.items()}
    marginal = {name: logsumexp(ll, axis=1) - np.log(ll.shape[1]) for name, ll in loglike.items()}
    log_post_points = sum(marginal.values())
    log_posterior = np.full(supported.shape, -np.inf)
    log_posterior[supported] = log_post_points
    weights = np.exp(log_posterior - log_post_points.max())
    best_index = np.unravel_index(np.argmax(log_posterior), log_posterior.shape)
    best = {"strength": float(axes["strength"][best_index[0]]),
            "lmin": float(axes["lmin"][best_index[1]])}
    interval68, interval95 = {}, {}
    for k, name in enumerate(PARAMETERS):
        if name not in varied:
            interval68[name] = interval95[name] = (best[name], best[name])
            continue
        mass = weights.sum(axis=1 - k)
        lo, hi = _quantiles(axes[name], mass, PERCENTILES_68)
        lo95, hi95 = _quantiles(axes[name], mass, PERCENTILES_95)
        interval68[name] = (min(lo, best[name]), max(hi, best[name]))
        interval95[name] = (min(lo95, best[name]), max(hi95, best[name]))
    steps = np.array([max([g.step(name) for g in grids] + [0.0]) for name in PARAMETERS])
    _check_support(weights, supported, inside, mesh, missing, steps)

    best_flat = int(np.flatnonzero(supported.ravel() == 1).tolist().index(
        np.ravel_multi_index(best_index, supported.shape)))
    speeds, pulls = {}, {}
    for name in simulated:
        others = log_post_points - marginal[name]
        joint = loglike[name] + others[:, None]
        at_speed = np.exp(logsumexp(joint, axis=0) - logsumexp(joint))
        j_best = int(np.argmax(loglike[name][best_flat]))
        if log_speeds.size > 1:
            v = np.exp(fine_log_speeds)
            lo, hi = _quantiles(fine_log_speeds, at_speed, PERCENTILES_68)
            lo95, hi95 = _quantiles(fine_log_speeds, at_speed, PERCENTILES_95)
            speeds[name] = (float(v[j_best]), *(float(np.exp(q)) for q in (lo, hi, lo95, hi95)))
        else:
            speeds[name] = None
        t = terms_of[name]
        y, mu, s2, sd = t.observed, t.mean, t.surrogate_variance, t.scatter
        used = [n for n, ok in zip(names, t.used) if ok]
        pulls[name] = {
            feature: {"observed": float(y[f]), "model": float(mu[best_flat, j_best, f]),
                      "scatter": float(sd[j_best, f]),
                      "surrogate": float(np.sqrt(s2[best_flat, j_best, f])),
                      "pull": float((y[f] - mu[best_flat, j_best, f])
                                    / np.sqrt(sd[j_best, f] ** 2 + s2[best_flat, j_best, f]))}
            for f, feature in enumerate(used)}
    result = Fit(best=best, interval68=interval68, interval95=interval95, varied=varied,
                 chi2_min=chi2_min, terms=terms, dof=dof, scale=scale, axes=axes,
                 log_posterior=log_posterior, crack_speed=speeds, pulls=pulls,
                 left_out={name: t.left_out for name, t in terms_of.items()},
                 variance={name: t.variance for name, t in terms_of.items()},
                 shared_packing_correlation={name: t.rho for name, t in terms_of.items()},
                 surrogate_calibration={name: t.calibration for name, t in terms_of.items()})
    for quantity, values in (derived or {}).items():
        result.derived[quantity] = _derived(points, values, varied, axes, mesh, weights,
                                            best_index)
    return result


@dataclass
class _Terms:
    """One observation's part of the misfit (:func:`_observation_terms`).

    Attributes
    ----------
    quad, logdet : ndarray
        (fine points, fine speeds): rᵀC⁻¹r and log det C of its residual.
    used : ndarray
        (features,) bool: the features whose seeds' scatter is known.
    left_out : list of str
        The names of the others.
    scatter_dof : ndarray
        (features,) the seeds' degrees of freedom.
    variance : ndarray
        (fine speeds, used features): the seeds' pooled variance.
    rho : ndarray
        The runs' shared-packing correlation, per feature.
    calibration : list
        Each feature's surrogate's calibration.
    observed : ndarray
        (used features,) the observation's features.
    mean, surrogate_variance : ndarray
        (fine points, fine speeds, used features): the surrogate's prediction.
    """

    quad: np.ndarray
    logdet: np.ndarray
    used: np.ndarray
    left_out: list
    scatter_dof: np.ndarray
    variance: np.ndarray
    rho: np.ndarray
    calibration: list
    observed: np.ndarray
    mean: np.ndarray
    surrogate_variance: np.ndarray

    @property
    def scatter(self):
        """(fine speeds, used features): the seeds' pooled standard deviation."""
        return np.sqrt(self.variance)


def _observation_terms(points, samples, observed, names, axes, varied, x_fine,
                       log_speeds, fine_log_speeds, covariance, name):
    """The misfit's terms of one observation: the seeds' pooled scatter and
    correlations, a Gaussian-process surrogate of each feature's seed mean
    over the points (interpolated in log speed), and at every fine point and
    speed the quadratic form and log-determinant of the residual."""
    cov, dof, dev, present = pooled_covariance(samples)      # cov (S, F, F)
    pooled = np.diagonal(cov, axis1=-2, axis2=-1)
    use = np.isfinite(pooled).all(axis=0) & (dof > 0)
    if not use.any():
        raise ValueError(f"{name}: no point ran two seeds, the scatter is unknown")
    dev = dev[..., use]
    usable = present.any(axis=1)
    x = _scaled(points[usable], axes, varied)
    pooled = pooled[:, use] + MIN_SCATTER ** 2                # (S, F')
    corr = _correlations(dev[usable] / np.sqrt(pooled), present[usable], covariance)
    rho = shared_packing_correlation(dev, present, points[:, 1])
    means = seed_means(samples[usable])[..., use]             # (P', S, F')
    n = x_fine.shape[0]
    mu = np.empty((n, log_speeds.size, use.sum()))
    s2 = np.empty_like(mu)
    calibration = []
    for f in range(use.sum()):
        gp = GaussianProcess(x, means[:, :, f], pooled[:, f],
                             _structure(present[usable], points[usable, 1], rho[f]))
        mu[:, :, f], s2[:, :, f] = gp.predict(x_fine)
        calibration.append(gp.calibration)
    if log_speeds.size > 1:
        mu = PchipInterpolator(log_speeds, mu, axis=1)(fine_log_speeds)
        s2 = _linear(log_speeds, s2, fine_log_speeds, axis=1)
        corr = _linear(log_speeds, corr, fine_log_speeds, axis=0)
        pooled = _linear(log_speeds, pooled, fine_log_speeds, axis=0)
    y = observed[use]
    quad = np.empty((n, fine_log_speeds.size))
    logdet = np.empty_like(quad)
    for j in range(fine_log_speeds.size):
        sd = np.sqrt(pooled[j])
        c = np.broadcast_to(corr[j], (n,) + corr[j].shape)
        quad[:, j], logdet[:, j] = _batched_quadratic(
            y - mu[:, j], c * np.outer(sd, sd), c, s2[:, j])
    return _Terms(quad=quad, logdet=logdet, used=use,
                  left_out=[f for f, ok in zip(names, use) if not ok], scatter_dof=dof,
                  variance=pooled, rho=rho, calibration=calibration, observed=y, mean=mu,
                  surrogate_variance=s2)


def _linear(x, values, x_new, axis):
    """Linear interpolation of ``values`` along ``axis`` from ``x`` to ``x_new``."""
    values = np.moveaxis(values, axis, 0)
    index = np.clip(np.searchsorted(x, x_new, side="right") - 1, 0, x.size - 2)
    t = ((x_new - x[index]) / (x[index + 1] - x[index])).reshape((-1,) + (1,) * (values.ndim - 1))
    out = (1 - t) * values[index] + t * values[index + 1]
    return np.moveaxis(out, 0, axis)


def _derived(points, values, varied, axes, mesh, weights, best_index):
    """(best, lo, hi, lo95, hi95) of a quantity known at the points: a quadratic
    in the log parameters fitted to them, weighed by the posterior."""
    values = np.asarray(values, float)
    ok = np.isfinite(values)
    logs = [np.log(points[ok, k]) for k, n in enumerate(PARAMETERS) if n in varied]
    fine_logs = [np.log(mesh[..., k]) for k, n in enumerate(PARAMETERS) if n in varied]

    def basis(columns):
        terms = [np.ones_like(columns[0])] + list(columns)
        terms += [a * b for i, a in enumerate(columns) for b in columns[i:]]
        return np.stack(terms, -1)

    design = basis(logs)
    terms = design.shape[1] if ok.sum() > design.shape[1] else 1 + len(logs)
    coef = np.linalg.lstsq(design[:, :terms], np.log(values[ok]), rcond=None)[0]
    on_fine = np.exp(basis(fine_logs)[..., :terms] @ coef)
    w = weights.ravel()
    order = np.argsort(on_fine.ravel())
    q = _quantiles(on_fine.ravel()[order], w[order], PERCENTILES_68 + PERCENTILES_95)
    at_best = float(on_fine[best_index])
    return (at_best, min(q[0], at_best), max(q[1], at_best), min(q[2], at_best),
            max(q[3], at_best))


def _check_support(weights, supported, inside, mesh, missing, steps):
    """Refuse when the 95 % region touches a hole that missing runs left inside
    a grid, naming the missing points within a grid step of it."""
    holes = inside & ~supported
    if not holes.any():
        return
    order = np.argsort(weights.ravel())[::-1]
    cumulative = np.cumsum(weights.ravel()[order]) / weights.sum()
    region = np.zeros(weights.size, bool)
    region[order[:np.searchsorted(cumulative, 0.95) + 1]] = True
    region = region.reshape(weights.shape)
    grown = region.copy()
    grown[1:] |= region[:-1]
    grown[:-1] |= region[1:]
    grown[:, 1:] |= region[:, :-1]
    grown[:, :-1] |= region[:, 1:]
    touched = mesh[grown & holes]
    if touched.size:
        near = [p for p in missing
                if np.any(np.all(np.abs(touched - np.asarray(p)) <= steps * (1 + 1e-9), axis=1))]
        raise UnsupportedFit("the posterior's 95 % region reaches grid cells whose runs are "
                             "missing" + _naming(near or list(missing)))


def _naming(points):
    if not points:
        return ""
    listed = ", ".join(f"(strength {s:.6g} Pa, lmin {m:.6g} m)" for s, m in points)
    return f": the grid points {listed} have no complete run; run again with --resume"
