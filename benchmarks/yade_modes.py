"""Free vibration of the 30 m floe's lowest and highest modes in YADE (for bench_damping.py).

    yade -n -x benchmarks/yade_modes.py OUT_JSON [floe options, e.g. --damping 0.2]

The un-notched, unloaded floe of the given options is set vibrating in one
mode at a time: its lowest elastic mode (the free plate's, rigid motions left
out) and its highest (the lattice's fastest particle mode, as the power
iteration finds it).  The modal coordinate ``q = φᵀ M (x − x₀)`` is recorded
every step; the damping ratio comes from the decay of its successive peaks,
``ξ = ln(q_k / q_{k+1}) / √(4π² + ln²)``, averaged over the first cycles.
"""
import json
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from yade import O

from icefloe import cli, lattice, links, packing, scene


def modes(pos, pairs, k, mass):
    """Lowest elastic and highest mode shapes, mass-normalised (2N,), and ω (rad/s)."""
    K = lattice.stiffness_matrix(pos, pairs, k)
    m2 = np.repeat(mass, 2)
    s = sp.diags(1 / np.sqrt(m2))
    A = (s @ K @ s).tocsc()
    low_w, low_v = spla.eigsh(A, k=6, sigma=-1.0, which="LM")   # 3 rigid + the first elastic
    order = np.argsort(low_w)
    lam, v = low_w[order][3], low_v[:, order][:, 3]
    hi_w, hi_v = spla.eigsh(A, k=1, which="LA")
    shapes = [(np.sqrt(lam), v / np.sqrt(m2)), (np.sqrt(hi_w[0]), hi_v[:, 0] / np.sqrt(m2))]
    return [(w, phi / np.sqrt(phi @ (m2 * phi))) for w, phi in shapes]


def ring(spec, pk, ls, mass, dt, omega, phi, cycles):
    scene.build_scene(O, pk.pos, pk.links, mass, ls, spec, dt)
    n = len(pk.pos)
    amp = 1e-6 / np.abs(phi).max()
    shape = phi.reshape(n, 2)
    for i in range(n):
        st = O.bodies[i].state
        st.pos = (pk.pos[i, 0] + amp * shape[i, 0], pk.pos[i, 1] + amp * shape[i, 1], 0.0)
    steps = int(cycles * 2 * np.pi / omega / dt) + 2
    m2w = np.repeat(mass, 2) * phi
    q = []
    for _ in range(steps):
        O.step()
        x = np.array([tuple(O.bodies[i].state.pos)[:2] for i in range(n)]).ravel()
        q.append(float(m2w @ (x - pk.pos.ravel())))
    q = np.array(q)
    peaks = [q[i] for i in range(1, len(q) - 1) if q[i] > q[i - 1] and q[i] >= q[i + 1] and q[i] > 0]
    dec = [np.log(a / b) for a, b in zip(peaks, peaks[1:]) if b > 0]
    xi = [d / np.sqrt(4 * np.pi**2 + d * d) for d in dec]
    return {"omega_rad_s": float(omega), "frequency_hz": float(omega / (2 * np.pi)),
            "damping_ratio": float(np.median(xi)) if xi else None, "cycles_seen": len(peaks),
            "steps_per_period": float(2 * np.pi / omega / dt)}


out = sys.argv[1]
spec = cli.spec_from_args(sys.argv[2:] + ["--out", "/tmp/modes-unused"], {})
rng = np.random.default_rng(spec.seed)
pk = packing.square_floe(spec.size, 0.0, spec.particles, spec.lmin, spec.lmax, rng, spec.lattice)
ls = links.for_packing(spec, pk, rng)
mass = spec.density * spec.thickness * pk.area
(w_low, phi_low), (w_high, phi_high) = modes(pk.pos, pk.links, ls.stiffness(pk.length), mass)
dt = spec.dt_safety * lattice.stable_time_step(w_high, spec.damping, spec.viscous_time)
result = {"damping": spec.damping, "viscous_time_s": spec.viscous_time, "dt_s": dt,
          "lowest": ring(spec, pk, ls, mass, dt, w_low, phi_low, 6),
          "highest": ring(spec, pk, ls, mass, dt, w_high, phi_high, 12)}
with open(out, "w") as f:
    json.dump(result, f, indent=2)
