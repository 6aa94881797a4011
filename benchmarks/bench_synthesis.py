"""Synthesis benchmark: 1,000 random crack jumps, 12 s at 20 kHz, exact model.

Prints the wall time of the transfer function (the wavenumber kernel, once
per hydrophone depth, and the range grid when one is used) and of the
synthesis (fields at each jump's range, source spectra, batched FFTs,
overlap-add) for one hydrophone and for an array of eight around the floe
(a ring of radius 18 m about its centre, 5 m deep, the paper's hydrophone
among them), the array's time as a ratio to the one hydrophone's (each the
faster of two alternating runs, as the machine may be shared), and, in the
same run, the time of the naive way (one full-length transform per jump) on
a subset, scaled to all jumps, as a ratio. Pinned to one thread, as on one core.

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 benchmarks/bench_synthesis.py
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

from icefrac_acoustics import Medium, synthesize  # noqa: E402
from icefrac_acoustics.green import TransferFunction  # noqa: E402
from icefrac_acoustics.source import jump_spectrum  # noqa: E402

FS, DURATION, N_JUMPS, NAIVE_SUBSET = 20000.0, 12.0, 1000, 20
HYDROPHONE = (31.75, 15.0, 5.0)
RING = np.column_stack([15.0 + 18.0 * np.cos(np.arange(8) * np.pi / 4),
                        15.0 + 18.0 * np.sin(np.arange(8) * np.pi / 4), np.full(8, 5.0)])
RING[0] = HYDROPHONE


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


def timed_synthesis(events, medium, hydrophones):
    start = time.perf_counter()
    rec = synthesize(events, medium, hydrophones, fs_hz=FS, duration_s=DURATION, progress=False)
    return time.perf_counter() - start, rec


def main():
    medium = Medium.default()
    events = random_jumps(N_JUMPS)
    runs = {"one": [], "eight": []}
    for name in ("one", "eight", "one", "eight"):
        runs[name].append(timed_synthesis(events, medium,
                                          HYDROPHONE if name == "one" else RING))
    (total, rec), (total8, rec8) = (min(runs[name], key=lambda run: run[0])
                                    for name in ("one", "eight"))
    start = time.perf_counter()
    naive(events, medium, NAIVE_SUBSET)
    naive_all = (time.perf_counter() - start) * N_JUMPS / NAIVE_SUBSET
    print(f"{N_JUMPS} jumps, {DURATION} s at {FS:g} Hz, window {rec.meta['window_s']} s, "
          f"model exact, one thread")
    for label, (seconds, record) in (("one hydrophone", (total, rec)),
                                     ("eight hydrophones", (total8, rec8))):
        timings = record.meta["timings_s"]
        print(f"  {label}: field {record.meta['field_evaluation']}")
        print(f"    transfer function (kernel, grid):  {timings['transfer_function']:7.2f} s")
        print(f"    synthesis (fields, sources, FFT):  {timings['synthesis']:7.2f} s")
        print(f"    whole synthesize() call:           {seconds:7.2f} s")
    print(f"  eight hydrophones / one: {total8 / total:.2f} x the time "
          f"(runs: one {', '.join(f'{t:.2f}' for t, _ in runs['one'])} s, "
          f"eight {', '.join(f'{t:.2f}' for t, _ in runs['eight'])} s)")
    print(f"  naive, one full-length transform per jump (from {NAIVE_SUBSET} jumps, scaled): "
          f"{naive_all:7.1f} s = {naive_all / total:.0f} x the one-hydrophone call")


if __name__ == "__main__":
    main()
