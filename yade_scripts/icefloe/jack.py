"""The flat jack in the notch and its closed-loop COD servo (the paper's Fig. 6).

The field tests pressed a hydraulic flat jack into the notch near its mouth and
drove it so that the crack opening displacement (COD) measured at ``a0/5`` from
the mouth followed a linear ramp.  Here:

- the jack is a pair of equal and opposite forces spread evenly over the
  particles of the two notch faces from the mouth to ``jack_length``;
- the COD is the difference of the mean ``y`` of the gauge particles of the
  upper and lower faces (those within ``gauge_halfwidth`` of ``x = a0/5``) minus
  its initial value, so single-particle vibration averages out;
- the servo runs every few steps (a hydraulic loop's rate), low-pass filters
  the COD, and sets the jack force to the elastic feed-forward
  ``target / C`` plus a gentle PI correction in the same units, ``C`` being the
  lattice's static compliance COD/force (:func:`gauge_compliance`).  The force
  stays between updates (YADE's permanent forces).

The jack centred on the gauge (the default ``jack_length = 0.4 a0``) puts the load
resultant where the COD is controlled; the paper notes the delay a separation of
the two makes, which a feedback loop turns into oscillation.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from .lattice import stiffness_matrix


@dataclass
class NotchFaces:
    """Particle indices of the notch faces used by the jack and the gauges.

    ``upper_*`` lie above the notch (push +y), ``lower_*`` below (push −y).
    ``*_jack`` carry the jack, ``*_gauge`` measure the COD at a0/5,
    ``*_mouth`` the mouth opening (CMOD) within one gauge half-width of x = 0.
    """
    upper_jack: np.ndarray
    lower_jack: np.ndarray
    upper_gauge: np.ndarray
    lower_gauge: np.ndarray
    upper_mouth: np.ndarray
    lower_mouth: np.ndarray


def notch_faces(packing, jack_length, gauge_halfwidth):
    """Select the face particles: those that lost a link to the notch cut."""
    face = np.unique(packing.cut)
    if face.size == 0:
        raise ValueError("notch: the notch cuts no link, so it has no faces for the jack")
    x, y = packing.pos[face, 0], packing.pos[face, 1]
    upper, lower = face[y > packing.size / 2], face[y < packing.size / 2]
    gauge_x = packing.notch / 5.0

    def pick(ids, lo, hi):
        xs = packing.pos[ids, 0]
        chosen = ids[(xs >= lo) & (xs <= hi)]
        if chosen.size == 0:
            raise ValueError(f"jack_length/gauge_halfwidth: no face particle between "
                             f"x = {lo:.2f} m and {hi:.2f} m")
        return chosen

    return NotchFaces(
        upper_jack=pick(upper, 0.0, jack_length),
        lower_jack=pick(lower, 0.0, jack_length),
        upper_gauge=pick(upper, gauge_x - gauge_halfwidth, gauge_x + gauge_halfwidth),
        lower_gauge=pick(lower, gauge_x - gauge_halfwidth, gauge_x + gauge_halfwidth),
        upper_mouth=pick(upper, 0.0, gauge_halfwidth),
        lower_mouth=pick(lower, 0.0, gauge_halfwidth))


def opening(pos_y, upper, lower):
    """Mean y of the ``upper`` particles minus mean y of the ``lower`` ones, m."""
    return float(np.mean(pos_y[upper]) - np.mean(pos_y[lower]))


def gauge_compliance(packing, k, faces):
    """Static COD at the gauge per newton of jack force, m/N.

    Solves ``K u = f`` for a unit jack load on the free-floating lattice; the load
    is self-equilibrated, so pinning three degrees of freedom on the far edge
    (x and y of one particle, x of another) only removes rigid-body motion.
    """
    n = len(packing.pos)
    K = stiffness_matrix(packing.pos, packing.links, k).tocsr()
    f = np.zeros(2 * n)
    f[2 * faces.upper_jack + 1] = 1.0 / len(faces.upper_jack)
    f[2 * faces.lower_jack + 1] = -1.0 / len(faces.lower_jack)
    far = np.argsort(-packing.pos[:, 0])[:20]
    a = far[np.argmin(packing.pos[far, 1])]
    b = far[np.argmax(packing.pos[far, 1])]
    free = np.ones(2 * n, bool)
    free[[2 * a, 2 * a + 1, 2 * b]] = False
    u = np.zeros(2 * n)
    u[free] = spla.spsolve(K[free][:, free].tocsc(), f[free])
    uy = u[1::2]
    return float(np.mean(uy[faces.upper_gauge]) - np.mean(uy[faces.lower_gauge]))


class CodServo:
    """PI servo with elastic feed-forward on a low-pass filtered COD.

    ``update(t, cod)`` is called every ``interval`` seconds with the measured
    COD (m) and returns the jack force (N, >= 0: a flat jack only pushes):

        e = rate·t − cod_f,    F = (rate·t + kp·e + ki·∫e dt) / C

    with ``cod_f`` the COD through a first-order filter of time constant
    ``filter_time`` and ``C`` the elastic compliance (m/N).  While the lattice is
    elastic the feed-forward alone holds the ramp; the integral takes up the
    growing compliance of the cracking floe.  The integral stops growing while
    the force is clipped at zero (no wind-up).
    """

    def __init__(self, rate, compliance, interval, filter_time, kp, ki):
        self.rate, self.compliance, self.interval = rate, compliance, interval
        self.kp, self.ki = kp, ki
        self.alpha = interval / (filter_time + interval)
        self.cod_f = 0.0
        self.integral = 0.0
        self.force = 0.0

    def target(self, t):
        return self.rate * t

    def update(self, t, cod):
        self.cod_f += self.alpha * (cod - self.cod_f)
        goal = self.target(t)
        e = goal - self.cod_f
        trial = self.integral + e * self.interval
        force = (goal + self.kp * e + self.ki * trial) / self.compliance
        if force > 0.0:
            self.integral = trial
        self.force = max(force, 0.0)
        return self.force
