"""icefloe: a notched floating sea-ice floe as a YADE random-particle system.

The modules follow the data flow of a run:

- :mod:`icefloe.spec`      the run's parameters (:class:`FloeSpec`) and their checks
- :mod:`icefloe.packing`   random particles, links within ``Lmax``, the notch cut
- :mod:`icefloe.links`     the paper's link law mapped onto YADE's CPM law
- :mod:`icefloe.lattice`   the linear lattice: stiffness, stable time step, moduli
- :mod:`icefloe.jack`      flat-jack faces, COD gauge and the closed-loop servo
- :mod:`icefloe.model`     all of that for one run, before YADE starts (:class:`Model`)
- :mod:`icefloe.scene`     the model put into YADE: particles, links, jack springs
- :mod:`icefloe.driver`    the jack in the scene: stroke, gauges, work
- :mod:`icefloe.breaklog`  the record of link breaks (``breaks.csv``)
- :mod:`icefloe.loop`      the time loop, and the energy balance at its end
- :mod:`icefloe.energy`    the energy balance's terms (jack work, links, kinetic)
- :mod:`icefloe.crackpath` how closely the breaks follow the symmetry line, and how fast
- :mod:`icefloe.record`    ``run.json`` and ``history.csv``, their one writer
- :mod:`icefloe.stack`     the ice-water-seafloor stack of the run's sound; the hydrophone in it
- :mod:`icefloe.sound`     the hydrophone record, by icefrac_acoustics
- :mod:`icefloe.vtk`       ParaView frames of the particles and the links
- :mod:`icefloe.plots`     figures of the particle system, the cracks and the load
- :mod:`icefloe.scenario`  a whole run, all of the above in order
- :mod:`icefloe.cli`       the scripts' command line: FloeSpec fields as options

Only :mod:`icefloe.scene`, :mod:`icefloe.driver`, :mod:`icefloe.loop`,
:mod:`icefloe.scenario` and the detector of :mod:`icefloe.breaklog` need YADE;
the rest runs under any Python with numpy and icefrac_acoustics.

Reference: Li and Bažant, "Acoustic emissions in fracturing sea ice plate simulated
by particle system", J. Eng. Mech. 1998 (cited below as "the paper").
"""
__version__ = "0.1.0"
