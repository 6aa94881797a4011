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
- damping: YADE's energy tracker (``O.energy['nonviscDamp']``) for its local damping
  (with the tracker off, ``--no-energy``, this term and so the balance are not known).

Pure numpy below; the YADE side reads the state into these functions
(:func:`icefloe.loop.energy_balance`).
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
    eps_peak, eps_break, strength, area, length = (
        np.asarray(a, float) for a in (eps_peak, eps_break, strength, area, length))
    kappa = np.minimum(np.asarray(kappa, float), eps_break)
    sigma = strength * (eps_break - kappa) / (eps_break - eps_peak)
    per_volume = np.where(kappa > eps_peak, 0.5 * (strength * kappa - sigma * eps_peak), 0.0)
    return float(np.sum(per_volume * area * length))


def spring_energy(stiffness, compression):
    """Elastic energy of compression-only springs, ``½ k c²`` for ``c > 0`` (J)."""
    c = np.maximum(np.asarray(compression, float), 0.0)
    return float(np.sum(0.5 * np.asarray(stiffness) * c * c))


class JackWork:
    """The work the jack does on the floe, accumulated step by step.

    The stroke lengthens the springs' rest length by ``δ`` before each step of
    a block.  At fixed positions that puts ``½ k ((c + δ)² − c²)`` into a spring
    compressed by ``c``; leap-frog, which conserves ``½ v(n−½)·M v(n+½) + V(x_n)``,
    adds ``½ h v(n−½)·ΔF`` for the force jump ``ΔF = k δ`` (step ``h``: the
    trapezoid rule's share of the step before the jump).  Written with the
    spring's push ``P = k c'`` of the step before, whose compression ``c'``
    differs from ``c`` by the step's opening ``Δd``, the two add up to
    ``δ P + ½ k δ² − ½ k δ Δd``: :meth:`shift` adds the first two each step,
    :meth:`travel` the last one once per block, from the opening over the
    block.  What the springs pass on to the floe is all that minus what they
    hold at the end.  The permanent forces ``fx`` that cancel the springs'
    tilt are constant over a block, so their work is ``fx`` times each
    particle's displacement (:meth:`block`), plus the same half-step share
    when they change (:meth:`force_change`).  Without these shares the
    balance of an elastic floe misses a few per cent; with them it closes to
    round-off.  (Plain floats: this runs in the time loop.)
    """

    def __init__(self, stiffness, dt):
        self.k = [float(k) for k in stiffness]
        self.half_dt = 0.5 * dt
        self.hydraulic = 0.0
        self.normalising = 0.0

    def shift(self, push, delta):
        """Rest lengths lengthened by ``delta`` (m) under the springs' ``push`` (N).

        A spring that pushed nothing is slack and takes no work (one that was
        just touching misses ``½ k δ²``, a nanojoule).
        """
        for k, p, d in zip(self.k, push, delta):
            if p > 0.0:
                self.hydraulic += d * p + 0.5 * k * d * d

    def travel(self, pushing, delta, opening):
        """A block of equal shifts ``delta`` (m) over which the springs that were
        ``pushing`` opened by ``opening`` (m, each from one step before the
        block's first shift to one step before the next block's)."""
        for k, p, d, o in zip(self.k, pushing, delta, opening):
            if p:
                self.hydraulic -= 0.5 * k * d * o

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

    ``dissipated`` maps the ways links dissipate (broken, damaged, crushed) to J;
    ``damping`` None (not known) leaves the sum and the imbalance None too.
    """
    terms = {"jack_work_j": jack_work, "elastic_j": elastic, "kinetic_j": kinetic,
             "dissipated_by_links_j": sum(dissipated.values()),
             **{f"dissipated_{name}_j": value for name, value in dissipated.items()},
             "damping_j": damping}
    if damping is None:
        terms["sum_of_terms_j"] = terms["relative_imbalance"] = None
        return terms
    total = elastic + kinetic + terms["dissipated_by_links_j"] + damping
    terms["sum_of_terms_j"] = total
    terms["relative_imbalance"] = abs(jack_work - total) / jack_work if jack_work > 0 else None
    return terms
