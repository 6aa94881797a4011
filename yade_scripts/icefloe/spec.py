"""Parameters of a floe run and their checks.

:class:`FloeSpec` holds every input of a run in SI units; :meth:`FloeSpec.check`
rejects bad input with a ``ValueError`` naming the parameter, before anything is
built or written: numbers that are not finite, an output folder that cannot be
made, a particle count that cannot fit, a hydrophone outside the water of the
stack its record will be made in.  Defaults are the paper's 30 m test, at half its particle spacing.
"""
from dataclasses import asdict, dataclass, fields
import math
import numbers
import os

from icefrac_acoustics.medium import DEFAULT_ICE, ICE_MODELS

from .packing import GENERATORS, PAPER_DENSITY_PER_M2, PAPER_LMIN, max_particles
from .stack import check_hydrophone

#: The minimum particle distance of the model, m: half the paper's PAPER_LMIN, the
#: coarsest at which the 30 m floe's crack runs along its ligament (docs/floe.md).
DEFAULT_LMIN = 0.375
#: How the links' εb/εp follows the spacing (see :class:`FloeSpec`).
SOFTENING_RULES = ("crack-band", "strain")


@dataclass
class FloeSpec:
    """One run.  Lengths m, times s, stresses Pa, densities kg/m³.

    Geometry and packing (the paper's "Simulation of ice fracture test"):
    ``size`` floe side L; ``notch`` a0 (None: L/3); ``thickness`` H;
    ``lmin``/``lmax`` minimum particle distance and link range (None:
    :data:`DEFAULT_LMIN`, the paper's 0.75 m with ``lattice="paper"``, and
    ``lmax = 2 lmin``); ``particles``
    count (None: the paper's density, 1,024 on 30 m x 30 m at lmin = 0.75 m,
    scaled by (0.75 m / lmin)² for other spacings).

    ``lattice`` the particle generator (:data:`icefloe.packing.GENERATORS`):
    ``"rsa"`` random sequential addition, ``"paper"`` relaxed random positions
    with the paper's mean coordination (7.6-7.8).

    Link law (Fig. 2): ``young`` micro-modulus E, ``strength`` micro-strength ft,
    ``ductility`` εb/εp, ``compression`` fc/ft, ``strength_cov`` coefficient of
    variation of the link strengths.  ``softening`` says how εb/εp follows the
    spacing: ``"strain"`` keeps ``ductility`` at every spacing (the paper's
    micro values, so the energy a crack dissipates per unit area falls in
    proportion to the spacing); ``"crack-band"`` holds that energy fixed, with
    εb/εp = ``ductility`` · ``ductility_spacing`` / L̄ and L̄ = (lmin + lmax)/2 the
    paper's mean spacing (Bažant's crack band: a link's breaking elongation
    εb·l, not its breaking strain, is the material's).

    Dynamics: ``density`` of the ice (900 kg/m³: with E = 5 GPa and ν = 0.3 it
    gives the paper's 2,745 m/s P-wave speed); ``damping`` YADE's local
    (non-viscous) damping coefficient, NewtonIntegrator.damping.  The paper's
    viscous link stress has no counterpart in YADE's CPM law; local damping
    takes the ringing out of the lattice after each break.  The default, 0.6,
    is the one at which the 30 m floe's crack runs at the field's speed
    (a median 470 m/s over ten seeds against Xie's 430 m/s; 690 m/s at 0.2,
    where two more of the ten cracks branch at the tip; docs/floe.md, "The crack
    along the ligament").  Without damping (0) the peak load rises by a
    fifth, to 1.01 MN, and the COD strays from the ramp by two thirds before
    the peak (benchmarks/bench_floe.py compares the two).
    ``dt_safety`` fraction of the stable step used, 2/(ω_max √(1 + damping)):
    local damping amplifies a force opposing the motion by 1 + damping, so the
    undamped limit 2/ω_max is unstable for damping above about 0.23 at
    dt_safety 0.9 (:func:`icefloe.lattice.stable_time_step`); ``viscous_time``
    τ = η/E of the paper's viscous link stress σ = η ε̇ (s; 0: none), which damps
    a mode of angular frequency ω by ξ = ω τ / 2; ``duration`` of the record.

    Loading (Fig. 6): ``cod_rate`` of the COD ramp at a0/5 from the mouth, m/s;
    ``jack_length`` of the flat jack along the notch from the mouth (None: 0.4 a0,
    centred on the COD gauge); ``gauge_particles`` per face averaged (median)
    by the COD gauge; ``servo_every`` steps between servo updates (the hydraulic loop rate);
    ``servo_filter`` time constant of the COD filter; ``servo_kp`` (–) and
    ``servo_ki`` (1/s) proportional and integral gains from the COD error to
    the jack stroke (see :class:`icefloe.jack.CodServo`).

    Output: ``out`` folder (history rows at every servo update),
    ``hydrophone`` position (None: on the symmetry line 1.75 m beyond the far
    edge, 5 m deep), ``acoustics`` whether to synthesise the pressure record,
    ``figures`` whether to draw the run's figures (a study's runs skip them:
    a small floe's take as long as its simulation),
    ``ice`` the ice its sound crosses ("elastic": a solid plate, each jump a
    tensile crack; "fluid": the paper's; docs/acoustics.md),
    ``energy`` whether YADE tracks the energy its local damping takes (the
    energy balance needs it; off, the step is 5-14 % cheaper and ``run.json``
    says the balance was not computed), ``vtk`` the interval (s of simulated time) between ParaView frames of the
    particles and links (0: none; :mod:`icefloe.vtk`).
    """
    size: float = 30.0
    notch: float = None
    thickness: float = 1.75
    lmin: float = None
    lmax: float = None
    particles: int = None
    lattice: str = "rsa"
    young: float = 5.0e9
    strength: float = 0.4e6
    ductility: float = 1.2
    softening: str = "crack-band"
    ductility_spacing: float = 1.125
    compression: float = 6.0
    strength_cov: float = 0.2
    density: float = 900.0
    damping: float = 0.6
    viscous_time: float = 0.0
    dt_safety: float = 0.9
    duration: float = 12.0
    cod_rate: float = 2.0e-3
    jack_length: float = None
    gauge_particles: int = 3
    servo_every: int = 10
    servo_filter: float = 5.0e-3
    servo_kp: float = 0.3
    servo_ki: float = 10.0
    seed: int = 1
    out: str = "out/floe30m"
    hydrophone: list = None
    acoustics: bool = True
    figures: bool = True
    ice: str = DEFAULT_ICE
    energy: bool = True
    vtk: float = 0.0
    progress_every: float = 2.0

    def __post_init__(self):
        if self.lmin is None:
            self.lmin = PAPER_LMIN if self.lattice == "paper" else DEFAULT_LMIN
        if self.lmax is None and _is_real(self.lmin):
            self.lmax = 2.0 * self.lmin
        if self.notch is None:
            self.notch = self.size / 3.0 if _is_real(self.size) else self.size
        if self.particles is None and _is_real(self.size) and _is_real(self.lmin) and self.lmin > 0:
            # the paper's density, scaled with the spacing: (0.75 m / lmin)² more
            count = PAPER_DENSITY_PER_M2 * self.size**2 * (PAPER_LMIN / self.lmin)**2
            self.particles = int(round(count)) if math.isfinite(count) else count
        if self.jack_length is None and _is_real(self.notch):
            self.jack_length = 0.4 * self.notch
        if self.hydrophone is None and _is_real(self.size):
            self.hydrophone = [self.size + 1.75, self.size / 2, 5.0]

    def check(self):
        """Raise ``ValueError("<name>: ...")`` for the first bad parameter."""
        positive = ("size", "notch", "thickness", "lmin", "lmax", "young", "strength",
                    "ductility_spacing",
                    "compression", "density", "duration", "cod_rate", "jack_length",
                    "servo_filter", "dt_safety", "progress_every")
        for name in positive:
            value = getattr(self, name)
            if not _is_real(value) or not value > 0:
                raise ValueError(f"{name}: must be a positive number, got {value!r}")
        for name in ("strength_cov", "damping", "viscous_time", "servo_kp", "servo_ki", "vtk"):
            value = getattr(self, name)
            if not _is_real(value) or value < 0:
                raise ValueError(f"{name}: must be a number >= 0, got {value!r}")
        for name in ("acoustics", "figures", "energy"):
            value = getattr(self, name)
            if not isinstance(value, bool):
                raise ValueError(f"{name}: must be True or False, got {value!r}")
        for name in ("seed", "particles", "servo_every", "gauge_particles"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise ValueError(f"{name}: must be an integer, got {value!r}")
        for name in ("particles", "servo_every", "gauge_particles"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}: must be at least 1, got {getattr(self, name)!r}")
        if self.seed < 0:
            raise ValueError(f"seed: must be >= 0, got {self.seed!r}")
        if self.notch >= self.size:
            raise ValueError(f"notch: {self.notch} m must be shorter than the floe side "
                             f"size = {self.size} m")
        if self.lmin >= self.lmax:
            raise ValueError(f"lmin: {self.lmin} m must be less than lmax = {self.lmax} m")
        if self.lattice not in GENERATORS:
            raise ValueError(f"lattice: must be one of {', '.join(GENERATORS)}, got {self.lattice!r}")
        most = max_particles(self.size, self.size, self.lmin, self.lattice)
        if self.particles > most:
            raise ValueError(f"particles: {self.particles} particles {self.lmin:g} m apart do not "
                             f"fit on {self.size:g} m x {self.size:g} m; the {self.lattice!r} "
                             f"lattice holds at most about {most} there (docs/floe.md); lower "
                             "particles or lmin")
        if self.ice not in ICE_MODELS:
            raise ValueError(f"ice: must be one of {', '.join(ICE_MODELS)}, got {self.ice!r}")
        if self.softening not in SOFTENING_RULES:
            raise ValueError(f"softening: must be one of {', '.join(SOFTENING_RULES)}, "
                             f"got {self.softening!r}")
        if self.ductility <= 1:
            raise ValueError(f"ductility: εb/εp must exceed 1, got {self.ductility!r}")
        if self.link_ductility <= 1:
            raise ValueError(f"ductility: εb/εp = {self.link_ductility:.3g} at this spacing "
                             f"(crack-band rule) must exceed 1; raise ductility or lower "
                             f"ductility_spacing")
        if self.damping >= 1:
            raise ValueError(f"damping: must be below 1, got {self.damping!r}")
        if self.dt_safety >= 1:
            raise ValueError(f"dt_safety: must be below 1, got {self.dt_safety!r}")
        if self.jack_length > self.notch:
            raise ValueError(f"jack_length: {self.jack_length} m exceeds the notch "
                             f"({self.notch} m)")
        if (not isinstance(self.hydrophone, (list, tuple)) or len(self.hydrophone) != 3
                or not all(_is_real(v) for v in self.hydrophone)):
            raise ValueError(f"hydrophone: must be three numbers x, y, z, got {self.hydrophone!r}")
        _check_folder(self.out)
        if self.acoustics:
            check_hydrophone(self)
        return self

    @property
    def mean_spacing(self):
        """The paper's mean particle spacing L̄ = (lmin + lmax)/2, m."""
        return 0.5 * (self.lmin + self.lmax)

    @property
    def link_ductility(self):
        """εb/εp of the links at this spacing, after the ``softening`` rule."""
        if self.softening == "crack-band":
            return self.ductility * self.ductility_spacing / self.mean_spacing
        return self.ductility

    def as_dict(self):
        return asdict(self)


def _is_real(value):
    """A finite number (not a bool, a NaN or an infinity)."""
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))


def _check_folder(out):
    """Raise ``ValueError("out: ...")`` unless ``out`` is a folder, or one that
    can be made, that this process may write into."""
    if not isinstance(out, str) or not out:
        raise ValueError(f"out: must be a folder name, got {out!r}")
    path = os.path.abspath(out)
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"out: {out!r} exists and is not a folder")
    existing = path
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise ValueError(f"out: cannot make {out!r}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"out: cannot write into {existing} (to make {out!r})")


def spec_field_names():
    """Names of all :class:`FloeSpec` parameters, in order."""
    return [f.name for f in fields(FloeSpec)]
