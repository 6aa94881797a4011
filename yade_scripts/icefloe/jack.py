"""The flat jack in the notch and its closed-loop COD servo (the paper's Fig. 6).

The field tests pressed a hydraulic flat jack into the notch near its mouth and
drove it in closed loop so that the crack opening displacement (COD) measured
at ``a0/5`` from the mouth followed a linear ramp.  Here:

- the jack is a set of stiff, compression-only springs across the notch, each
  joining a particle of the upper face to one of the lower face, from the mouth
  to ``jack_length``: the jack's oil column.  It pushes the faces apart and
  cannot pull them together;
- the servo, like a servo-valve, updates every few steps, at a hydraulic
  loop's rate, the stroke (the springs' free length) the jack aims at, and
  the stroke moves there in equal parts before every step
  (:meth:`JackDriver.ramp`), as an oil column does: moved in one jump per
  update it rang the lattice.  The jack force is what the springs then
  carry.  The springs' small components along the notch (they join
  particles not exactly facing each other) are cancelled at each update, so
  the jack pushes normal to the faces: pure mode I;
- the COD is the difference of the median ``y`` of the gauge particles of the
  upper and lower faces (the ``gauge_particles`` nearest to ``x = a0/5``) minus
  its initial value, and the servo low-pass filters it, so the vibration of
  single particles does not drive the loop.

Why a stiff jack and not a force set each step: a crack in this brittle
lattice releases the floe's stored energy faster than any loop a few
milliseconds slow can take the force off; under a force-driven jack the crack
ran dynamically, branched and turned off the symmetry line.  A stiff jack
unloads in the step the faces move, as the paper's loading did (it tied the
load point to the COD point through the first vibration mode), and the crack
grows jump by jump from the tip across the ligament.  At the paper's spacing
(0.75 m, εb/εp = 1.2) it still wanders off the line, by a few metres either
way, and that is the coarse random lattice, not the jack: a floe mirrored
about the notch line (uniform strengths) breaks in mirrored pairs and keeps
the crack on the line (tests/yade/test_symmetry.py), and at the default
spacing the crack runs along it (docs/floe.md, "The crack along the ligament").
The positive T-stress of this geometry (a plane-stress finite-element model
of the notched square gives T √(π a0) / K ≈ +0.68 under the jack; in the
lattice σxx > σyy ahead of the tip, tests/yade/test_lattice.py) pushes a
crack that steps off the line further off.  The default jack,
``jack_length = 0.4 a0``, is centred on the gauge, so the load acts where
the COD is controlled.
"""
from dataclasses import dataclass
from statistics import median

import numpy as np


@dataclass
class NotchFaces:
    """Particle indices of the notch faces used by the jack and the gauges.

    ``upper_*`` lie above the notch (push +y), ``lower_*`` below (push −y).
    ``*_jack`` carry the jack, ``*_gauge`` measure the COD at a0/5,
    ``*_mouth`` the mouth opening (CMOD).
    """
    upper_jack: np.ndarray
    lower_jack: np.ndarray
    upper_gauge: np.ndarray
    lower_gauge: np.ndarray
    upper_mouth: np.ndarray
    lower_mouth: np.ndarray


def notch_faces(packing, jack_length, gauge_particles):
    """Select the face particles: those that lost a link to the notch cut.

    The jack takes every face particle from the mouth to ``jack_length``; the
    COD gauge the ``gauge_particles`` face particles nearest to ``x = a0/5`` on
    each face, the CMOD gauge the two nearest to the mouth.
    """
    face = np.unique(packing.cut)
    if face.size == 0:
        raise ValueError("notch: the notch cuts no link, so it has no faces for the jack")
    y = packing.pos[face, 1]
    upper, lower = face[y > packing.size / 2], face[y < packing.size / 2]
    x = packing.pos[:, 0]

    def jack_side(ids):
        chosen = ids[x[ids] <= jack_length]
        if chosen.size == 0:
            raise ValueError(f"jack_length: no notch-face particle within {jack_length:.2f} m "
                             f"of the mouth")
        return chosen

    def nearest(ids, x0, k):
        return np.sort(ids[np.argsort(np.abs(x[ids] - x0))[:k]])

    gauge_x = packing.notch / 5.0
    return NotchFaces(
        upper_jack=jack_side(upper), lower_jack=jack_side(lower),
        upper_gauge=nearest(upper, gauge_x, gauge_particles),
        lower_gauge=nearest(lower, gauge_x, gauge_particles),
        upper_mouth=nearest(upper, 0.0, 2), lower_mouth=nearest(lower, 0.0, 2))


def opening(pos_y, upper, lower):
    """Median y of the ``upper`` particles minus median y of the ``lower`` ones, m.

    ``pos_y`` maps particle index to y (an array or a dict).  The median, not
    the mean: a gauge particle that a crack near the mouth sets loose must not
    carry the reading away with it.  (``statistics.median`` on a handful of
    values costs a microsecond, numpy's tens: this runs in the time loop.)
    """
    return median([pos_y[i] for i in upper]) - median([pos_y[i] for i in lower])


def jack_pairs(pos, faces):
    """Upper/lower face particle pairs carrying the jack springs, (P, 2) int.

    Each jack particle of either face is paired with the nearest (in x) jack
    particle of the other face, so every jack particle is pushed.
    """
    up, lo = faces.upper_jack, faces.lower_jack
    pairs = {(int(u), int(lo[np.argmin(np.abs(pos[lo, 0] - pos[u, 0]))])) for u in up}
    pairs |= {(int(up[np.argmin(np.abs(pos[up, 0] - pos[l, 0]))]), int(l)) for l in lo}
    return np.array(sorted(pairs))


class CodServo:
    """PI servo on the jack stroke with feed-forward, on a low-pass filtered COD.

    ``update(t, cod)`` is called every ``interval`` seconds with the measured
    COD (m) and returns the stroke (m).  In velocity form, with ``g = rate·t`` the
    ramp and ``e = g − cod_f`` the error of the COD through a first-order filter
    of time constant ``filter_time``:

        Δs = Δg + kp·Δe + ki·e·Δt

    The feed-forward ``Δg`` moves the stroke with the ramp (the jack sits on
    the gauge, so stroke and COD nearly agree); the PI terms take up the
    springs' and the floe's deformation between the two.
    """

    def __init__(self, rate, interval, filter_time, kp, ki):
        self.rate, self.interval = rate, interval
        self.kp, self.ki = kp, ki
        self.alpha = interval / (filter_time + interval)
        self.cod_f = self.goal = self.error = self.stroke = 0.0

    def target(self, t):
        return self.rate * t

    def update(self, t, cod):
        self.cod_f += self.alpha * (cod - self.cod_f)
        goal = self.target(t)
        e = goal - self.cod_f
        self.stroke += (goal - self.goal) + self.kp * (e - self.error) + self.ki * e * self.interval
        self.goal, self.error = goal, e
        return self.stroke


def unit_jack_load(n, faces):
    """Force vector (2n,) of a unit jack force pushing the two faces apart along y, N."""
    f = np.zeros(2 * n)
    f[2 * faces.upper_jack + 1] = 1.0 / len(faces.upper_jack)
    f[2 * faces.lower_jack + 1] = -1.0 / len(faces.lower_jack)
    return f


def far_edge_pins(pos):
    """Three degrees of freedom that stop rigid motion of a free floe: x, y of the
    lowest and x of the highest of the particles nearest the far edge (indices
    into a (2n,) vector).  A self-equilibrated load then deforms it as if free.
    """
    far = np.argsort(-pos[:, 0])[:20]
    a, b = far[np.argmin(pos[far, 1])], far[np.argmax(pos[far, 1])]
    return [2 * a, 2 * a + 1, 2 * b]
