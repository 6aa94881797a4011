"""The model of a run, made with numpy alone before YADE starts.

:func:`prepare` turns a :class:`~icefloe.spec.FloeSpec` into a :class:`Model`:
the packing, its links, the particles' masses, the jack's faces and springs,
the lattice's highest frequency and the stable step, and the moduli of the
lattice (docs/floe.md).
"""
from dataclasses import dataclass

import numpy as np

from . import jack, lattice, links, packing
from .spec import FloeSpec

#: Sphere radius as a fraction of ``lmin``: less than half, so particles touch
#: (and a broken link can make a contact) only when squeezed below ``0.8 lmin``.
RADIUS_FRACTION = 0.4


@dataclass
class Model:
    """Everything a run needs that numpy can compute before YADE starts."""
    spec: FloeSpec
    packing: packing.Packing
    links: links.LinkSet
    mass: np.ndarray          # kg per particle
    faces: jack.NotchFaces
    jack_pairs: np.ndarray    # (P, 2) particles joined by the jack's springs
    jack_area: float          # m², cross-section of each jack spring
    omega_max: float          # rad/s, largest natural frequency (lattice + jack)
    dt: float                 # s, the step used (dt_safety x the damped stable step)
    dt_gershgorin: float      # s, the cruder bound, for comparison
    young: float              # Pa, lattice modulus from the static virtual test
    poisson: float            # lattice Poisson's ratio

    @property
    def tip(self):
        return (self.spec.notch, self.spec.size / 2)

    @property
    def radius(self):
        """The spheres' radius, m."""
        return RADIUS_FRACTION * self.spec.lmin


def prepare(spec):
    """Packing, links, masses, jack and stable step for ``spec`` (checked)."""
    rng = np.random.default_rng(spec.seed)
    pk = packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin, spec.lmax, rng,
                             spec.lattice)
    ls = links.for_packing(spec, pk, rng)
    mass = spec.density * spec.thickness * pk.area
    k = ls.stiffness(pk.length)
    faces = jack.notch_faces(pk, spec.jack_length, spec.gauge_particles)
    pairs = jack.jack_pairs(pk.pos, faces)
    # each jack spring as stiff as a lattice link of the same length
    link_area = jack_area = float(ls.area[0])
    jack_len = np.linalg.norm(pk.pos[pairs[:, 1]] - pk.pos[pairs[:, 0]], axis=1)
    K = lattice.stiffness_matrix(pk.pos, np.vstack([pk.links, pairs]),
                                 np.concatenate([k, spec.young * jack_area / jack_len]))
    omega = lattice.max_angular_frequency(K, mass)
    # the material's moduli: the same lattice without the notch cut
    whole = np.vstack([pk.links, pk.cut])
    whole_len = np.linalg.norm(pk.pos[whole[:, 1]] - pk.pos[whole[:, 0]], axis=1)
    young, poisson = lattice.uniaxial_moduli(pk.pos, whole, spec.young * link_area / whole_len,
                                             spec.size, spec.thickness)
    # the stable step with YADE's local damping, which lowers 2/ω by √(1 + damping),
    # and the links' viscosity
    dt = spec.dt_safety * lattice.stable_time_step(omega, spec.damping, spec.viscous_time)
    return Model(spec=spec, packing=pk, links=ls, mass=mass, faces=faces, jack_pairs=pairs,
                 jack_area=jack_area, omega_max=omega, dt=dt,
                 dt_gershgorin=lattice.gershgorin_time_step(K, mass),
                 young=young, poisson=poisson)


def summary(model):
    """The numbers of a model that go into ``run.json``'s ``model``."""
    pk = model.packing
    ls = model.links
    return {"lattice": model.spec.lattice, "particles": len(pk.pos), "links": len(pk.links),
            "links_cut_by_notch": len(pk.cut), "mean_coordination": pk.coordination,
            "mean_link_length_m": float(pk.length.mean()),
            "mean_spacing_m": model.spec.mean_spacing,
            "softening": model.spec.softening, "link_ductility": model.spec.link_ductility,
            "micro_fracture_energy_j_m2": float(np.mean(ls.fracture_energy(pk.length) / ls.area)),
            "link_cross_section_m2": float(model.links.area[0]),
            "link_width_m": float(model.links.area[0] / model.spec.thickness),
            "total_mass_kg": float(model.mass.sum()),
            "omega_max_rad_s": model.omega_max, "dt_s": model.dt,
            "dt_stable_s": lattice.stable_time_step(model.omega_max, model.spec.damping,
                                                    model.spec.viscous_time),
            "dt_stable_undamped_s": 2.0 / model.omega_max,
            "dt_gershgorin_s": model.dt_gershgorin,
            "dt_paper_s": 3.0e-4,
            "lattice_young_pa": model.young, "lattice_poisson": model.poisson,
            "p_wave_speed_m_s": float(lattice.longitudinal_wave_speed(
                model.young, model.poisson, model.spec.density)),
            "jack_particles": [len(model.faces.upper_jack), len(model.faces.lower_jack)],
            "jack_springs": len(model.jack_pairs), "jack_spring_area_m2": model.jack_area,
            "gauge_particles": [len(model.faces.upper_gauge), len(model.faces.lower_gauge)]}
