"""Benchmark: does the elastic plate's contour pass above its complex modes, for other plates?

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 benchmarks/bench_plate_modes.py [--fmax-hz F]

For each plate (thickness, speeds, attenuation) and water column of the
table, at the synthesis's complex frequencies ω + iσ on its frequency grid
(σ = ln(1/0.03)/T_w, windows T_w of 0.2048 and 0.4096 s at 20 kHz: 17.12/s
every 4.88 Hz and 8.56/s, the least damping the synthesis allows, every
2.44 Hz), the zeros of :func:`icefrac_acoustics.plate.dispersion` below the
real k axis are counted by the argument principle (its phase followed
around each region, the samples halved until no step turns by more than
0.5 rad): between the axis and the contour (from k = 0 the corner's ray
Im k = −Re k/2 to the shallow leg's depth ε_s = plate_contour_depth, on
to Re k = complex_mode_reach, then down at 45° to the fluid stack's
depth, 11/r_max = 0.94 rad/m for r_max = 11.75 m or its deepest,
2 rad/m, and on to beyond the integral's end); between the axis and the
corner's ray continued to the reach; and between the axis and the fluid
stack's contour (a 45° corner 0.94 rad/m deep). The zeros within 2ε_s of
the axis are placed (cell winding numbers, then Newton's method): the
one nearest the contour, below 50 Hz (the flexural pole near the corner)
and above, its distance below the contour in units of 1/H, and the
largest Re k H of them.

Then the crack's field (orders 0 and 2, spread over the thickness, 5 m
deep, ranges 1, 6 and 11.75 m) on the contour against one three times
shallower everywhere, 48-node panels and an end at e^{−60}
(tests/acoustics/test_plate.py's check), at the grid frequencies nearest
the plate's thickness resonances nβ/2H, nα/2H (n = 1, 2, 3) and a few
others: the largest error of its largest |G| at each frequency.
"""
import argparse
import time

import matplotlib.path
import numpy as np

from icefrac_acoustics import ElasticLayer, HalfSpace, Layer, Medium
from icefrac_acoustics import plate as plate_module
from icefrac_acoustics import wavenumber
from icefrac_acoustics.plate import ElasticIceSource, dispersion

ALPHA, RHO = 2745.0, 917.0
WRAP = np.log(1.0 / 0.03)  # synthesis: the wrap-around suppressed to 3 %
FS_HZ = 20000.0
WINDOWS = (4096, 8192)  # samples at 20 kHz: 0.2 and 0.4 s windows
RECEIVER_M = 5.0
LOW_HZ = 50.0  # below: the flexural pole near the contour's corner
RANGES_M = np.array([1.0, 6.0, 11.75])
SAND = HalfSpace(1800.0, 1700.0, 0.5)
ROCK = HalfSpace(2600.0, 3500.0, 0.1)
MUD = HalfSpace(1500.0, 1480.0, 1.0)


def shear_for(nu, alpha=ALPHA):
    """β for Poisson's ratio ν at P speed α, m/s."""
    return alpha * np.sqrt((1.0 - 2.0 * nu) / (2.0 * (1.0 - nu)))


def cases():
    """(name, medium): plates 0.3–4 m, Poisson's ratio 0.24–0.42, with and
    without attenuation, over 28.25 m of water on sand, and two other
    water columns."""
    def medium(h, beta=1600.0, alpha=ALPHA, loss=(0.0, 0.0), water_m=None, floor=SAND):
        water_m = 30.0 - h if water_m is None else water_m
        return Medium(ElasticLayer(h, RHO, alpha, beta, *loss), Layer(water_m, 1025.0, 1440.0),
                      floor)
    return [
        ("default 1.75 m, ν 0.24", medium(1.75)),
        ("0.3 m, ν 0.24", medium(0.3)),
        ("0.6 m, ν 0.24", medium(0.6)),
        ("4 m, ν 0.24", medium(4.0)),
        ("1.75 m, ν 0.33", medium(1.75, shear_for(0.33))),
        ("1.75 m, ν 0.42", medium(1.75, shear_for(0.42))),
        ("0.3 m, ν 0.42", medium(0.3, shear_for(0.42))),
        ("4 m, ν 0.42", medium(4.0, shear_for(0.42))),
        ("0.3 m, ν 0.33, 0.3/0.6 dB/λ", medium(0.3, shear_for(0.33), loss=(0.3, 0.6))),
        ("1.75 m, 100 m water, rock", medium(1.75, water_m=100.0, floor=ROCK)),
        ("0.3 m, 8 m water, mud", medium(0.3, water_m=8.0, floor=MUD)),
    ]


def contour_polygon(ice, k_end, fluid_depth, scale=1.0, shallow_only=False):
    """The region between the real axis and the contour, as a closed polygon
    (clockwise from k ≈ 0 along the axis): the shallow leg's depth ε_s
    (times ``scale``) to the reach, then 45° down to ``fluid_depth`` and on
    to ``k_end``; ``shallow_only``: the shallow leg's part, closed at the
    reach by a vertical side."""
    eps = scale * plate_module.plate_contour_depth(ice)
    reach = plate_module.complex_mode_reach(ice)
    turn = max(reach, 2.0 * eps)
    tiny = 1e-4 * eps
    if shallow_only:
        return np.array([tiny, turn, turn - 1j * eps, eps * (2 - 1j), tiny * (2 - 1j)])
    bottom = turn - 1j * eps + max(fluid_depth - eps, 0.0) * (1 - 1j)
    depth = max(fluid_depth, eps)
    end = max(k_end, bottom.real + 1.0)
    return np.array([tiny, end, end - 1j * depth, bottom, turn - 1j * eps, eps * (2 - 1j),
                     tiny * (2 - 1j)])


def fluid_polygon(k_end, depth):
    """The region between the axis and the fluid stack's contour (a 45°
    corner down to ``depth``), as :func:`contour_polygon`."""
    tiny = 1e-6 * depth
    return np.array([tiny, k_end, k_end - 1j * depth, depth * (1 - 1j), tiny * (1 - 1j)])


def _sampled(vertices, step):
    pieces = []
    for a, b in zip(vertices, np.roll(vertices, -1)):
        n = max(2, int(np.ceil(abs(b - a) / step)))
        pieces.append(a + (b - a) * np.arange(n) / n)
    return np.concatenate(pieces + [vertices[:1]])


def zeros_inside(medium, omega, vertices, step, turn=0.5, passes=40):
    """The number of zeros of the dispersion function inside the closed
    polygon (argument principle, samples halved where the phase turns by
    more than ``turn`` rad between neighbours)."""
    k = _sampled(vertices, step)
    d = dispersion(medium, omega, k)
    for _ in range(passes):
        steps = np.angle(d[1:] / d[:-1])
        coarse = np.flatnonzero(np.abs(steps) > turn)
        if coarse.size == 0:
            break
        mid = 0.5 * (k[coarse] + k[coarse + 1])
        k = np.insert(k, coarse + 1, mid)
        d = np.insert(d, coarse + 1, dispersion(medium, omega, mid))
    else:
        raise RuntimeError(f"phase not resolved at {omega} rad/s")
    return -int(np.rint(np.angle(d[1:] / d[:-1]).sum() / (2 * np.pi)))  # clockwise


def locate(medium, omega, vertices, step):
    """The zeros inside a polygon's bounding box: cell winding numbers on a
    grid of ``step``, then Newton's method (the derivative a centred
    difference)."""
    lo_re, hi_re = vertices.real.min(), vertices.real.max()
    lo_im, hi_im = vertices.imag.min(), 0.0
    re = np.linspace(lo_re, hi_re, max(3, int((hi_re - lo_re) / step) + 1))
    im = np.linspace(lo_im, hi_im - 1e-9, max(3, int((hi_im - lo_im) / step) + 1))
    k = re[None, :] + 1j * im[:, None]
    d = dispersion(medium, omega, k)
    # winding of each cell: (i, j) → (i, j+1) → (i+1, j+1) → (i+1, j) → back
    a, b, c, e = d[:-1, :-1], d[:-1, 1:], d[1:, 1:], d[1:, :-1]
    wind = np.rint((np.angle(b / a) + np.angle(c / b) + np.angle(e / c) + np.angle(a / e))
                   / (2 * np.pi)).astype(int)
    found = []
    for i, j in zip(*np.nonzero(wind)):
        z = 0.5 * (k[i, j] + k[i + 1, j + 1])
        h = 1e-6 * step
        for _ in range(30):
            f = dispersion(medium, omega, np.array([z - h, z, z + h]))
            dz = f[1] / ((f[2] - f[0]) / (2 * h))
            z = z - dz
            if abs(dz) < 1e-12 * max(abs(z), 1.0):
                break
        found.append(z)
    return np.array(found)


def _distance(z, polyline):
    """Each point's distance to a polyline."""
    a, b = polyline[:-1, None], polyline[1:, None]
    t = np.clip(((z - a) * np.conj(b - a)).real / np.abs(b - a) ** 2, 0.0, 1.0)
    return np.abs(z - (a + t * (b - a))).min(axis=0)


def mode_census(medium, damping, n_window, fmax_hz):
    """Per plate and damping: the frequencies with zeros between the axis and
    the contour (r_max 11.75 m and ≤ 5.5 m), and, of the zeros within 2ε_s
    of the axis at Re k < 1.5 times the reach (counted, then placed), the
    one nearest the contour (r_max 11.75 m) below ``LOW_HZ`` (the flexural
    pole near the corner) and above: its signed distance in units of 1/H
    (negative: above the contour), frequency and k H; and the largest Re k H
    of those zeros; the frequencies at which the fluid stack's contour
    (r_max 11.75 m) has zeros above it, and at which the corner's ray,
    continued to the reach, has."""
    ice = medium.ice
    h = ice.thickness_m
    eps, reach = plate_module.plate_contour_depth(ice), plate_module.complex_mode_reach(ice)
    freq = np.arange(0.0, fmax_hz + 1e-9, FS_HZ / n_window)
    step = min(0.05 / h, 0.5 / medium.water.thickness_m)
    grid = min(0.02 / h, 0.25 / medium.water.thickness_m)
    crossed = {0.94: [], 2.0: []}
    nearest = [(np.inf, np.nan, np.nan)] * 2
    widest, fluid, above_ray = 0.0, [], []
    # the corner's ray (Im k = −Re k/2) continued to the reach
    ray = contour_polygon(ice, 0.0, 0.0, reach / (2 * eps), shallow_only=True)
    tiny = 1e-4 * eps
    # its left side at 60° below the axis, off the branch cuts that lie on
    # the imaginary axis at ω = iσ
    near = np.array([tiny, 1.5 * reach, 1.5 * reach - 2j * eps, (0.577 - 1j) * 2 * eps,
                     (0.577 - 1j) * tiny])
    for f in freq:
        omega = 2 * np.pi * f + 1j * damping
        k_end = 1.3 * abs(omega) / 1440.0 + 2.0
        polygon = contour_polygon(ice, k_end, 0.94)
        if zeros_inside(medium, omega, contour_polygon(ice, k_end, 2.0), step):
            crossed[2.0].append(f)
            if zeros_inside(medium, omega, polygon, step):
                crossed[0.94].append(f)
        if zeros_inside(medium, omega, ray, step):
            above_ray.append(f)
        if zeros_inside(medium, omega, fluid_polygon(k_end, 0.94), step):
            fluid.append(f)
        if not zeros_inside(medium, omega, near, step):
            continue
        z = locate(medium, omega, near, grid)
        z = z[(z.imag < 0) & (z.imag > -2 * eps) & (-z.imag < np.sqrt(3) * z.real)
              & (z.real < 1.5 * reach)]
        if z.size:
            widest = max(widest, z.real.max() * h)
            contour = np.r_[0.0, polygon[3:][::-1], polygon[2]]  # from k = 0
            path = matplotlib.path.Path(np.c_[polygon.real, polygon.imag])
            above = path.contains_points(np.c_[z.real, z.imag])
            signed = np.where(above, -1.0, 1.0) * _distance(z, contour) * h
            i = int(np.argmin(signed))
            band = int(f >= LOW_HZ)
            if signed[i] < nearest[band][0]:
                nearest[band] = (signed[i], f, z[i] * h)
    return freq.size, crossed, nearest, widest, fluid, above_ray


def resonances(ice, fmax_hz, spacing_hz):
    """0 Hz and the grid frequencies nearest nα/2H, nβ/2H (n = 1, 2, 3), 50,
    700 and 3,000 Hz, up to ``fmax_hz``."""
    alpha, beta, h = ice.p_speed_m_s, ice.s_speed_m_s, ice.thickness_m
    f = [n * c / (2 * h) for c in (alpha, beta) for n in (1, 2, 3)] + [50.0, 700.0, 3000.0]
    f = np.array(sorted(x for x in f if x <= fmax_hz))
    return np.unique(np.concatenate([[0.0], np.rint(f / spacing_hz) * spacing_hz]))


def field_error(medium, freq, damping):
    """The crack's field on the plate's contour against the reference contour:
    the largest error of each frequency's largest |G|."""
    omega = 2 * np.pi * np.asarray(freq, dtype=float) + 1j * damping
    source = ElasticIceSource(medium, "crack")
    saved = (plate_module.plate_contour_depth, plate_module.complex_mode_reach,
             wavenumber._GL_X, wavenumber._GL_W, wavenumber._EVANESCENT_EXPONENT)
    default = wavenumber.WavenumberIntegral(source, omega, [RECEIVER_M], RANGES_M[-1]).direct(
        RECEIVER_M, RANGES_M)
    try:
        plate_module.plate_contour_depth = lambda ice: saved[0](ice) / 3.0
        plate_module.complex_mode_reach = lambda ice: np.inf
        wavenumber._GL_X, wavenumber._GL_W = np.polynomial.legendre.leggauss(48)
        wavenumber._EVANESCENT_EXPONENT = 60.0
        reference = wavenumber.WavenumberIntegral(source, omega, [RECEIVER_M],
                                                  RANGES_M[-1]).direct(RECEIVER_M, RANGES_M)
    finally:
        (plate_module.plate_contour_depth, plate_module.complex_mode_reach,
         wavenumber._GL_X, wavenumber._GL_W, wavenumber._EVANESCENT_EXPONENT) = saved
    scale = np.abs(reference).max(axis=(0, 2))
    return np.abs(default - reference).max(axis=(0, 2)) / scale


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmax-hz", type=float, default=10000.0)
    p.add_argument("--only", help="cases whose name contains this")
    args = p.parse_args()
    print("| plate, water | σ (1/s) | frequencies | crossed at r_max 11.75 m / ≤ 5.5 m | "
          f"zero nearest the contour below {LOW_HZ:.0f} Hz: distance × H, f (Hz), k H | "
          "above | widest Re k H within 2ε_s | ray to the reach: crossed | "
          "fluid stack's contour: crossed | "
          "field error at 0 Hz | above | at (Hz) | CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, medium in cases():
        if args.only and args.only not in name:
            continue
        for n_window in WINDOWS:
            damping = WRAP / (n_window / FS_HZ)
            spacing = FS_HZ / n_window
            t = time.process_time()
            count, crossed, nearest, widest, fluid, above_ray = mode_census(
                medium, damping, n_window, args.fmax_hz)
            flagged = sorted(set(crossed[0.94] + crossed[2.0]))[:6] + [
                x[1] for x in nearest if np.isfinite(x[1])]
            freq = np.unique(np.concatenate([resonances(medium.ice, args.fmax_hz, spacing),
                                             flagged]))
            errors = field_error(medium, freq, damping)
            worst = 1 + int(np.argmax(errors[1:]))  # freq[0] = 0 Hz
            near = " | ".join(f"{d:.2f}, {f:.0f}, {k:.2f}" for d, f, k in nearest)
            print(f"| {name} | {damping:.2f} | {count} | {len(crossed[0.94])} / "
                  f"{len(crossed[2.0])} | {near} | {widest:.2f} | {len(above_ray)} | "
                  f"{len(fluid)} | {errors[0]:.1e} | {errors[worst]:.1e} | {freq[worst]:.0f} | "
                  f"{time.process_time() - t:.0f} |", flush=True)


if __name__ == "__main__":
    main()
