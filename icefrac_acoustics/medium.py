"""The ice–water–seafloor stack that carries a crack jump's sound to the hydrophone.

Three fluid layers under a pressure-release top surface (the paper's Fig. 7a):
ice from depth 0 to ``H1``, water from ``H1`` to ``H1 + H2``, and a seafloor
half-space below. Depth ``z`` is positive downward from the top of the ice.
"""
from dataclasses import dataclass, replace
import math
import numbers

# 40 π log10(e): converts an attenuation in dB per wavelength into the loss
# tangent of the complex wavenumber, k = (ω/c)(1 + i α/(40 π log10 e)).
DB_PER_WAVELENGTH_TO_LOSS = 40.0 * math.pi * math.log10(math.e)


def _is_real(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _require_positive(owner, **fields):
    for name, value in fields.items():
        if not (_is_real(value) and math.isfinite(value) and value > 0):
            raise ValueError(f"{owner}.{name} must be a positive finite number, got {value!r}")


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
        a = self.attenuation_db_per_wavelength
        if not (_is_real(a) and math.isfinite(a) and a >= 0):
            raise ValueError("HalfSpace.attenuation_db_per_wavelength must be a "
                             f"non-negative finite number, got {a!r}")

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

    ice: Layer
    water: Layer
    seafloor: HalfSpace

    def __post_init__(self):
        for name, kind in (("ice", Layer), ("water", Layer), ("seafloor", HalfSpace)):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"Medium.{name} must be a {kind.__name__}, "
                                 f"got {type(getattr(self, name)).__name__}")

    @classmethod
    def default(cls, ice_thickness_m=1.75, total_depth_m=30.0):
        """The stack of the paper's test site.

        - Ice: 1.75 m thick (the specimens' thickness, paper's "Simulation of
          ice fracture test"), 917 kg/m³ (pure ice near 0 °C), 2,745 m/s (the
          paper's longitudinal wave speed in ice, "Dynamic analysis").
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
        return cls(ice=Layer(ice_thickness_m, 917.0, 2745.0),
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

    @property
    def max_speed_m_s(self):
        """The fastest wave speed anywhere in the stack, m/s."""
        return max(self.ice.speed_m_s, self.water.speed_m_s, self.seafloor.speed_m_s)

    def check_source_depth(self, depth_m):
        if not (math.isfinite(depth_m) and 0.0 < depth_m < self.ice_bottom_m):
            raise ValueError(f"source depth {depth_m!r} m is not inside the ice "
                             f"(0 < z < {self.ice_bottom_m} m)")

    def check_receiver_depth(self, depth_m):
        if not (math.isfinite(depth_m) and self.ice_bottom_m < depth_m < self.seabed_m):
            raise ValueError(f"receiver depth {depth_m!r} m is not in the water "
                             f"({self.ice_bottom_m} m < z < {self.seabed_m} m)")


def medium_for_run(run):
    """The default stack with the ice of a floe run (its ``run.json`` as a dict).

    Takes ``ice_thickness_m`` and ``ice_density_kg_m3`` when the run gives
    them, so that the sound travels in the ice the floe was made of.
    """
    medium = Medium.default(ice_thickness_m=run.get("ice_thickness_m", 1.75))
    if "ice_density_kg_m3" in run:
        medium = replace(medium, ice=replace(medium.ice,
                                             density_kg_m3=run["ice_density_kg_m3"]))
    return medium
