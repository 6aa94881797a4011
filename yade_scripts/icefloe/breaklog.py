"""The record of link breaks: each broken link is one crack jump.

``breaks.csv`` (docs/formats.md; its columns and reader are the acoustics',
:mod:`icefrac_acoustics.events`): one row per break, in time order, written and
flushed in the step it is found, with the jump's direction ``(tx, ty)``:
perpendicular to the link, pointing away from the notch tip (``+x`` side for
breaks behind the tip).

Detection (:class:`BreakDetector`): YADE's CPM law removes a link in the step
its strain passes εb and leaves a non-real interaction behind.  After every
step the time loop compares ``O.interactions.countReal()`` (about 15 µs on the
30 m floe) with the detector's count and calls :meth:`BreakDetector.check`,
which scans the links' ``isReal`` (about 1 ms), only when it changed; so the
record is step-exact at the cost of one cheap call per step.  The detector
looks each link's interaction up once and keeps it: YADE 2023.02's
``O.interactions[i, j]`` keeps a reference to each id it is given, so ids
made afresh at each look-up (``int(links[k, 0])``) are never freed, 60 bytes
a look-up, and a scan by look-ups grew the 80 m floe (10⁵ links) by 6 MiB
per break (``benchmarks/yade_interaction_lookup.py``).  Positions and time are taken back to the start of the step, which is what
the law saw when it broke the link (leap-frog: ``x_n = x_{n+1} − v_{n+½} Δt``).
"""
import csv

import numpy as np

from icefrac_acoustics.events import COLUMNS, DIRECTION_COLUMNS


def jump_direction(mid, normal, tip):
    """Unit crack-jump directions, perpendicular to the link directions ``normal``.

    Oriented so that ``dot(mid − tip, t) >= 0``, except for midpoints behind the
    tip (``x < tip_x``), which take the orientation with ``t_x >= 0``.
    """
    t = np.column_stack([-normal[:, 1], normal[:, 0]])
    ahead = mid[:, 0] >= tip[0]
    flip = np.where(ahead, np.einsum("ij,ij->i", mid - tip, t) < 0, t[:, 0] < 0)
    t[flip] *= -1.0
    return t


class BreakLog:
    """Writes ``breaks.csv`` row by row and flushes after every step's breaks."""

    def __init__(self, path):
        self.path = path
        self._file = open(path, "w", newline="")
        self._csv = csv.writer(self._file)
        self._csv.writerow(COLUMNS + DIRECTION_COLUMNS)
        self._file.flush()
        self.count = 0
        self.energy_j = 0.0

    def write(self, t, iteration, ids, mid, length, normal, opening, energy, tip):
        """Log the links broken in one step (arrays of equal length)."""
        tdir = jump_direction(mid, normal, tip)
        for k in range(len(ids)):
            self._csv.writerow([repr(float(t)), int(iteration), int(ids[k, 0]), int(ids[k, 1]),
                                repr(float(mid[k, 0])), repr(float(mid[k, 1])),
                                repr(float(length[k])),
                                repr(float(normal[k, 0])), repr(float(normal[k, 1])),
                                repr(float(opening[k])), repr(float(energy[k])),
                                repr(float(tdir[k, 0])), repr(float(tdir[k, 1]))])
        self._file.flush()
        self.count += len(ids)
        self.energy_j += float(np.sum(energy))

    def close(self):
        self._file.close()


class BreakDetector:
    """Finds, in the step it happens, every link YADE's CPM law has broken.

    ``links`` (M, 2) body ids of the cohesive links, ``length`` their initial
    lengths, ``energy`` what each dissipates when broken (J), ``tip`` the notch
    tip (x, y), ``t_origin`` the YADE time logged as t = 0 (s); ``on_break``, if
    given, is called with each step's broken pairs ((K, 2) body ids).  Call
    :meth:`check` after a step in which ``countReal()`` changed (it counts
    again itself, so calling it after every step is right too, only slower).
    """

    def __init__(self, O, links, length, energy, tip, log, t_origin=0.0, on_break=None):
        self.O, self.t_origin, self.on_break = O, t_origin, on_break
        self.links, self.length, self.energy = links, length, energy
        self.tip = np.asarray(tip, float)
        self.log = log
        # CPM leaves a broken link's interaction in the container, not real; with
        # no collider nothing replaces it, so these stay the links' own
        self.interactions = [O.interactions[int(i), int(j)] for i, j in links]
        self.alive = np.ones(len(links), bool)
        self.break_time = np.full(len(links), np.nan)
        self.n_real = O.interactions.countReal()
        self.scans = 0

    def check(self):
        """Log the links broken in the step just made; return how many."""
        O = self.O
        n_real = O.interactions.countReal()
        if n_real == self.n_real:
            return 0
        self.n_real = n_real
        self.scans += 1
        interactions = self.interactions
        idx = [k for k in np.flatnonzero(self.alive) if not interactions[k].isReal]
        if not idx:
            return 0         # a broken link's faces touching or parting again
        idx = np.asarray(idx)
        self.alive[idx] = False
        iteration = O.iter - 1
        dt = O.dt
        self.break_time[idx] = O.time - dt - self.t_origin
        ids = self.links[idx]
        if self.on_break is not None:
            self.on_break(ids)
            self.n_real = O.interactions.countReal()   # what on_break erased is no break
        p1 = np.array([self._start_of_step(i, dt) for i in ids[:, 0]])
        p2 = np.array([self._start_of_step(i, dt) for i in ids[:, 1]])
        d = p2 - p1
        dist = np.linalg.norm(d, axis=1)
        self.log.write(O.time - dt - self.t_origin, iteration, ids, 0.5 * (p1 + p2), self.length[idx],
                       d / dist[:, None], dist - self.length[idx], self.energy[idx], self.tip)
        return len(idx)

    def _start_of_step(self, body_id, dt):
        s = self.O.bodies[int(body_id)].state
        return (s.pos[0] - s.vel[0] * dt, s.pos[1] - s.vel[1] * dt)
