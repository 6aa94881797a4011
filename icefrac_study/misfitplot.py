"""``figures/misfit.png``: the posterior, the points run, the best fit and its intervals."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

ROUND_MARKERS = "osD^v<>p"


def misfit_figure(path, fitted, simulations, grids, truth=None):
    """−2 log of the posterior against its peak on the fine grid (where runs
    support it), its 68 % and 95 % regions, the points run in each round
    (crossed where a run is missing), the best fit with its 68 % and 95 %
    intervals, and the truth when known. Returns the path."""
    strength_mpa = fitted.axes["strength"] / 1e6
    lmin = fitted.axes["lmin"]
    fig, ax = plt.subplots(figsize=(6.4, 5.0), constrained_layout=True)
    excess = -2.0 * (fitted.log_posterior - np.max(fitted.log_posterior))
    if strength_mpa.size > 1 and lmin.size > 1:
        shown = np.where(np.isfinite(excess), np.minimum(excess, 30.0), np.nan)
        mesh = ax.pcolormesh(lmin, strength_mpa, shown, shading="auto", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="−2 log(posterior / its peak) (–)")
        levels = _levels(fitted.log_posterior)
        if levels:
            ax.contour(lmin, strength_mpa, np.where(np.isfinite(excess), excess, 1e3),
                       levels=levels, colors=["white", "0.8"][:len(levels)],
                       linestyles=["-", "--"][:len(levels)], linewidths=1)
    missing = set(map(tuple, simulations.missing()))
    for r, grid in enumerate(grids):
        s, l = np.meshgrid(grid.strength_pa, grid.lmin_m, indexing="ij")
        ax.plot(l.ravel(), s.ravel() / 1e6, ROUND_MARKERS[r % len(ROUND_MARKERS)],
                markerfacecolor="none", markeredgecolor="black", markersize=4 + 2 * r,
                label=f"points of round {r}")
    if missing:
        ms, ml = zip(*missing)
        ax.plot(ml, np.array(ms) / 1e6, "x", color="red", markersize=8, label="no complete run")
    best_s, best_l = fitted.best["strength"] / 1e6, fitted.best["lmin"]
    for interval, style, label in (("interval95", ":", "95 %"), ("interval68", "-", "68 %")):
        (slo, shi), (llo, lhi) = getattr(fitted, interval)["strength"], \
            getattr(fitted, interval)["lmin"]
        ax.errorbar([best_l], [best_s], xerr=[[best_l - llo], [lhi - best_l]],
                    yerr=[[best_s - slo / 1e6], [shi / 1e6 - best_s]], fmt="none",
                    ecolor="white" if label == "68 %" else "0.85", capsize=4,
                    linestyle=style, label=f"{label} interval")
    ax.plot([best_l], [best_s], "s", color="white", markeredgecolor="black", label="best fit")
    if truth:
        ax.plot([truth["lmin_m"]], [truth["strength_pa"] / 1e6], "*", color="orange",
                markersize=14, markeredgecolor="black", label="truth")
    ax.set_xlabel("minimum particle distance lmin (m)")
    ax.set_ylabel("link strength ft (MPa)")
    ax.set_title(f"posterior over {fitted.terms} feature terms; χ²_min = {fitted.chi2_min:.1f}")
    ax.legend(loc="best", fontsize=7, framealpha=0.8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _levels(log_posterior):
    """The −2 log(p/p_max) levels that bound the 68 % and 95 % regions."""
    finite = np.sort(log_posterior[np.isfinite(log_posterior)])[::-1]
    if finite.size < 3:
        return []
    mass = np.exp(finite - finite[0])
    cumulative = np.cumsum(mass) / mass.sum()
    levels = [-2.0 * (finite[min(np.searchsorted(cumulative, q), finite.size - 1)] - finite[0])
              for q in (0.68, 0.95)]
    return sorted(set(level for level in levels if level > 0))
