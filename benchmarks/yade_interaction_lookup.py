"""What a look-up of a link's interaction keeps of the process's memory, on the 30 m floe.

    yade -n -x benchmarks/yade_interaction_lookup.py [SCANS]

The break detector scans every link when a break may have happened.  Four
ways of scanning the default 30 m floe's links (13,649), SCANS times each
(default 50), the resident memory (``/proc/self/statm``) read before and
after: ``O.interactions[i, j].isReal`` with the ids made afresh from the
numpy link table at each look-up (as the detector once did), the same with
one list of ids made once, ``O.interactions.has(i, j)``, and ``isReal`` of
interactions looked up once and kept (as the detector does now).  Printed
per way: the growth per scan and per look-up, the time per scan; then how
many references to an id ten look-ups leave behind.
"""
import sys
import tempfile
import time

from yade import O

from icefloe import scene
from icefloe.model import prepare
from icefloe.spec import FloeSpec

scans = int(sys.argv[1]) if len(sys.argv) > 1 else 50
spec = FloeSpec(out=tempfile.mkdtemp(prefix="yade_lookup_"), acoustics=False).check()
model = prepare(spec)
scene.build_scene(O, model.packing.pos, model.packing.links, model.mass, model.links, spec,
                  model.dt, model.jack_pairs, model.jack_area)
links = model.packing.links
pairs = [(int(i), int(j)) for i, j in links]
interactions = O.interactions
kept = [interactions[i, j] for i, j in pairs]


def resident_mib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


ways = {"[i, j], fresh ids": lambda: [interactions[int(i), int(j)].isReal for i, j in links],
        "[i, j], ids made once": lambda: [interactions[i, j].isReal for i, j in pairs],
        "has(i, j), fresh ids": lambda: [interactions.has(int(i), int(j)) for i, j in links],
        "kept interaction's isReal": lambda: [inter.isReal for inter in kept]}
print(f"{len(pairs)} links, {scans} scans each way:")
for name, scan in ways.items():
    before, t0 = resident_mib(), time.perf_counter()
    for _ in range(scans):
        scan()
    seconds, grown = (time.perf_counter() - t0) / scans, (resident_mib() - before) / scans
    print(f"  {name:26s} {grown:6.3f} MiB per scan, {grown * 2**20 / len(pairs):5.1f} bytes "
          f"per look-up kept, {1e3 * seconds:6.2f} ms per scan")
i, j = int(str(pairs[0][0])), int(str(pairs[0][1]))
before = sys.getrefcount(i)
for _ in range(10):
    interactions[i, j]
after_get = sys.getrefcount(i)
for _ in range(10):
    interactions.has(i, j)
print(f"references to an id left by 10 look-ups: O.interactions[i, j] {after_get - before}, "
      f"has(i, j) {sys.getrefcount(i) - after_get}")
