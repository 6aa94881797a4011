"""One CPM link pulled to rupture and another pushed past the compression cap.

Run by test_onelink.py as ``yade -n -x yade_onelink.py OUT.json BREAKS.csv``.
Particles 0-1 form the pulled link (1 moves at constant +x velocity), 2-3 the
pushed one (3 moves at constant −x velocity).  Writes, per step, the links'
strains and forces as YADE computed them, and the break log.
"""
import json
import sys

import numpy as np
from yade import O

from icefloe import breaklog, links, scene
from icefloe.spec import FloeSpec

out_json, breaks_csv = sys.argv[1], sys.argv[2]
spec = FloeSpec(damping=0.0)
length = 1.0
pos = np.array([[0.0, 0.0], [length, 0.0], [0.0, 10.0], [length, 10.0]])
pairs = np.array([[0, 1], [2, 3]])
ft = np.array([spec.strength, spec.strength])
ls = links.LinkSet(area=np.array([1.0, 1.0]), strength=ft, eps_peak=ft / spec.young,
                   eps_break=spec.ductility * ft / spec.young, young=spec.young)
dt = 1.0e-4
scene.build_scene(O, pos, pairs, np.full(4, 1000.0), ls, spec, dt)
# Steps of 1/300 of the breaking strain: the pulled link breaks in step ~360.
speed = ls.eps_break[0] * length / 300.0 / dt
for b, v in ((O.bodies[0], 0.0), (O.bodies[1], speed), (O.bodies[2], 0.0), (O.bodies[3], -speed)):
    b.state.blockedDOFs = "xyzXYZ"
    b.state.vel = (v, 0.0, 0.0)
log = breaklog.BreakLog(breaks_csv)
detector = breaklog.BreakDetector(O, pairs, np.array([length, length]),
                                  ls.fracture_energy(np.array([length, length])),
                                  (0.0, 5.0), log)
rec = {"iter": [], "pull_eps": [], "pull_force": [], "push_eps": [], "push_force": [],
       "pull_real": [], "n_real": []}
for n in range(3000):
    it = O.iter
    O.step()
    detector.check()
    pull, push = O.interactions[0, 1], O.interactions[2, 3]
    rec["iter"].append(it)
    rec["pull_real"].append(bool(pull.isReal))
    rec["n_real"].append(O.interactions.countReal())
    # the strain the law saw in this step: positions at its start
    rec["pull_eps"].append((O.bodies[1].state.pos[0] - speed * dt - length) / length)
    rec["pull_force"].append(pull.phys.Fn if pull.isReal else 0.0)
    rec["push_eps"].append(push.phys.epsN)
    rec["push_force"].append(push.phys.Fn)
log.close()
rec.update({"area": 1.0, "strength": spec.strength, "young": spec.young,
            "ductility": spec.ductility, "compression": spec.compression,
            "length": length, "energy": float(ls.fracture_energy(np.array([length]))[0])})
with open(out_json, "w") as f:
    json.dump(rec, f)
