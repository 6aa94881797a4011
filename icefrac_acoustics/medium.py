"""The ice–water–seafloor stack that carries a crack jump's sound to the hydrophone.

Three layers under a free top surface (the paper's Fig. 7a): ice from depth 0
to ``H1``, water from ``H1`` to ``H1 + H2``, and a seafloor half-space below.
Depth ``z`` is positive downward from the top of the ice. The ice is fluid
(:class:`Layer`, the paper's model) or elastic (:class:`ElasticLayer`); the
water and the seafloor are fluid.
"""
from dataclasses import dataclass, replace
import math
import numbers

# 40 π log10(e): converts an attenuation in dB per wavelength into the loss
# tangent of the complex wavenumber, k = (ω/c)(1 + i α/(40 π log10 e)).
DB_PER_WAVELENGTH_TO_LOSS = 40.0 * math.pi * math.log10(math.e)
ICE_MODELS = ("fluid", "elastic")
#: The ice of a floe run's sound unless told otherwise (``--ice``): the plate
#: as the solid it is; the paper's fluid ice is ``ice="fluid"``. Chosen from
#: the measurements of docs/acoustics.md ("Elastic ice"): the solid changes the
#: record by 7-14 dB in half its octave bands and by up to 10 dB with the
#: crack's orientation, at a cost of seconds a record.
DEFAULT_ICE = "elastic"


def _is_real(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _require_positive(owner, **fields):
    for name, value in fields.items():
        if not (_is_real(value) and math.isfinite(value) and value > 0):
            raise ValueError(f"{owner}.{name} must be a positive finite number, got {value!r}")


def _require_attenuation(owner, **fields):
    for name, value in fields.items():
        if not (_is_real(value) and math.isfinite(value) and value >= 0):
            raise ValueError(f"{owner}.{name} must be a non-negative finite number, "
                             f"got {value!r}")


def _complex_speed(speed_m_s, attenuation_db_per_wavelength):
    """c/(1 + iδ): the speed whose wavenumber is ω/c·(1 + iδ), Im k ≥ 0."""
    return speed_m_s / (1.0 + 1j * attenuation_db_per_wavelength / DB_PER_WAVELENGTH_TO_LOSS)


@dataclass(frozen=True)
class Layer:
    """A fluid layer of finite thickness.

    Parameters
    ----------
    thickness_m : float
        Layer thickness, m.
    density_kg_m3 : float
        Mass density, kg/m³.
    speed_m_s : float
        Compressional wave speed, m/s.
    """

    thickness_m: float
    density_kg_m3: float
    speed_m_s: float

    def __post_init__(self):
        _require_positive("Layer", thickness_m=self.thickness_m,
                          density_kg_m3=self.density_kg_m3, speed_m_s=self.speed_m_s)


@dataclass(frozen=True)
class ElasticLayer:
    """A solid layer of finite thickness: the ice as the plate it is.

    Parameters
    ----------
    thickness_m : float
        Layer thickness, m.
    density_kg_m3 : float
        Mass density, kg/m³.
    p_speed_m_s, s_speed_m_s : float
        Compressional and shear wave speeds, m/s; Poisson's ratio
        ν = (α² − 2β²) / (2(α² − β²)) must lie in (−1, ½), that is
        0 < β < α √3/2.
    p_attenuation_db_per_wavelength, s_attenuation_db_per_wavelength : float
        Attenuation of each wave, dB/λ (frequency-independent Q), ≥ 0: the
        speeds become c/(1 + iδ), δ as in :class:`HalfSpace`.
    """

    thickness_m: float
    density_kg_m3: float
    p_speed_m_s: float
    s_speed_m_s: float
    p_attenuation_db_per_wavelength: float = 0.0
    s_attenuation_db_per_wavelength: float = 0.0

    def __post_init__(self):
        _require_positive("ElasticLayer", thickness_m=self.thickness_m,
                          density_kg_m3=self.density_kg_m3, p_speed_m_s=self.p_speed_m_s,
                          s_speed_m_s=self.s_speed_m_s)
        _require_attenuation(
            "ElasticLayer",
            p_attenuation_db_per_wavelength=self.p_attenuation_db_per_wavelength,
            s_attenuation_db_per_wavelength=self.s_attenuation_db_per_wavelength)
        if self.s_speed_m_s >= self.p_speed_m_s:
            raise ValueError(f"ElasticLayer.s_speed_m_s ({self.s_speed_m_s} m/s) must be below "
                             f"p_speed_m_s ({self.p_speed_m_s} m/s)")
        nu = self.poissons_ratio
        if not -1.0 < nu < 0.5:
            raise ValueError(f"ElasticLayer: Poisson's ratio {nu:.4g} from p_speed_m_s and "
                             "s_speed_m_s is outside (-1, 0.5): s_speed_m_s must be below "
                             f"{self.p_speed_m_s * math.sqrt(3) / 2:.6g} m/s")

    @property
    def speed_m_s(self):
        """The compressional speed, m/s: the fastest wave in the layer."""
        return self.p_speed_m_s

    @property
    def poissons_ratio(self):
        a2, b2 = self.p_speed_m_s ** 2, self.s_speed_m_s ** 2
        return (a2 - 2.0 * b2) / (2.0 * (a2 - b2))

    def complex_speeds(self):
        """(α, β), m/s, with the attenuations as imaginary parts (see the class)."""
        return (_complex_speed(self.p_speed_m_s, self.p_attenuation_db_per_wavelength),
                _complex_speed(self.s_speed_m_s, self.s_attenuation_db_per_wavelength))

    def lame(self):
        """(λ, μ), Pa, complex with the attenuations."""
        alpha, beta = self.complex_speeds()
        mu = self.density_kg_m3 * beta ** 2
        return self.density_kg_m3 * alpha ** 2 - 2.0 * mu, mu


@dataclass(frozen=True)
class HalfSpace:
    """The seafloor: a fluid half-space, optionally lossy.

    Parameters
    ----------
    density_kg_m3 : float
        Mass density, kg/m³.
    speed_m_s : float
        Compressional wave speed, m/s.
    attenuation_db_per_wavelength : float
        Compressional attenuation, dB/λ (frequency-independent Q).
    """

    density_kg_m3: float
    speed_m_s: float
    attenuation_db_per_wavelength: float = 0.0

    def __post_init__(self):
        _require_positive("HalfSpace", density_kg_m3=self.density_kg_m3,
                          speed_m_s=self.speed_m_s)
        _require_attenuation("HalfSpace",
                             attenuation_db_per_wavelength=self.attenuation_db_per_wavelength)

    def wavenumber(self, omega_rad_s):
        """Complex wavenumber ω/c·(1 + iδ), rad/m, Im ≥ 0 for exp(−iωt)."""
        loss = self.attenuation_db_per_wavelength / DB_PER_WAVELENGTH_TO_LOSS
        return omega_rad_s / self.speed_m_s * (1.0 + 1j * loss)


@dataclass(frozen=True)
class Medium:
    """Ice layer over a water layer over a seafloor half-space.

    ``Medium.default()`` is the paper's Resolute Bay stack (see its docstring
    for where each number comes from).
    """

    ice: object
    water: Layer
    seafloor: HalfSpace

    def __post_init__(self):
        for name, kinds in (("ice", (Layer, ElasticLayer)), ("water", (Layer,)),
                            ("seafloor", (HalfSpace,))):
            if not isinstance(getattr(self, name), kinds):
                raise ValueError(f"Medium.{name} must be a "
                                 f"{' or '.join(k.__name__ for k in kinds)}, "
                                 f"got {type(getattr(self, name)).__name__}")

    @property
    def elastic(self):
        """Whether the ice is elastic (:class:`ElasticLayer`)."""
        return isinstance(self.ice, ElasticLayer)

    @classmethod
    def default(cls, ice_thickness_m=1.75, total_depth_m=30.0, ice="fluid"):
        """The stack of the paper's test site.

        - Ice (``ice="fluid"``, the paper's model): 1.75 m thick (the
          specimens' thickness, paper's "Simulation of ice fracture test"),
          917 kg/m³ (pure ice near 0 °C), 2,745 m/s (the paper's longitudinal
          wave speed in ice, "Dynamic analysis").
        - Ice (``ice="elastic"``): the same plate as a solid, compressional
          speed 2,745 m/s and shear speed 1,600 m/s (Poisson's ratio 0.24;
          sea ice carries shear at about 1,600–1,800 m/s), no attenuation,
          as the fluid ice has none.
        - Water: down to a total depth of 30 m (the paper: "the water depth is
          only about 30 m"), 1,025 kg/m³ and 1,440 m/s (cold Arctic surface
          water near freezing, salinity about 30).
        - Seafloor: 1,800 kg/m³, 1,700 m/s, 0.5 dB/λ, a sandy bottom (between
          the sand and gravel entries of Jensen et al., *Computational Ocean
          Acoustics*, Table 1.3); the paper gives no seafloor values.
        """
        _require_positive("Medium.default", ice_thickness_m=ice_thickness_m,
                          total_depth_m=total_depth_m)
        if total_depth_m <= ice_thickness_m:
            raise ValueError(f"Medium.default: total_depth_m ({total_depth_m} m) must "
                             f"exceed ice_thickness_m ({ice_thickness_m} m)")
        if ice not in ICE_MODELS:
            raise ValueError(f"Medium.default: ice must be one of {ICE_MODELS}, got {ice!r}")
        plate = (Layer(ice_thickness_m, 917.0, 2745.0) if ice == "fluid"
                 else ElasticLayer(ice_thickness_m, 917.0, 2745.0, 1600.0))
        return cls(ice=plate,
                   water=Layer(total_depth_m - ice_thickness_m, 1025.0, 1440.0),
                   seafloor=HalfSpace(1800.0, 1700.0, 0.5))

    @property
    def ice_bottom_m(self):
        """Depth of the ice–water interface, m."""
        return self.ice.thickness_m

    @property
    def seabed_m(self):
        """Depth of the water–seafloor interface, m."""
        return self.ice.thickness_m + self.water.thickness_m

    def with_seabed(self, depth_m):
        """The same stack with the seafloor at ``depth_m`` below the ice's top,
        m: the water made as thick as it takes. ValueError unless the depth
        lies below the ice."""
        if not depth_m > self.ice_bottom_m:
            raise ValueError(f"the seafloor's depth {depth_m:g} m must exceed the ice's "
                             f"thickness ({self.ice_bottom_m:g} m)")
        return replace(self, water=replace(self.water, thickness_m=depth_m - self.ice_bottom_m))

    @property
    def max_speed_m_s(self):
        """The fastest wave speed anywhere in the stack, m/s."""
        return max(self.ice.speed_m_s, self.water.speed_m_s, self.seafloor.speed_m_s)

    def source_layer(self, depth_m):
        """Where a source at ``depth_m`` is: "ice" or "water" (else an error)."""
        if math.isfinite(depth_m) and 0.0 < depth_m < self.ice_bottom_m:
            return "ice"
        if math.isfinite(depth_m) and self.ice_bottom_m < depth_m < self.seabed_m:
            return "water"
        raise ValueError(f"source depth {depth_m!r} m is neither inside the ice "
                         f"(0 < z < {self.ice_bottom_m} m) nor in the water "
                         f"({self.ice_bottom_m} m < z < {self.seabed_m} m)")

    def check_source_depth(self, depth_m):
        if not (math.isfinite(depth_m) and 0.0 < depth_m < self.ice_bottom_m):
            raise ValueError(f"source depth {depth_m!r} m is not inside the ice "
                             f"(0 < z < {self.ice_bottom_m} m)")

    def check_receiver_depth(self, depth_m):
        if not (math.isfinite(depth_m) and self.ice_bottom_m < depth_m < self.seabed_m):
            raise ValueError(f"receiver depth {depth_m!r} m is not in the water "
                             f"({self.ice_bottom_m} m < z < {self.seabed_m} m)")


def medium_for_run(run, ice=None):
    """The default stack with the ice of a floe run (its ``run.json`` as a dict).

    Takes ``ice_thickness_m`` and ``ice_density_kg_m3`` when the run gives
    them, so that the sound travels in the ice the floe was made of. ``ice``
    ("fluid": the paper's, or "elastic"): None takes the run's own choice,
    ``parameters.ice``, else :data:`DEFAULT_ICE`.
    """
    if ice is None:
        ice = (run.get("parameters") or {}).get("ice", DEFAULT_ICE)
    medium = Medium.default(ice_thickness_m=run.get("ice_thickness_m", 1.75), ice=ice)
    if "ice_density_kg_m3" in run:
        medium = replace(medium, ice=replace(medium.ice,
                                             density_kg_m3=run["ice_density_kg_m3"]))
    return medium
