"""``figures/misfit.png``: the misfit surface over the grid, the best fit and its interval."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
from matplotlib.colors import LogNorm  # noqa: E402
import numpy as np  # noqa: E402


def misfit_figure(path, fitted, simulations, truth=None):
    """χ² − χ²_min + 1 on the fine grid (log colours), the grid points run
    (crossed where no run completed), the bootstrap's replicate fits, the best
    fit with its 68 % intervals, and the truth when known. Returns the path."""
    strength_mpa = fitted.strength_fine / 1e6
    excess = fitted.chi2_fine - fitted.chi2_min + 1.0
    fig, ax = plt.subplots(figsize=(6.4, 5.0), constrained_layout=True)
    finite = np.isfinite(excess)
    mesh = ax.pcolormesh(fitted.lmin_fine, strength_mpa, np.where(finite, excess, np.nan),
                         shading="auto", cmap="viridis_r",
                         norm=LogNorm(vmin=1.0, vmax=max(np.nanmax(excess), 10.0)))
    fig.colorbar(mesh, ax=ax, label="χ² − χ²_min + 1 (–)")
    # the replicates sit on the fine grid: jitter them by a fraction of its step to show how many
    rng = np.random.default_rng(0)
    steps = np.array([fitted.lmin_fine[1] - fitted.lmin_fine[0],
                      strength_mpa[1] - strength_mpa[0]])
    jitter = rng.uniform(-0.4, 0.4, (len(fitted.replicates), 2)) * steps
    ax.plot(fitted.replicates[:, 1] + jitter[:, 0], fitted.replicates[:, 0] / 1e6 + jitter[:, 1],
            ".", color="white", markersize=2, alpha=0.5, label="bootstrap replicates")
    grid = simulations.grid
    s, l = np.meshgrid(grid.strength_pa / 1e6, grid.lmin_m, indexing="ij")
    ran = np.isfinite(fitted.chi2)
    ax.plot(l[ran], s[ran], "o", color="black", markersize=3, label="grid points")
    if (~ran).any():
        ax.plot(l[~ran], s[~ran], "x", color="red", label="no complete run")
    lo_s, hi_s = (v / 1e6 for v in fitted.strength_interval)
    lo_l, hi_l = fitted.lmin_interval
    best_s = fitted.strength_pa / 1e6
    ax.errorbar([fitted.lmin_m], [best_s],
                xerr=[[fitted.lmin_m - lo_l], [hi_l - fitted.lmin_m]],
                yerr=[[best_s - lo_s], [hi_s - best_s]], fmt="s", color="white",
                markeredgecolor="black", capsize=4, label="best fit, 68 % interval")
    if truth:
        ax.plot([truth["lmin_m"]], [truth["strength_pa"] / 1e6], "*", color="orange",
                markersize=14, markeredgecolor="black", label="truth")
    ax.set_xlabel("minimum particle distance lmin (m)")
    ax.set_ylabel("link strength ft (MPa)")
    ax.set_title(f"misfit over {fitted.terms} feature terms; χ²_min = {fitted.chi2_min:.1f}")
    ax.legend(loc="best", fontsize=8, framealpha=0.8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
