"""ParaView frames of a run: particles and links, intact or broken (``--vtk SECONDS``).

Each frame is a legacy-format VTK polydata file, ``vtk/frame_NNNNN.vtk``:

- points: the particle centres at the frame's time (m), z = 0, with point
  data ``displacement_m`` and ``velocity_m_s`` (3-vectors);
- lines: every link of the packing, with cell data ``broken`` (0 or 1) and
  ``break_time_s`` (the time it broke, -1 while intact).

``vtk/frames.pvd`` lists the frames with their simulated times, so ParaView
plays them at the record's own clock: File > Open ``frames.pvd``, Apply, then
colour the lines by ``broken`` or ``break_time_s`` (a Threshold on ``broken``
shows the crack alone).  Pure Python and numpy: nothing of YADE here.
"""
import os

import numpy as np


def write_frame(path, pos, displacement, velocity, links, break_time):
    """One frame: ``pos``, ``displacement``, ``velocity`` (N, 2), m and m/s;
    ``links`` (M, 2) particle indices; ``break_time`` (M,) s, NaN while intact."""
    n, m = len(pos), len(links)
    broken = np.isfinite(break_time)
    with open(path, "w") as f:
        f.write("# vtk DataFile Version 3.0\nicefloe particles and links\nASCII\n"
                "DATASET POLYDATA\n")
        f.write(f"POINTS {n} double\n")
        np.savetxt(f, np.column_stack([pos, np.zeros(n)]), fmt="%.9g")
        f.write(f"LINES {m} {3 * m}\n")
        np.savetxt(f, np.column_stack([np.full(m, 2), links]), fmt="%d")
        f.write(f"POINT_DATA {n}\nVECTORS displacement_m double\n")
        np.savetxt(f, np.column_stack([displacement, np.zeros(n)]), fmt="%.9g")
        f.write("VECTORS velocity_m_s double\n")
        np.savetxt(f, np.column_stack([velocity, np.zeros(n)]), fmt="%.9g")
        f.write(f"CELL_DATA {m}\nSCALARS broken int 1\nLOOKUP_TABLE default\n")
        np.savetxt(f, broken.astype(int), fmt="%d")
        f.write("SCALARS break_time_s double 1\nLOOKUP_TABLE default\n")
        np.savetxt(f, np.where(broken, break_time, -1.0), fmt="%.9g")


def write_collection(path, frames):
    """``frames.pvd``: the (time s, file name) pairs, for ParaView's time axis."""
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                "  <Collection>\n")
        for t, name in frames:
            f.write(f'    <DataSet timestep="{t!r}" file="{os.path.basename(name)}"/>\n')
        f.write("  </Collection>\n</VTKFile>\n")


class Recorder:
    """Writes a frame every ``every_s`` of simulated time into ``folder``."""

    def __init__(self, folder, every_s, pos0, links):
        os.makedirs(folder, exist_ok=True)
        self.folder, self.every_s = folder, every_s
        self.pos0, self.links = np.asarray(pos0, float), links
        self.next_t = 0.0
        self.frames = []

    def due(self, t):
        return t >= self.next_t

    def write(self, t, pos, velocity, break_time):
        """A frame at time ``t`` (s) from the particles' ``pos`` and ``velocity`` (N, 2)."""
        name = os.path.join(self.folder, f"frame_{len(self.frames):05d}.vtk")
        write_frame(name, pos, pos - self.pos0, velocity, self.links, break_time)
        self.frames.append((t, name))
        write_collection(os.path.join(self.folder, "frames.pvd"), self.frames)
        self.next_t += self.every_s * np.ceil((t - self.next_t) / self.every_s + 1e-9)
