"""Synthesis benchmark: 1,000 random crack jumps, 12 s at 20 kHz, exact model.

Times, in one run and on one thread, the record of

- one hydrophone (the paper's: 1.75 m off the floe's edge, 5 m deep);
- eight at its site (strings 2 m apart, no farther from the floe), at five
  depths (3, 5, 8, 12 and 20 m), the paper's first;
- 32 at its site: four strings of eight, 3 to 27 m deep;
- eight on a ring about the floe's centre through the paper's hydrophone, at
  the same five depths: up to 32 m from a jump, where the one hydrophone
  hears them from at most 22 m (the contour, the quadrature and the range
  grid all grow with the largest range);
- a reference: 100 forward and inverse numpy FFTs of 2^18 samples,

each timed as this process's CPU time (everything runs on one thread; on a
shared machine the wall time measures the other users too), the fastest of
``--repeat`` alternating runs, and prints each as a ratio to the one
hydrophone (and that to the reference), the split of each call (kernel and tables, then the per-jump
synthesis), and how far channel 0 of the arrays is from the one-hydrophone
record. ``--ice elastic`` times the elastic plate (the jumps as cracks),
``--ice both`` each stack and the elastic record's time over the fluid's.
``--profile`` adds cProfile's top lines for the one-hydrophone call;
``--naive`` the time of one full-length transform per jump, from a few
jumps, scaled to all. Pinned to one thread, as on one core.

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 benchmarks/bench_synthesis.py [--ice fluid|elastic|both] [--profile] [--naive]
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import cProfile  # noqa: E402
import io  # noqa: E402
import pstats  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from icefrac_acoustics import Medium, synthesize  # noqa: E402
from icefrac_acoustics.green import TransferFunction  # noqa: E402
from icefrac_acoustics.source import jump_spectrum  # noqa: E402

FS, DURATION, N_JUMPS, NAIVE_SUBSET = 20000.0, 12.0, 1000, 5
CENTRE, RADIUS = 15.0, 16.75
HYDROPHONE = (CENTRE + RADIUS, CENTRE, 5.0)
# At the paper's site (no farther from the floe than its hydrophone): strings
# of hydrophones 2 m apart, the paper's first.
_STRINGS = [(31.75, 15.0), (29.75, 13.0), (29.75, 17.0), (31.75, 13.0)]
SITE_EIGHT = np.array([(31.75, 15.0, z) for z in (5.0, 3.0, 8.0, 12.0, 20.0)]
                      + [(29.75, 13.0, 5.0), (29.75, 17.0, 3.0), (29.75, 15.0, 8.0)])
SITE_32 = np.array([(x, y, z) for x, y in _STRINGS
                    for z in (5.0, 3.0, 8.0, 12.0, 16.0, 20.0, 24.0, 27.0)])
# Around the floe: a ring through the paper's hydrophone, up to 32 m from a jump.
_AZIMUTH = np.arange(8) * np.pi / 4
RING = np.column_stack([CENTRE + RADIUS * np.cos(_AZIMUTH), CENTRE + RADIUS * np.sin(_AZIMUTH),
                        [5.0, 3.0, 8.0, 12.0, 20.0, 5.0, 3.0, 8.0]])
ARRAYS = {"one hydrophone": HYDROPHONE, "8 at the site, 5 depths": SITE_EIGHT,
          "32 at the site, 8 depths": SITE_32, "8 around the floe, 5 depths": RING}


def random_jumps(n, seed=1):
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, n)
    return {"t_s": np.sort(rng.uniform(0.0, DURATION - 0.3, n)), "iter": np.arange(n),
            "id1": np.arange(n), "id2": np.arange(n) + 1,
            "x_m": rng.uniform(10.0, 30.0, n), "y_m": 15.0 + rng.normal(0.0, 1.0, n),
            "length_m": rng.uniform(0.75, 1.5, n), "nx": np.cos(angle), "ny": np.sin(angle),
            "opening_m": rng.uniform(0.8e-4, 1.6e-4, n), "energy_j": np.ones(n)}


def naive(events, medium, n):
    """One full-record spectrum and one full-length inverse FFT per jump."""
    n_samples = int(DURATION * FS)
    freq = np.fft.rfftfreq(n_samples, 1 / FS)[1:]
    omega = 2 * np.pi * freq
    r = np.hypot(HYDROPHONE[0] - events["x_m"][:n], HYDROPHONE[1] - events["y_m"][:n])
    field = TransferFunction(medium, freq, 0.875, HYDROPHONE[2], max_range_m=r.max())
    record = np.zeros(n_samples)
    for i in range(n):
        spec = (field(r[i:i + 1])[:, 0] * jump_spectrum(omega, events["length_m"][i],
                                                        events["opening_m"][i], 1.0, medium)
                * np.exp(1j * omega * events["t_s"][i]))
        record += np.fft.irfft(np.concatenate([[0], np.conj(spec)]), n_samples) * FS
    return record


def fft_reference():
    """100 forward and inverse numpy FFTs of 2^18 samples, s."""
    x = np.random.default_rng(0).normal(size=1 << 18)
    start = time.process_time()
    for _ in range(100):
        x = np.fft.irfft(np.fft.rfft(x), x.size)
    return time.process_time() - start


def timed_synthesis(events, medium, hydrophones):
    start = time.process_time()
    rec = synthesize(events, medium, hydrophones, fs_hz=FS, duration_s=DURATION, progress=False)
    return time.process_time() - start, rec


def profile_lines(events, medium, lines=12):
    profile = cProfile.Profile()
    profile.enable()
    synthesize(events, medium, HYDROPHONE, fs_hz=FS, duration_s=DURATION, progress=False)
    profile.disable()
    out = io.StringIO()
    pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(lines)
    return out.getvalue()


def report(ice, runs, reference):
    """Print one stack's times; return the best (seconds, record) of each array."""
    best = {name: min(r, key=lambda run: run[0]) for name, r in runs.items()}
    one_s, one = best["one hydrophone"]
    print(f"{N_JUMPS} jumps, {DURATION} s at {FS:g} Hz, window {one.meta['window_s']} s, "
          f"model exact, {ice} ice, one thread")
    for name, (seconds, record) in best.items():
        timings = record.meta["timings_s"]
        evaluation = sorted(set(record.meta["field_evaluation"].values()))
        print(f"  {name}: {seconds:6.2f} s = {seconds / one_s:4.2f} x one hydrophone "
              f"(runs {', '.join(f'{t:.2f}' for t, _ in runs[name])}); kernel and tables "
              f"{timings['transfer_function']:.2f} s, synthesis {timings['synthesis']:.2f} s; "
              f"field {', '.join(evaluation)}")
        if record.p_pa.ndim == 2:
            error = np.abs(record.p_pa[0] - one.p_pa).max() / np.abs(one.p_pa).max()
            print(f"    channel 0 against the one-hydrophone record: {error:.1e} of its peak")
    print(f"  one hydrophone / reference: {one_s / reference:.2f}")
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ice", choices=("fluid", "elastic", "both"), default="fluid",
                        help="the stack's ice (both: each, and their ratio; default fluid)")
    parser.add_argument("--repeat", type=int, default=3, help="alternating runs of each")
    parser.add_argument("--profile", action="store_true", help="cProfile the one hydrophone")
    parser.add_argument("--naive", action="store_true", help="time the naive way too")
    args = parser.parse_args(argv)
    ices = ("fluid", "elastic") if args.ice == "both" else (args.ice,)
    media = {ice: Medium.default(ice=ice) for ice in ices}
    events = random_jumps(N_JUMPS)
    # the compiled loops are compiled (or loaded from numba's cache) on first use
    for medium in media.values():
        synthesize(random_jumps(3), medium, HYDROPHONE, fs_hz=FS, duration_s=DURATION,
                   progress=False)
    runs = {ice: {name: [] for name in ARRAYS} for ice in ices}
    reference = []
    for _ in range(args.repeat):
        reference.append(fft_reference())
        for name, xyz in ARRAYS.items():
            for ice, medium in media.items():
                runs[ice][name].append(timed_synthesis(events, medium, xyz))
    print(f"reference, 100 forward + inverse FFTs of 2^18: {min(reference):6.2f} s "
          f"(runs {', '.join(f'{t:.2f}' for t in reference)})")
    best = {ice: report(ice, runs[ice], min(reference)) for ice in ices}
    if len(ices) == 2:
        print("elastic / fluid, the same record:")
        for name in ARRAYS:
            print(f"  {name}: {best['elastic'][name][0] / best['fluid'][name][0]:.2f}")
    medium = media[ices[0]]
    if args.naive:
        start = time.process_time()
        naive(events, medium, NAIVE_SUBSET)
        naive_all = (time.process_time() - start) * N_JUMPS / NAIVE_SUBSET
        one_s = best[ices[0]]["one hydrophone"][0]
        print(f"  naive, one full-length transform per jump (from {NAIVE_SUBSET} jumps, "
              f"scaled): {naive_all:7.1f} s = {naive_all / one_s:.0f} x the one-hydrophone call")
    if args.profile:
        for ice, medium in media.items():
            print(f"cProfile of the one-hydrophone call, {ice} ice:")
            print(profile_lines(events, medium))


if __name__ == "__main__":
    main()
