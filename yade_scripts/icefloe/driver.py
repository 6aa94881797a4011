"""The flat jack in the YADE scene: its stroke, its gauges, its work.

:class:`JackDriver` is the YADE-facing half of :mod:`icefloe.jack` (whose
:class:`~icefloe.jack.CodServo` aims the stroke) and of
:mod:`icefloe.energy` (whose :class:`~icefloe.energy.JackWork` accounts the
jack's work).
"""
import numpy as np

from . import energy, jack


class JackDriver:
    """Sets the jack's stroke from the servo, reads gauges and jack force, and
    accounts the jack's work (:class:`icefloe.energy.JackWork`).

    The servo sets, at each update, the stroke the jack reaches by the next
    one; :meth:`ramp` moves it there in equal parts before each step, as an
    oil column moves, not in one jump (a jump every few steps rings the
    lattice: on a 12 m floe the local damping then took a third of the
    jack's work before the peak, ten times what it takes with the ramp).
    ``contact_sum`` is the sum of two particles' radii (the springs'
    geometry), ``dt`` the time step, ``every`` the steps between updates.
    """

    def __init__(self, O, faces, jack_pairs, servo, contact_sum, dt, every):
        self.O, self.faces, self.servo = O, faces, servo
        self.contact_sum, self.dt, self.every = contact_sum, dt, every
        # plain ints and dicts: this runs in the time loop, numpy scalars are slow there
        self.gauges = {name: [int(i) for i in getattr(faces, name)] for name in
                       ("upper_gauge", "lower_gauge", "upper_mouth", "lower_mouth")}
        self.pairs = [(int(i), int(j)) for i, j in jack_pairs]
        self.jack_ids = sorted({i for p in self.pairs for i in p})
        self.gauge_ids = sorted(set(sum(self.gauges.values(), [])) - set(self.jack_ids))
        self.x, self.y, self.vx, self.vy = {}, {}, {}, {}
        self._read()
        g = self.gauges
        self.cod0 = jack.opening(self.y, g["upper_gauge"], g["lower_gauge"])
        self.cmod0 = jack.opening(self.y, g["upper_mouth"], g["lower_mouth"])
        self.cod = self.cmod = self.force = 0.0
        # the springs' phys objects stay valid: jack springs never break
        self.springs = [O.interactions[i, j].phys for i, j in self.pairs]
        self.refpd0 = [ph.refPD for ph in self.springs]
        pos = np.array([[(self.x[i], self.y[i]) for i in p] for p in self.pairs])
        d = pos[:, 1] - pos[:, 0]                     # upper -> lower
        n = d / np.linalg.norm(d, axis=1)[:, None]
        self.ny = [abs(float(v)) for v in n[:, 1]]
        self.nx = [float(v) for v in n[:, 0]]
        self.fx = dict.fromkeys(self.jack_ids, 0.0)
        self.delta = [0.0] * len(self.pairs)
        self.pushing = [False] * len(self.pairs)
        self.lagged = self._lagged_gaps()
        self.work = energy.JackWork([ph.kn for ph in self.springs], dt)

    def _read(self):
        """Gauge positions; jack particles' positions and velocities."""
        bodies = self.O.bodies
        for i in self.gauge_ids:
            self.y[i] = bodies[i].state.pos[1]
        for i in self.jack_ids:
            st = bodies[i].state
            p, v = st.pos, st.vel
            self.x[i], self.y[i], self.vx[i], self.vy[i] = p[0], p[1], v[0], v[1]

    def _gaps(self):
        x, y = self.x, self.y
        return [((x[j] - x[i])**2 + (y[j] - y[i])**2)**0.5 for i, j in self.pairs]

    def _lagged_gaps(self):
        """Each spring's length one step ago: now less the last half step's opening (m)."""
        x, y, vx, vy, h = self.x, self.y, self.vx, self.vy, self.dt
        lagged = []
        for (i, j), d in zip(self.pairs, self._gaps()):
            dx, dy = x[j] - x[i], y[j] - y[i]
            lagged.append(d - h * ((vx[j] - vx[i]) * dx + (vy[j] - vy[i]) * dy) / d)
        return lagged

    def compression(self):
        """Each spring's compression now (m): how far the faces are closer than its rest length."""
        return [self.contact_sum - d - ph.refPD for d, ph in zip(self._gaps(), self.springs)]

    def _advance(self):
        """Read the particles; account the x-forces' work and the springs'
        opening over the block just ended."""
        x_before = [self.x[i] for i in self.jack_ids]
        self._read()
        self.work.block([self.fx[i] for i in self.jack_ids],
                        [self.x[i] - x0 for i, x0 in zip(self.jack_ids, x_before)])
        lagged = self._lagged_gaps()
        self.work.travel(self.pushing, self.delta, [a - b for a, b in zip(lagged, self.lagged)])
        self.lagged = lagged

    def update(self, t):
        """At servo time ``t`` (s): read COD, CMOD (m) and force (N); aim the stroke."""
        self._advance()
        g = self.gauges
        self.cod = jack.opening(self.y, g["upper_gauge"], g["lower_gauge"]) - self.cod0
        self.cmod = jack.opening(self.y, g["upper_mouth"], g["lower_mouth"]) - self.cmod0
        # force of the last step: compressive spring forces' components across the notch
        push = [max(-ph.Fn, 0.0) for ph in self.springs]
        self.force = sum(c * ny for c, ny in zip(push, self.ny))
        # A flat jack pushes normal to the faces; a spring pushes along its own,
        # slightly tilted line.  Permanent forces cancel the springs' x-parts
        # (as of this update), so the jack loads in pure mode I.
        old, fx = self.fx, dict.fromkeys(self.jack_ids, 0.0)
        for (up, lo), c, nx in zip(self.pairs, push, self.nx):
            fx[up] += c * nx
            fx[lo] -= c * nx
        forces = self.O.forces
        for i, f in fx.items():
            forces.setPermF(i, (f, 0.0, 0.0))
        self.work.force_change([fx[i] - old[i] for i in self.jack_ids],
                               [self.vx[i] for i in self.jack_ids])
        self.fx = fx
        stroke = self.servo.update(t, self.cod)
        # CPM's strain is (refPD − penetrationDepth)/refLength: lowering refPD by
        # the stroke's share along the spring lengthens its free length by it
        self.delta = [(ph.refPD - (pd0 - stroke * ny)) / self.every
                      for ph, pd0, ny in zip(self.springs, self.refpd0, self.ny)]
        self.pushing = [p > 0.0 for p in push]
        return self.force

    def ramp(self):
        """Before a step: move the stroke one part of the way to the servo's aim."""
        self.work.shift([-ph.Fn for ph in self.springs], self.delta)
        for ph, d in zip(self.springs, self.delta):
            ph.refPD -= d

    def work_on_floe(self):
        """The jack's work on the floe up to now, J (the last block included)."""
        self._advance()
        return self.work.on_floe(self.compression())
