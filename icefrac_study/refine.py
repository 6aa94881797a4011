"""Rounds of an identification: finer grids around the best fit (``identify --refine N``).

After each round, the next grid is laid around the best fit, on the first
grid's lattice (its first value plus whole steps) so that points already run
are met again and reused:

- its step is half the last one's;
- it spans the 95 % interval, and N/2 steps beyond an edge of the points run
  so far (every round's: the fit is made over them all) that the interval
  reaches, inside what the floe model allows
  (:func:`.simulate.allowed_range`);
- it has at least as many values per parameter as the first grid (N) and at
  most 2N − 1: a wider span gets 2N − 1 values that hold the best fit and
  reach as far as they can towards the unexplored side, beyond the edge of
  the points run (centred on the best fit when the interval reaches past
  both edges, or neither).

A round is wanted when the best fit or its 95 % interval touches the grid's
edge (the truth may lie beyond), or when the 68 % interval is narrower than
the grid's spacing (the surrogate then guesses across more than the
interval). ``--refine N`` runs N rounds after the first, and up to N more
while the last grid still wants one. The answer *settled* in the first round
from which every round's best fit lies inside the final 68 % interval.
"""
import numpy as np

from .simulate import allowed_range, key_value, make_grid

def at_edge(grid, fitted):
    """The parameters whose best fit lies on the edge of ``grid`` (or beyond)."""
    out = []
    for name in fitted.varied:
        values = grid.axes[name]
        tolerance = 0.02 * grid.step(name)
        if not values[0] + tolerance < fitted.best[name] < values[-1] - tolerance:
            out.append(name)
    return out


def reasons(grid, fitted):
    """Why another round is wanted: {parameter: reason}, empty when none."""
    out = {}
    for name in fitted.varied:
        values, step = grid.axes[name], grid.step(name)
        lo, hi = fitted.interval68[name]
        lo95, hi95 = fitted.interval95[name]
        tolerance = 0.02 * step
        if name in at_edge(grid, fitted):
            out[name] = "best fit on the grid's edge"
        elif lo95 <= values[0] + tolerance or hi95 >= values[-1] - tolerance:
            out[name] = "95 % interval reaches the grid's edge"
        elif hi - lo < step:
            out[name] = "68 % interval narrower than the grid's spacing"
    return out


def next_grid(grids, fitted):
    """The grid of the round after ``grids`` (every round's so far, the first's first)."""
    first, last = grids[0], grids[-1]
    axes = {}
    for name, values in last.axes.items():
        if name not in fitted.varied:
            axes[name] = values
            continue
        n, origin = first.axes[name].size, first.axes[name][0]
        step = last.step(name) / 2.0
        lowest, highest, _ = allowed_range(name)
        lo, hi = fitted.interval95[name]
        # an interval cut by the edge of every point run goes on beyond it: look there
        tolerance = 0.02 * last.step(name)
        below = lo <= min(g.axes[name][0] for g in grids) + tolerance
        above = hi >= max(g.axes[name][-1] for g in grids) - tolerance
        lo = max(lo - below * (n // 2) * step, lowest)
        hi = min(hi + above * (n // 2) * step, highest)
        start = int(np.floor((lo - origin) / step + 1e-9))
        stop = int(np.ceil((hi - origin) / step - 1e-9))
        if stop - start + 1 < n:
            start -= (n - (stop - start + 1)) // 2
            stop = start + n - 1
        elif stop - start + 1 > 2 * n - 1:
            # 2N - 1 values holding the best fit, as far towards the unexplored side as
            # they reach; centred on the best fit when both sides are
            best = round((fitted.best[name] - origin) / step)
            if below and not above:
                start = max(start, best - (2 * n - 2))
            elif above and not below:
                start = min(stop, best + (2 * n - 2)) - (2 * n - 2)
            else:
                start = best - (n - 1)
            stop = start + 2 * n - 2
        # inside the model's range; made up to N values on the other side
        indices = [i for i in range(start, stop + 1) if lowest < origin + i * step < highest]
        while len(indices) < n and origin + (indices[0] - 1) * step > lowest:
            indices.insert(0, indices[0] - 1)
        while len(indices) < n and origin + (indices[-1] + 1) * step < highest:
            indices.append(indices[-1] + 1)
        axes[name] = np.array([key_value(origin + i * step) for i in indices])
    return make_grid(axes["strength"], axes["lmin"])


def settled_round(fits):
    """The first round from which every round's best fit lies inside the last
    round's 68 % interval (rounds counted from 0)."""
    final = fits[-1]
    settled = len(fits) - 1
    for r in range(len(fits) - 1, -1, -1):
        if all(final.interval68[n][0] <= fits[r].best[n] <= final.interval68[n][1]
               for n in final.varied):
            settled = r
        else:
            break
    return settled
