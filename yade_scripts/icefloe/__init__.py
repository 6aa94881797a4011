"""icefloe: a notched floating sea-ice floe as a YADE random-particle system.

The modules follow the data flow of a run:

- :mod:`icefloe.spec`      the run's parameters (:class:`FloeSpec`) and their checks
- :mod:`icefloe.packing`   random particles, links within ``Lmax``, the notch cut
- :mod:`icefloe.links`     the paper's link law mapped onto YADE's CPM law
- :mod:`icefloe.lattice`   the linear lattice: stiffness, stable time step, moduli
- :mod:`icefloe.jack`      flat-jack faces, COD gauge and the closed-loop servo
- :mod:`icefloe.breaklog`  the record of link breaks (``breaks.csv``)
- :mod:`icefloe.crackpath` how closely the breaks follow the symmetry line, and how fast
- :mod:`icefloe.energy`    the energy balance's terms (jack work, links, kinetic)
- :mod:`icefloe.vtk`       ParaView frames of the particles and the links
- :mod:`icefloe.scenario`  the YADE scene, its time loop and a run's outputs
- :mod:`icefloe.plots`     figures of the particle system, the cracks and the load
- :mod:`icefloe.cli`       the scripts' command line: FloeSpec fields as options

Only :mod:`icefloe.scenario` and the YADE-facing parts of :mod:`icefloe.breaklog`
and :mod:`icefloe.jack` need YADE; the rest runs under any Python with numpy.

Reference: Li and Bažant, "Acoustic emissions in fracturing sea ice plate simulated
by particle system", J. Eng. Mech. 1998 (cited below as "the paper").
"""
__version__ = "0.1.0"
