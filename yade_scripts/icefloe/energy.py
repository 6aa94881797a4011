"""The energy balance of a run (``run.json``'s ``energy``).

    jack work = elastic energy of the links + kinetic energy
                + energy dissipated by the links (breaking, damage, crushing)
                + energy taken by damping

Each term is computed on its own, none as what is left over:

- jack work: the work the hydraulics do by moving the springs' rest length
  (the stroke) minus what the springs still hold, plus the work of the forces
  that keep the jack's push normal to the faces (:class:`JackWork`);
- elastic energy: ``½ F (ε − ε_pl) l`` of every real interaction between
  particles (links, and contacts of closed crack faces), from the CPM state;
- kinetic energy: YADE's ``utils.kineticEnergy()``;
- dissipation by the links: the area of the triangle (Fig. 2) for every broken
  link, :func:`damage_dissipation` for a damaged one still standing, and the
  plastic work on the compression cap;
- damping: YADE's energy tracker (``O.energy['nonviscDamp']``) for its local damping.

Pure numpy below; the YADE side reads the state into these functions
(:func:`icefloe.scenario.energy_balance`).
"""
import numpy as np


def damage_dissipation(kappa, eps_peak, eps_break, strength, area, length):
    """Energy dissipated by links damaged to the largest strain ``kappa`` (J).

    On the triangle (Fig. 2) a link that reached ``κ`` beyond ``εp`` has
    absorbed the area under the curve up to ``κ`` and holds, on the secant it
    unloads along, the elastic part ``½ σ(κ) κ``; the rest,
    ``½ (ft κ − σ(κ) εp)`` per unit volume, is dissipated (``½ ft εb`` at
    ``κ = εb``, when it breaks).  Arrays of one length (SI units).
    """
    kappa = np.minimum(np.asarray(kappa, float), eps_break)
    sigma = strength * (eps_break - kappa) / (eps_break - eps_peak)
    per_volume = np.where(kappa > eps_peak, 0.5 * (strength * kappa - sigma * eps_peak), 0.0)
    return float(np.sum(per_volume * area * length))


def spring_energy(stiffness, compression):
    """Elastic energy of compression-only springs, ``½ k c²`` for ``c > 0`` (J)."""
    c = np.maximum(np.asarray(compression, float), 0.0)
    return float(np.sum(0.5 * np.asarray(stiffness) * c * c))


class JackWork:
    """The work the jack does on the floe, accumulated at each servo update.

    The stroke moves the springs' rest length between steps; at fixed
    positions that puts ``½ k ((c + Δ)² − c²)`` into a spring compressed by
    ``c`` when the stroke lengthens it by ``Δ``.  What the springs pass on to
    the floe is that minus what they hold at the end.  The permanent forces
    ``fx`` that cancel the springs' tilt are constant between updates, so
    their work is ``fx`` times each particle's displacement over the block.

    Leap-frog conserves ``½ v(n−½)·M v(n+½) + V(x_n)``, not the energy at
    a half step, so a force that jumps by ``ΔF`` between steps also does
    ``½ h v(n−½)·ΔF`` (step ``h``): the trapezoid rule's share of the step
    before the jump.  With the stroke rising by micrometres every few steps
    this is a few per cent of the jack's work; with it the balance of an
    elastic floe closes to round-off.  (Plain floats: this runs in the time
    loop.)
    """

    def __init__(self, stiffness, dt):
        self.k = [float(k) for k in stiffness]
        self.half_dt = 0.5 * dt
        self.hydraulic = 0.0
        self.normalising = 0.0

    def stroke(self, compression, shift, opening_rate):
        """Springs compressed by ``compression`` (m) lengthened by ``shift`` (m)
        while their ends part at ``opening_rate`` (m/s, the last half step)."""
        for k, c, s, g in zip(self.k, compression, shift, opening_rate):
            before, after = max(c, 0.0), max(c + s, 0.0)
            self.hydraulic += 0.5 * k * (after * after - before * before)
            self.hydraulic += self.half_dt * g * k * (after - before)

    def block(self, fx, dx):
        """Forces ``fx`` (N) held while their particles moved by ``dx`` (m)."""
        self.normalising += sum(f * d for f, d in zip(fx, dx))

    def force_change(self, dfx, vx):
        """Forces changed by ``dfx`` (N) on particles moving at ``vx`` (m/s)."""
        self.normalising += self.half_dt * sum(f * v for f, v in zip(dfx, vx))

    def on_floe(self, compression):
        """Work done on the floe so far (J), with the springs now compressed by ``compression``."""
        return self.hydraulic - spring_energy(self.k, compression) + self.normalising


def balance(jack_work, elastic, kinetic, dissipated, damping):
    """The ``energy`` record: each term (J) and |work − their sum| / work.

    ``dissipated`` maps the ways links dissipate (broken, damaged, crushed) to J.
    """
    terms = {"jack_work_j": jack_work, "elastic_j": elastic, "kinetic_j": kinetic,
             "dissipated_by_links_j": sum(dissipated.values()),
             **{f"dissipated_{name}_j": value for name, value in dissipated.items()},
             "damping_j": damping}
    total = elastic + kinetic + terms["dissipated_by_links_j"] + damping
    terms["sum_of_terms_j"] = total
    terms["relative_imbalance"] = abs(jack_work - total) / jack_work if jack_work > 0 else None
    return terms
