"""The linear lattice: stiffness matrix, stable time step, elastic moduli.

The undamaged particle system is a truss (the paper: "in effect equivalent to a
truss") of links with axial stiffness ``k = E A / l``.  Its 2N x 2N stiffness
matrix gives

- the stable explicit step: central differences (the paper's eq. 1, YADE's
  leap-frog) are stable for ``Δt < 2/ω_max``, ``ω_max²`` the largest eigenvalue
  of ``M⁻¹K``, found here by power iteration; YADE's local damping lowers
  that limit by ``√(1 + damping)`` (:func:`stable_time_step`);
- the macroscopic Young's modulus and Poisson's ratio by a static virtual test.
"""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def stiffness_matrix(pos, links, k):
    """Sparse 2N x 2N stiffness of a truss of links ``links`` with stiffness ``k``.

    Degrees of freedom ordered (u0x, u0y, u1x, u1y, ...).
    """
    n = len(pos)
    d = pos[links[:, 1]] - pos[links[:, 0]]
    e = d / np.linalg.norm(d, axis=1)[:, None]
    rows, cols, vals = [], [], []
    for a in range(2):
        for b in range(2):
            kab = k * e[:, a] * e[:, b]
            for (p, q, s) in ((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0)):
                rows.append(2 * links[:, p] + a)
                cols.append(2 * links[:, q] + b)
                vals.append(s * kab)
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(2 * n, 2 * n))


def max_angular_frequency(K, mass, iterations=3000, rtol=1e-6, seed=0):
    """Largest ω (rad/s) of the lumped-mass system ``M ü + K u = 0``.

    Power iteration on the symmetric ``M^-½ K M^-½``.  The Rayleigh quotient
    approaches ``ω_max²`` from below; iteration stops when it changes by less than
    ``rtol`` over 50 steps.  Unlike a Gershgorin row-sum bound, which the
    lumped truss overestimates about fourfold, this is the true limit.
    """
    m2 = np.repeat(mass, 2)
    s = 1.0 / np.sqrt(m2)
    A = sp.diags(s) @ K @ sp.diags(s)
    v = np.random.default_rng(seed).standard_normal(A.shape[0])
    v /= np.linalg.norm(v)
    lam = old = 0.0
    for i in range(iterations):
        w = A @ v
        lam = float(v @ w)
        v = w / np.linalg.norm(w)
        if i % 50 == 49:
            if abs(lam - old) <= rtol * lam:
                break
            old = lam
    return np.sqrt(lam)


def stable_time_step(omega, damping, viscous_time=0.0):
    """The largest stable leap-frog step with YADE's local damping and link viscosity, s.

    NewtonIntegrator's (second-order) Cundall damping multiplies each
    acceleration component by ``1 − λ sign(a·v)``: by ``1 + λ`` in the half of
    each cycle where the force opposes the motion.  The highest mode then sees
    a stiffness up to ``(1 + λ) ω_max²`` and central differences stay stable
    only for ``Δt < 2 / (ω_max √(1 + λ))``, not ``2/ω_max`` (one oscillator
    under YADE's rule: unstable from 0.915 x 2/ω at λ = 0.2, 0.747 x at λ = 0.8;
    tests/yade/test_timestep.py checks it on the lattice).

    Viscous links (``viscous_time`` τ = η/E) damp the highest mode by
    ``ξ = ω_max τ / 2``; YADE's dashpots act on the half-step velocity before
    the step, and that leap-frog is stable for ``Δt < (2/ω)(√(1 + ξ²) − ξ)``
    (its amplification matrix' eigenvalues).  With both, ω and ξ are taken up
    by the local damping's ``√(1 + λ)``.
    """
    w = omega * np.sqrt(1.0 + damping)
    xi = 0.5 * w * viscous_time
    return 2.0 / w * (np.sqrt(1.0 + xi * xi) - xi)


def gershgorin_time_step(K, mass):
    """The cruder bound ``2/ω`` with ``ω² ≤ max_i Σ_j |K_ij| / m_i`` (for comparison), s."""
    rowsum = np.asarray(abs(K).sum(axis=1)).ravel() / np.repeat(mass, 2)
    return 2.0 / np.sqrt(rowsum.max())


def uniaxial_moduli(pos, links, k, size, thickness, band=None):
    """Young's modulus (Pa) and Poisson's ratio of a square lattice in plane stress.

    Virtual test: particles in a band of width ``band`` (default: the longest
    link, so a band particle's links reach the gauge region) along the
    left edge have ``ux = 0``, those along the right edge ``ux = δ``, all else free
    (one particle also has ``uy = 0`` against rigid sliding).  Stress = reaction /
    (L H); strains from least-squares fits of ``ux(x)`` and ``uy(y)`` over the
    particles away from the bands, so the bands' stiffening does not enter.
    """
    n = len(pos)
    if band is None:
        band = float(np.max(np.linalg.norm(pos[links[:, 1]] - pos[links[:, 0]], axis=1)))
    K = stiffness_matrix(pos, links, k).tocsr()
    delta = 1e-4 * size
    left = pos[:, 0] < band
    right = pos[:, 0] > size - band
    fixed = np.zeros(2 * n, bool)
    fixed[2 * np.flatnonzero(left | right)] = True
    pin = np.flatnonzero(left)[np.argmin(np.abs(pos[left, 1] - size / 2))]
    fixed[2 * pin + 1] = True
    u = np.zeros(2 * n)
    u[2 * np.flatnonzero(right)] = delta
    free = ~fixed
    rhs = -K[free][:, fixed] @ u[fixed]
    u[free] = spla.spsolve(K[free][:, free].tocsc(), rhs)
    f = K @ u
    force = f[2 * np.flatnonzero(right)].sum()
    inner = (pos[:, 0] > 2 * band) & (pos[:, 0] < size - 2 * band)
    eps_x = np.polyfit(pos[inner, 0], u[2 * np.flatnonzero(inner)], 1)[0]
    eps_y = np.polyfit(pos[inner, 1], u[2 * np.flatnonzero(inner) + 1], 1)[0]
    young = force / (size * thickness) / eps_x
    return young, -eps_y / eps_x


def directional_stiffness(pos, links, k, size, thickness, angle, band=None):
    """The lattice's stiffness ``C_nnnn`` (Pa) along the direction at ``angle`` (rad).

    Virtual test on one packing, turned by nothing: every particle within
    ``band`` (default: the longest link) of an edge is moved by the uniform
    uniaxial strain ``ε n⊗n`` (``n`` at ``angle``), the others relax; the
    stress averaged over the links in the middle (away from the moved band)
    gives ``n·σ·n / ε``.  An isotropic material has the same value at every
    angle (λ + 2μ); a mesh-biased one does not.
    """
    n_pts = len(pos)
    d = pos[links[:, 1]] - pos[links[:, 0]]
    length = np.linalg.norm(d, axis=1)
    if band is None:
        band = float(length.max())
    K = stiffness_matrix(pos, links, k).tocsr()
    nvec = np.array([np.cos(angle), np.sin(angle)])
    eps = 1e-5
    edge = np.any((pos < band) | (pos > size - band), axis=1)
    fixed = np.repeat(edge, 2)
    u = np.zeros(2 * n_pts)
    u[fixed] = (eps * (pos[edge] @ nvec)[:, None] * nvec).ravel()
    free = ~fixed
    u[free] = spla.spsolve(K[free][:, free].tocsc(), -K[free][:, fixed] @ u[fixed])
    e = d / length[:, None]
    du = u.reshape(-1, 2)[links[:, 1]] - u.reshape(-1, 2)[links[:, 0]]
    force = k * np.einsum("ij,ij->i", du, e)
    mid = 0.5 * (pos[links[:, 0]] + pos[links[:, 1]])
    inner = np.all((mid > 2 * band) & (mid < size - 2 * band), axis=1)
    area = (size - 4 * band)**2
    sigma_nn = np.sum(force[inner] * length[inner] * (e[inner] @ nvec)**2) / (area * thickness)
    return sigma_nn / eps


def longitudinal_wave_speed(young, poisson, density):
    """Plane-stress P-wave speed √(E / (ρ (1 − ν²))) of the lattice as a plate, m/s."""
    return np.sqrt(young / (density * (1.0 - poisson**2)))


def static_displacements(K, f, pinned):
    """Solve ``K u = f`` with the degrees of freedom ``pinned`` (indices) held at 0."""
    free = np.ones(K.shape[0], bool)
    free[pinned] = False
    K = K.tocsr()
    u = np.zeros(K.shape[0])
    u[free] = spla.spsolve(K[free][:, free].tocsc(), f[free])
    return u


def particle_stresses(pos, links, k, u, area, thickness):
    """Plane stress tensor at each particle (N, 2, 2), Pa, from displacements ``u``.

    Each link's force ``F`` contributes ``F l n⊗n`` shared equally by its two
    particles, divided by the particle's volume ``area · thickness`` (the
    standard discrete average σ = (1/V) Σ f ⊗ l).
    """
    d = pos[links[:, 1]] - pos[links[:, 0]]
    length = np.linalg.norm(d, axis=1)
    n = d / length[:, None]
    du = u.reshape(-1, 2)[links[:, 1]] - u.reshape(-1, 2)[links[:, 0]]
    force = k * np.einsum("ij,ij->i", du, n)
    contrib = 0.5 * (force * length)[:, None, None] * np.einsum("ij,ik->ijk", n, n)
    S = np.zeros((len(pos), 2, 2))
    for end in (0, 1):
        np.add.at(S, links[:, end], contrib)
    return S / (area * thickness)[:, None, None]
