"""The acoustic-emission catalogue measured: what it finds of a floe's crack jumps, and its cost.

On a finished floe run (default ``out/floe30m``: ``breaks.csv``, ``run.json``),
its record is synthesised at each array (the floe's own crack speed), ambient
noise added (flat, seeded), and the catalogue made from the noisy record
alone, then set against the breaks (:func:`icefrac_acoustics.compare.catalogue_comparison`):
jumps closer than 10 ms form a burst, counted as one event; a burst is
*well heard* when one of its jumps alone reaches at least 10 dB above the
noise on at least four channels (:func:`icefrac_acoustics.compare.jump_snr_db`).
Errors are to where each jump's first sound comes from. One core.

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 benchmarks/bench_locate.py [--run out/floe30m]
        [--seafloor-depth M] [--table] [--bursts] [--picks] [--cost] [--cases] [--losses]
        [--speed] [--sizes] [--quality] [--scaled] [--depths] [--survey] [--rates]
        [--seafloor] [--mixed-depths] [--shapes] [--scatter]

- ``--table``: the docs' table: the default array and two others, noise 70,
  80 and 90 dB re 1 µPa²/Hz; each row's detected and located fractions
  (all bursts and the well-heard ones), errors (median, p90, within 1 m),
  false events, share inside their 95 % ellipse, crack tip and speed, time;
- ``--bursts``: what the record can tell apart: pairs of jumps 0.5 to 20 ms
  apart, 1.5 m off, at the default array in 80 dB; how often the second is
  located;
- ``--picks``: how late the picks come against where the first sound
  starts, by their rise over what came before (``Picker.emergence_s``);
- ``--cost``: locating a 12 s, 8-channel record at 20 kHz (the floe's, and
  1,000 random jumps), its parts;
- ``--cases``: cases the tests do not hold (other noise seeds and spectra,
  depths, sixteen hydrophones, three, another floe seed if given by --run2);
- ``--scatter``: how far the hydrophones' sizes of one jump heard alone
  disagree (what sets ``SizeModel.max_scatter_log10``), and what that limit
  lets go of three hydrophones' catalogue of the floe's record;
- ``--shapes``: array shapes that neither the tests nor the other rows hold
  (an L, a line farther off, a cluster 6 m across, five scattered, three in
  a line), at 75 and 85 dB and over 45 m of seafloor depth;
- ``--speed``: the break log's own crack speed (``crackfront.crack_speed``)
  as a record that told jumps apart only from 0.5–10 ms on would give it:
  the log thinned so that each jump kept follows the last one kept by at
  least that, its positions exact and with 0.16 m of error (the median
  location error);
- ``--sizes``: the jumps heard alone (none other within 10 ms): their L·D₀
  read from the record against the break log's, median bias and scatter in
  log₁₀, at three arrays and 70–90 dB;
- ``--scaled``: the default array and the ring scaled to the run's floe
  (its edges' middles 1.75 m off; the ring at 17/30 of its size), 70–90 dB:
  for a floe of another size, ``--run out/floe36m``;
- ``--quality``: how many events, and how many of them match no break
  (within 2 ms), are left when only those with a stated position error
  √(sx² + sy²) of at most 2 m, or 1 m, are kept; every array here, 80 dB
  (``--seafloor-depth`` for another stack);
- ``--depths``: the default array's four hydrophones all at one depth, from
  just under the ice (2 m) to just above the seafloor (29.7 m), 80 dB;
- ``--survey``: the hydrophones' positions known to 0.3 and 1 m (each off
  by normal draws, two seeds), at the default array and the ring, 80 dB:
  taken as exact, and with the error given (``Locator.position_sigma_m``);
- ``--rates``: the record sampled at 10, 20, 48 and 96 kHz, in flat noise
  (80 dB) and Knudsen's (75 dB), the default array: heard in the picker's
  band (an 8 kHz low-pass above 20 kHz) and through its high-pass alone;
- ``--seafloor``: the default array and the ring over 15 and 60 m of
  seafloor depth (30 m elsewhere), 80 dB: the record made and located in
  that stack;
- ``--mixed-depths``: twelve hydrophones at as many depths, 3–28 m (a ring
  around the floe at 5/6 of its size, and a line 3 m off its south edge),
  and the ring all 5 m deep, at 70–90 dB and two noise seeds: the travel
  times from where the elastic ice's crack is first heard, its lower end
  (the default), against those from mid-thickness; run it with
  ``--run out/floe12m``;
- ``--losses``: which stage loses the well-heard bursts not located, at
  every array, 80 and 70 dB: the picker (their first arrivals picked on fewer
  than four channels), seafloor paths (a pick taken for one), another event
  (a pick in an event located elsewhere), the location refused (the
  detection's reason), or association (no source explains four of them).

Without options: all of them.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import pathlib  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

from icefrac_acoustics import read_breaks, source_for_run, synthesize  # noqa: E402
from icefrac_acoustics.catalogue import catalogue  # noqa: E402
from icefrac_acoustics.crackfront import crack_speed  # noqa: E402
from icefrac_acoustics.compare import (bursts as burst_numbers,  # noqa: E402
                                       catalogue_comparison, first_sound_points, jump_snr_db,
                                       match_breaks)
from icefrac_acoustics.detect import CATALOGUE_PICKER, Picker, pick_record  # noqa: E402
from icefrac_acoustics.locate import PICK_STATES, Locator, locate  # noqa: E402
from icefrac_acoustics.medium import medium_for_run  # noqa: E402
from icefrac_acoustics.noise import AmbientNoise, add_noise  # noqa: E402
from icefrac_acoustics.floerun import read_history, read_run_json  # noqa: E402
from icefrac_acoustics.sizes import SizeModel  # noqa: E402
from icefrac_acoustics.traveltime import first_arrival  # noqa: E402

FS = 20000.0
RING = np.column_stack([15.0 + 17.0 * np.cos(np.arange(8) * np.pi / 4 + 0.3),
                        15.0 + 17.0 * np.sin(np.arange(8) * np.pi / 4 + 0.3),
                        np.tile([5.0, 8.0], 4)])
ARRAYS = {
    "4 off the edges' middles, 5 m deep (default)": np.array(
        [[31.75, 15.0, 5.0], [-1.75, 15.0, 5.0], [15.0, 31.75, 5.0], [15.0, -1.75, 5.0]]),
    "8 on a ring of 17 m, 5 and 8 m deep": RING,
    "4 in a line 3 m off the south edge, 5-8 m deep": np.array(
        [[0.0, -3.0, 5.0], [10.0, -3.0, 6.0], [20.0, -3.0, 7.0], [30.0, -3.0, 8.0]]),
}
CASES = {
    "4 under the floe, 6-10 m deep": np.array([[8.0, 8.0, 6.0], [22.0, 9.0, 8.0],
                                               [21.0, 22.0, 10.0], [9.0, 21.0, 7.0]]),
    "4 beyond the corners, 12-25 m deep": np.array([[-2.0, -2.0, 12.0], [32.0, -2.0, 18.0],
                                                    [32.0, 32.0, 25.0], [-2.0, 32.0, 15.0]]),
    "16 on two rings, 4-20 m deep": np.vstack([
        np.column_stack([15 + 18 * np.cos(np.arange(8) * np.pi / 4),
                         15 + 18 * np.sin(np.arange(8) * np.pi / 4), np.full(8, 4.0)]),
        np.column_stack([15 + 9 * np.cos(np.arange(8) * np.pi / 4 + 0.4),
                         15 + 9 * np.sin(np.arange(8) * np.pi / 4 + 0.4), np.full(8, 20.0)])]),
    "3 around, 5-14 m deep": np.array([[-2.0, 5.0, 5.0], [32.0, 8.0, 9.0], [14.0, 33.0, 14.0]]),
}


class Floe:
    """A floe run and its clean records at arrays, made once."""

    def __init__(self, folder, seafloor_depth_m=None):
        self.folder = pathlib.Path(folder)
        self.run = read_run_json(self.folder / "run.json", complete=True)
        self.breaks = read_breaks(self.folder / "breaks.csv")
        self.history = read_history(self.folder / "history.csv")
        self.medium = medium_for_run(self.run)
        if seafloor_depth_m is not None:
            self.medium = self.medium.with_seabed(seafloor_depth_m)
        self.source, _ = source_for_run(self.run)
        self.size = self.run["floe_size_m"]
        self.clean, self.loudness = {}, {}

    def record(self, name, xyz, noise):
        if name not in self.clean:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the last windows cut at 12 s
                self.clean[name] = synthesize(self.breaks, self.medium, xyz, fs_hz=FS,
                                              duration_s=self.run["parameters"]["duration"],
                                              source=self.source, progress=False)
            # each jump alone, against a unit noise level; shifted per record below
            self.loudness[name] = jump_snr_db(self.breaks, self.medium, xyz,
                                              np.ones(len(xyz)), source=self.source)
        return add_noise(self.clean[name], noise)

    def sizes(self):
        """The size model of this run's jumps: its mean link length and crack speed."""
        return SizeModel(jump_length_m=self.run["model"]["mean_link_length_m"],
                         source=self.source)

    def row(self, name, xyz, noise):
        record = self.record(name, xyz, noise)
        noise_pa2 = pick_record(record).noise_pa2
        snr = self.loudness[name] - 10 * np.log10(noise_pa2)[None, :]
        clock = time.perf_counter()
        found = catalogue(record, self.medium, region=(0.0, self.size, 0.0, self.size),
                          breaks=self.breaks, history=self.history,
                          notch_tip_xy=self.run["notch_tip_m"], snr_db=snr,
                          sizes=self.sizes(), progress=False)
        return found, time.perf_counter() - clock, snr


def percent(value):
    return "–" if value is None else f"{100 * value:.0f} %"


def metres(value):
    return "–" if value is None else f"{value:.2f}"


def side_by_side(comparisons):
    """Bursts located, false events, share in the 95 % ellipse and median
    error of several comparisons with the breaks, each as "a / b / …"."""
    columns = (lambda c: f"{c['all']['located']}/{c['all']['bursts']}",
               lambda c: str(c["false_events"]), lambda c: percent(c["in_95_ellipse"]),
               lambda c: metres(c["all"]["error_m_median"]))
    return tuple(" / ".join(column(c) for c in comparisons) for column in columns)


def table(floe, arrays, levels, title):
    print(f"\n{title} ({floe.folder}: {floe.breaks['t_s'].size} jumps)\n")
    print("| array | noise (dB) | bursts detected | located | well-heard located | "
          "error median / p90 (m) | within 1 m | false events | in 95 % ellipse | "
          "tip within 1.5 m | speed (m/s) | time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, xyz in arrays.items():
        for level in levels:
            found, seconds, _ = floe.row(name, xyz, AmbientNoise(level, "flat", seed=1))
            c = found.summary["comparison_with_breaks"]
            a, w = c["all"], c["well_heard"]
            front = found.summary["crack_front"]["against_breaks"]
            print(f"| {name} | {level:g} | {a['detected']}/{a['bursts']} | "
                  f"{a['located']}/{a['bursts']} | {w['located']}/{w['bursts']} "
                  f"({percent(w['fraction_located'])}) | {metres(w['error_m_median'])} / "
                  f"{metres(w['error_m_p90'])} | {percent(w['within_1m'])} | "
                  f"{c['false_events']} of {c['located_events']} "
                  f"({percent(c['false_fraction'])}) | {percent(c['in_95_ellipse'])} | "
                  f"{percent(front['tip_within_fraction'])} | "
                  f"{'–' if front['speed_m_s'] is None else round(front['speed_m_s'])} "
                  f"({found.summary['crack_front']['speed_pairs']} pairs; log "
                  f"{front['true_speed_m_s']:.0f}) | {seconds:.1f} |")
    c = found.summary["comparison_with_breaks"]
    print(f"\nBursts: jumps less than {1e3 * c['burst_gap_s']:g} ms apart; {c['bursts']} of "
          f"them hide {c['jumps_hidden_in_bursts']} of the {c['jumps']} jumps.")


def bursts(floe, delays_ms=(0.5, 1, 2, 3, 5, 7, 10, 15, 20), pairs=12):
    """How often the second of two jumps ``delay`` apart, 1.5 m off, is located.

    The jumps are the floe's own kind: 0.55 m long, opening as its links do
    (the median opening over length of its breaks), their normals random (in
    elastic ice a jump's sound depends on its direction: all alike, some
    hydrophones would hardly hear any).
    """
    xyz = ARRAYS["4 off the edges' middles, 5 m deep (default)"]
    rng = np.random.default_rng(3)
    n = 2 * pairs
    angle = rng.uniform(0, 2 * np.pi, pairs)
    x0, y0 = rng.uniform(8, 26, pairs), rng.uniform(10, 20, pairs)
    normal = rng.uniform(0, np.pi, n)
    strain = float(np.median(floe.breaks["opening_m"] / floe.breaks["length_m"]))
    print("\nWhat the record tells apart: pairs of 0.55 m jumps, the second 1.5 m off, "
          f"default array, 80 dB flat ({pairs} pairs a delay)\n")
    print("| delay (ms) | first located | second located | false events |")
    print("|---|---|---|---|")
    for delay in delays_ms:
        t = 0.05 + 0.3 * np.arange(pairs)
        events = {"t_s": np.column_stack([t, t + 1e-3 * delay]).ravel(),
                  "x_m": np.column_stack([x0, x0 + 1.5 * np.cos(angle)]).ravel(),
                  "y_m": np.column_stack([y0, y0 + 1.5 * np.sin(angle)]).ravel(),
                  "length_m": np.full(n, 0.55), "opening_m": np.full(n, 0.55 * strain),
                  "iter": np.arange(n, dtype=float), "id1": np.arange(n, dtype=float),
                  "id2": np.arange(n) + 1.0, "nx": np.cos(normal), "ny": np.sin(normal),
                  "energy_j": np.ones(n), "tx": -np.sin(normal), "ty": np.cos(normal)}
        record = add_noise(synthesize(events, floe.medium, xyz, fs_hz=FS,
                                      duration_s=t[-1] + 0.3, progress=False),
                           AmbientNoise(80.0, "flat", seed=1))
        found = locate(record, floe.medium, region=(0, 30, 0, 30), progress=False).located
        c = catalogue_comparison(found, events, floe.medium, burst_gap_s=1e-4)
        primary = np.zeros(n, bool)
        for t0 in found["t0_s"]:
            k = int(np.argmin(np.abs(events["t_s"] - t0)))
            if abs(events["t_s"][k] - t0) <= 2e-3:
                primary[k] = True
        print(f"| {delay:g} | {primary[0::2].sum()}/{pairs} | {primary[1::2].sum()}/{pairs} | "
              f"{c['false_events']} |")


def picks(floe):
    """Pick lateness against the first-sound point's first arrival, by rise."""
    rows = []
    for name in list(ARRAYS)[:2]:
        xyz = ARRAYS[name]
        for level in (70.0, 80.0, 90.0):
            found = pick_record(floe.record(name, xyz, AmbientNoise(level, "flat", seed=1)),
                                CATALOGUE_PICKER)
            x, y = first_sound_points(floe.breaks, floe.medium)
            for c in range(len(xyz)):
                arrival, _ = first_arrival(floe.medium, np.hypot(x - xyz[c, 0], y - xyz[c, 1]),
                                           xyz[c, 2])
                predicted = floe.breaks["t_s"] + arrival
                for i in np.flatnonzero(found.channel == c):
                    gap = found.time_s[i] - predicted
                    k = np.argmin(np.abs(gap))
                    others = np.delete(np.abs(gap), k)
                    if abs(gap[k]) < 2e-3 and (others.size == 0 or others.min() > 3e-3):
                        rows.append((gap[k], found.rise_db[i], found.sigma_s[i]))
    rows = np.array(rows)
    print("\nPicks against where the first sound starts (the floe's record, default and "
          "ring arrays, 70-90 dB; picks with one jump alone within 3 ms)\n")
    print("| rise (dB) | picks | lateness median (ms) | 16-84 % half-width (ms) | "
          "stated σ median (ms) |")
    print("|---|---|---|---|---|")
    for lo, hi in ((3, 10), (10, 16), (16, 20), (20, 25), (25, 30), (30, 40), (40, 60)):
        s = (rows[:, 1] >= lo) & (rows[:, 1] < hi)
        if s.sum() < 5:
            continue
        late = rows[s, 0]
        print(f"| {lo}-{hi} | {s.sum()} | {1e3 * np.median(late):+.3f} | "
              f"{1e3 * np.diff(np.percentile(late, [16, 84]))[0] / 2:.3f} | "
              f"{1e3 * np.median(rows[s, 2]):.3f} |")


STAGES = ("masked", "picked late", "not picked", "seafloor paths", "another event",
          "location refused", "association")


def lost_stage(found, floe, xyz, snr, picked_within_s=1e-3, late_s=3e-3):
    """For each well-heard burst not located (no event within 2 ms, or three
    of its origin time's standard errors, of its jumps), the stage that lost
    it (:data:`STAGES`) and, for a refused location, the reason.

    Of the burst's well-heard jump with the most channels picked (a pick
    within ``picked_within_s`` of its first arrival), a channel without one
    is masked when the jump alone rises less than the trigger's ratio above
    what the record held in the STA window before its arrival (the sound of
    the jumps before), picked late when a pick follows 1 to ``late_s`` after
    it, else not picked. The burst is *masked* when fewer than four channels
    would be picked even had every onset that rose been; *picked late* when
    the late picks would have made four; else *not picked*. With four
    channels picked it was lost later: a pick taken for seafloor paths, in
    an event located elsewhere, in a detection whose location was refused,
    or in none (association).
    """
    location, breaks = found.location, floe.breaks
    picks, state = location.picks, location.pick_state
    x, y = first_sound_points(breaks, floe.medium)
    arrival = np.column_stack([
        breaks["t_s"] + first_arrival(floe.medium, np.hypot(x - xyz[c, 0], y - xyz[c, 1]),
                                      xyz[c, 2])[0] for c in range(len(xyz))])
    t0 = location.located["t0_s"]
    slack = np.maximum(2e-3, 3 * location.located["st0_s"])
    burst = burst_numbers(breaks["t_s"])
    heard = (snr >= 10.0).sum(axis=1) >= 4
    trigger_db = 10 * np.log10(Picker().trigger_ratio)
    unlocated = location.unlocated
    lost = []
    for b in np.unique(burst[heard]):
        lo, hi = breaks["t_s"][burst == b].min(), breaks["t_s"][burst == b].max()
        if np.any((t0 >= lo - slack) & (t0 <= hi + slack)):
            continue
        best, missing = None, []
        for j in np.flatnonzero((burst == b) & heard):
            chosen, rest = [], []
            for c in range(len(xyz)):
                gap = picks.time_s - arrival[j, c]
                mine = np.flatnonzero((picks.channel == c) & (np.abs(gap) <= picked_within_s))
                if mine.size:
                    chosen.append(mine[np.argmin(np.abs(gap[mine]))])
                    continue
                at = int(round((arrival[j, c] - picks.t_first_s) * picks.fs_hz))
                if snr[j, c] - picks.level_db[c, max(at - 1, 0)] < trigger_db:
                    rest.append("masked")
                elif np.any((picks.channel == c) & (gap > picked_within_s) & (gap <= late_s)):
                    rest.append("picked late")
                else:
                    rest.append("not picked")
            if best is None or len(chosen) > len(best):
                best, missing = np.array(chosen, dtype=int), rest
        if len(best) < 4:
            # masked: fewer than four even had every onset that rose been
            # picked; else the picker's: late picks would have made four, or not
            late, rose = missing.count("picked late"), len(missing) - missing.count("masked")
            lost.append(("masked" if len(best) + rose < 4 else
                         "picked late" if len(best) + late >= 4 else "not picked", ""))
            continue
        states = {PICK_STATES[s] for s in state[best]}
        if "heard again" in states:
            lost.append(("seafloor paths", ""))
        elif "in a located jump" in states:
            lost.append(("another event", ""))
        elif "in an unlocated detection" in states:
            first = picks.time_s[best].min()
            k = int(np.argmin(np.abs(np.array(unlocated["t_first_s"]) - first)))
            lost.append(("location refused", unlocated["reason"][k]))
        else:
            lost.append(("association", ""))
    return lost


def speed_resolution(floe, resolutions_ms=(0.5, 1, 2, 3, 5, 7, 10), error_m=0.16,
                     draws=20):
    """The break log's crack speed as seen by a record that separates jumps
    only ``resolution`` apart: of each run of jumps closer than that, the
    first is kept."""
    t, x, y = (np.asarray(floe.breaks[k]) for k in ("t_s", "x_m", "y_m"))
    whole = crack_speed(t, x, y)
    print(f"\nThe break log's crack speed, jumps told apart from a resolution on "
          f"({t.size} jumps; all of them: {whole['speed_m_s']:.0f} m/s from "
          f"{whole['speed_pairs']} pairs)\n")
    print(f"| resolution (ms) | jumps kept | pairs | speed (m/s) | against all | "
          f"with {error_m:g} m of position error (m/s, median of {draws}) |")
    print("|---|---|---|---|---|---|")
    rng = np.random.default_rng(1)
    for resolution in resolutions_ms:
        kept = [0]
        for i in range(1, t.size):
            if t[i] - t[kept[-1]] >= 1e-3 * resolution:
                kept.append(i)
        k = np.array(kept)
        seen = crack_speed(t[k], x[k], y[k])
        noisy = [crack_speed(t[k], x[k] + rng.normal(0, error_m, k.size),
                             y[k] + rng.normal(0, error_m, k.size))["speed_m_s"]
                 for _ in range(draws)]
        noisy = [v for v in noisy if v is not None]
        speed = seen["speed_m_s"]
        against = "–" if speed is None else f"{100 * (speed / whole['speed_m_s'] - 1):+.0f} %"
        print(f"| {resolution:g} | {k.size} | {seen['speed_pairs']} | "
              f"{'–' if speed is None else round(speed)} | {against} | "
              f"{round(np.median(noisy)) if noisy else '–'} |")


def sizes_read_back(floe, names=("4 off the edges' middles, 5 m deep (default)",
                                 "8 on a ring of 17 m, 5 and 8 m deep",
                                 "4 beyond the corners, 12-25 m deep")):
    t = np.asarray(floe.breaks["t_s"])
    gaps = np.diff(t)
    alone = np.r_[True, gaps > 0.01] & np.r_[gaps > 0.01, True]
    true = floe.breaks["length_m"] * floe.breaks["opening_m"]
    print(f"\nSizes of the jumps heard alone ({floe.folder}: {alone.sum()} of "
          f"{t.size} jumps with none other within 10 ms): read L·D₀ against the log's\n")
    print("| array | noise (dB) | jumps read | median bias | scatter (log₁₀) |")
    print("|---|---|---|---|---|")
    arrays = dict(ARRAYS, **CASES)
    for name in names:
        for level in (70.0, 80.0, 90.0):
            found, _, _ = floe.row(name, arrays[name], AmbientNoise(level, "flat", seed=1))
            matches = match_breaks(found.location.located, floe.breaks)
            i, j = matches["located_index"], matches["break_index"]
            keep = alone[j]
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.log10(found.events["opening_length_m2"][i[keep]] / true[j[keep]])
            ratio = ratio[np.isfinite(ratio)]
            print(f"| {name} | {level:g} | {ratio.size} | "
                  f"{100 * (10 ** np.median(ratio) - 1):+.0f} % | {np.std(ratio):.2f} |")


def scaled_arrays(size_m):
    """The default array and the ring of :data:`ARRAYS`, drawn for a floe of
    side ``size_m``: 1.75 m off the middle of each edge, and a ring of 17/30
    of the side about its middle, 5 and 8 m deep."""
    c = size_m / 2
    angle = np.arange(8) * np.pi / 4 + 0.3
    return {"4 off the edges' middles, 5 m deep": np.array(
                [[size_m + 1.75, c, 5.0], [-1.75, c, 5.0], [c, size_m + 1.75, 5.0],
                 [c, -1.75, 5.0]]),
            "8 on a ring of 17/30 of the side, 5 and 8 m deep": np.column_stack(
                [c + 17 / 30 * size_m * np.cos(angle), c + 17 / 30 * size_m * np.sin(angle),
                 np.tile([5.0, 8.0], 4)])}


def error_cuts(floe, level=80.0, cuts_m=(2.0, 1.0)):
    arrays = {name: xyz for name, xyz in dict(ARRAYS, **CASES,
                                              **mixed_depth_arrays(floe.size)).items()
              if xyz[:, 2].max() < floe.medium.seabed_m}  # those that fit in the water
    print(f"\nEvents kept by their stated position error ({floe.folder}, seafloor at "
          f"{floe.medium.seabed_m:g} m, {level:g} dB flat): events, those matching no break "
          f"within 2 ms, and the matched ones kept\n")
    print("| array | all: events, unmatched | " + " | ".join(
        f"error ≤ {cut:g} m: events, unmatched, matched kept" for cut in cuts_m) + " |")
    print("|---|---|" + "---|" * len(cuts_m))
    for name, xyz in arrays.items():
        found, _, _ = floe.row(name, xyz, AmbientNoise(level, "flat", seed=1))
        located = found.location.located
        matched = np.zeros(located["t0_s"].size, dtype=bool)
        matched[match_breaks(located, floe.breaks)["located_index"]] = True
        error = np.hypot(located["sx_m"], located["sy_m"])
        cells = [f"{matched.size}, {np.count_nonzero(~matched)}"]
        for cut in cuts_m:
            kept = error <= cut
            cells.append(f"{np.count_nonzero(kept)}, {np.count_nonzero(kept & ~matched)}, "
                         f"{np.count_nonzero(kept & matched)}/{np.count_nonzero(matched)}")
        print(f"| {name} | " + " | ".join(cells) + " |")


def hydrophone_depths(floe, depths_m=(2.0, 3.0, 5.0, 12.0, 20.0, 29.0, 29.7)):
    name = "4 off the edges' middles, 5 m deep (default)"
    print(f"\nThe default array's hydrophones at one depth ({floe.folder}, 80 dB flat; the "
          f"ice's bottom at {floe.medium.ice_bottom_m:g} m, the seafloor at "
          f"{floe.medium.seabed_m:g} m)\n")
    print("| depth (m) | bursts located | well-heard located | false events | in 95 % ellipse | "
          "error median (m) |")
    print("|---|---|---|---|---|---|")
    for depth in depths_m:
        xyz = np.array(ARRAYS[name], dtype=float)
        xyz[:, 2] = depth
        found, _, _ = floe.row(f"{name} at {depth:g} m", xyz, AmbientNoise(80.0, "flat", seed=1))
        c = found.summary["comparison_with_breaks"]
        a, w = c["all"], c["well_heard"]
        print(f"| {depth:g} | {a['located']}/{a['bursts']} | {w['located']}/{w['bursts']} | "
              f"{c['false_events']} of {c['located_events']} | {percent(c['in_95_ellipse'])} | "
              f"{metres(a['error_m_median'])} |")


def survey_errors(floe, errors_m=(0.3, 1.0), seeds=(1, 2),
                  names=("4 off the edges' middles, 5 m deep (default)",
                         "8 on a ring of 17 m, 5 and 8 m deep")):
    sizes = floe.sizes()
    print(f"\nHydrophones surveyed off ({floe.folder}, 80 dB flat): located, false, in 95 % "
          f"ellipse, error median; positions taken as exact / with their error given\n")
    print("| array | position error (m) | draw | bursts located | false events | "
          "in 95 % ellipse | error median (m) |")
    print("|---|---|---|---|---|---|---|")
    for name in names:
        record = floe.record(name, ARRAYS[name], AmbientNoise(80.0, "flat", seed=1))
        for error in errors_m:
            for seed in seeds:
                xyz = np.array(record.hydrophones_xyz_m, dtype=float)
                xyz[:, :2] += np.random.default_rng(seed).normal(0.0, error, (len(xyz), 2))
                off = dataclasses.replace(record, hydrophones_xyz_m=xyz)
                found = [catalogue(off, floe.medium, region=(0.0, floe.size, 0.0, floe.size),
                                   breaks=floe.breaks, sizes=sizes, progress=False,
                                   locator=Locator(position_sigma_m=sigma)
                                   ).summary["comparison_with_breaks"] for sigma in (0.0, error)]
                located, false, inside, median = side_by_side(found)
                print(f"| {name} | {error:g} | {seed} | {located} | {false} | {inside} | "
                      f"{median} |")


def sampling_rates(floe, rates_hz=(10000.0, 20000.0, 48000.0, 96000.0),
                   noises=(AmbientNoise(80.0, "flat", seed=1),
                           AmbientNoise(75.0, "knudsen", seed=1))):
    name = "4 off the edges' middles, 5 m deep (default)"
    xyz = ARRAYS[name]
    sizes = floe.sizes()
    pickers = {"the picker's band": CATALOGUE_PICKER,
               "its high-pass alone": dataclasses.replace(CATALOGUE_PICKER,
                                                          lowpass_hz=max(rates_hz))}
    print(f"\nOther sampling rates ({floe.folder}, {name}): bursts located, false events, "
          f"in 95 % ellipse, heard in the picker's band / through its high-pass alone\n")
    print("| rate (kHz) | noise | bursts located | false events | in 95 % ellipse | "
          "error median (m) |")
    print("|---|---|---|---|---|---|")
    for fs in rates_hz:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the last windows cut at 12 s
            clean = synthesize(floe.breaks, floe.medium, xyz, fs_hz=fs,
                               duration_s=floe.run["parameters"]["duration"],
                               source=floe.source, progress=False)
        for noise in noises:
            record = add_noise(clean, noise)
            found = [catalogue(record, floe.medium, region=(0.0, floe.size, 0.0, floe.size),
                               breaks=floe.breaks, picker=picker, sizes=sizes, progress=False
                               ).summary["comparison_with_breaks"] for picker in pickers.values()]
            located, false, inside, error = side_by_side(found)
            print(f"| {fs / 1000:g} | {noise.level_db:g} dB {noise.spectrum} | {located} | "
                  f"{false} | {inside} | {error} |")


def seafloor_depths(folder, depths_m=(15.0, 30.0, 60.0), level=80.0,
                    names=("4 off the edges' middles, 5 m deep (default)",
                           "8 on a ring of 17 m, 5 and 8 m deep")):
    print(f"\nOther seafloor depths ({folder}, {level:g} dB flat): the record made and "
          f"located over the seafloor at each depth\n")
    print("| seafloor depth (m) | array | bursts located | well-heard located | "
          "error median (m) | false events | in 95 % ellipse |")
    print("|---|---|---|---|---|---|---|")
    for depth in depths_m:
        floe = Floe(folder, depth)
        for name in names:
            found, _, _ = floe.row(name, ARRAYS[name], AmbientNoise(level, "flat", seed=1))
            c = found.summary["comparison_with_breaks"]
            a, w = c["all"], c["well_heard"]
            print(f"| {depth:g} | {name} | {a['located']}/{a['bursts']} | "
                  f"{w['located']}/{w['bursts']} | {metres(w['error_m_median'])} | "
                  f"{c['false_events']} of {c['located_events']} | "
                  f"{percent(c['in_95_ellipse'])} |")


def mixed_depth_arrays(size_m):
    """Twelve hydrophones, 3–28 m deep: on a ring of 5/6 of the floe's size
    about its middle (depths shuffled) and in a line 3 m off its south edge
    (deepening along it); and the ring all 5 m deep."""
    depths = np.linspace(3.0, 28.0, 12)
    angle = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    ring = np.column_stack([size_m / 2 + 5 * size_m / 6 * np.cos(angle),
                            size_m / 2 + 5 * size_m / 6 * np.sin(angle),
                            depths[np.random.default_rng(1).permutation(12)]])
    line = np.column_stack([np.linspace(-5.0, size_m + 5.0, 12), np.full(12, -3.0), depths])
    return {"12 on a ring, 3-28 m deep": ring, "12 in a line, 3-28 m deep": line,
            "12 on the ring, 5 m deep": np.column_stack([ring[:, :2], np.full(12, 5.0)])}


def mixed_depths(floe, noises=((70.0, 1), (80.0, 1), (80.0, 3), (90.0, 1))):
    mid = floe.medium.ice.thickness_m / 2
    sizes = floe.sizes()
    print(f"\nTwelve hydrophones at mixed depths ({floe.folder}: {floe.breaks['t_s'].size} "
          f"jumps in {int(burst_numbers(floe.breaks['t_s'])[-1]) + 1} bursts): travel times "
          f"from the crack's lower end (now) and from mid-thickness (before)\n")
    print("| array | noise | bursts located: now / before | false events | in 95 % ellipse | "
          "error median (m) |")
    print("|---|---|---|---|---|---|")
    for name, xyz in mixed_depth_arrays(floe.size).items():
        for level, seed in noises:
            record = floe.record(name, xyz, AmbientNoise(level, "flat", seed=seed))
            found = [catalogue(record, floe.medium, region=(0.0, floe.size, 0.0, floe.size),
                               breaks=floe.breaks, source_depth_m=depth, progress=False,
                               sizes=sizes).summary["comparison_with_breaks"]
                     for depth in (None, mid)]
            located, false, inside, error = side_by_side(found)
            print(f"| {name} | {level:g} dB, seed {seed} | {located} | {false} | {inside} | "
                  f"{error} |")


def losses(floe, arrays, levels=(80.0, 70.0)):
    for level in levels:
        losses_at(floe, arrays, level)


def losses_at(floe, arrays, level):
    print(f"\nWhere the well-heard bursts not located are lost, {level:g} dB flat\n")
    print("| array | well-heard not located | " + " | ".join(STAGES) + " | other |")
    print("|---|---|" + "---|" * (len(STAGES) + 1))
    reasons = []
    for name, xyz in arrays.items():
        found, _, snr = floe.row(name, xyz, AmbientNoise(level, "flat", seed=1))
        lost = lost_stage(found, floe, xyz, snr)
        counts = [sum(stage == s for stage, _ in lost) for s in STAGES]
        w = found.summary["comparison_with_breaks"]["well_heard"]
        missed = w["bursts"] - w["located"]
        # other: an event within 2 ms that the comparison gives to another burst
        print(f"| {name} | {missed} of {w['bursts']} | " + " | ".join(str(n) for n in counts)
              + f" | {missed - sum(counts)} |")
        reasons += [f"{name}: {why}" for stage, why in lost if why]
    for why in reasons:
        print(f"- refused, {why}")


def cost(floe):
    xyz = ARRAYS["8 on a ring of 17 m, 5 and 8 m deep"]
    print("\nCost of a 12 s, 8-channel record at 20 kHz, one core\n")
    print("| record | picks | located | picking (s) | association and location (s) | "
          "sizes (s) | whole catalogue (s) | whole catalogue, CPU (s) |")
    print("|---|---|---|---|---|---|---|---|")
    rng = np.random.default_rng(1)
    n = 1000
    angle = rng.uniform(0, 2 * np.pi, n)
    random_jumps = {"t_s": np.sort(rng.uniform(0.0, 11.7, n)), "iter": np.arange(n, dtype=float),
                    "id1": np.arange(n, dtype=float), "id2": np.arange(n) + 1.0,
                    "x_m": rng.uniform(10.0, 30.0, n), "y_m": 15.0 + rng.normal(0.0, 1.0, n),
                    "length_m": rng.uniform(0.4, 0.8, n), "nx": np.cos(angle),
                    "ny": np.sin(angle), "opening_m": rng.uniform(0.5e-4, 1.5e-4, n),
                    "energy_j": np.ones(n)}
    for label, events in ((f"the floe's {floe.breaks['t_s'].size} jumps", None),
                          ("1,000 random jumps", random_jumps)):
        if events is None:
            record = floe.record("8 on a ring of 17 m, 5 and 8 m deep", xyz,
                                 AmbientNoise(80.0, "flat", seed=1))
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                record = add_noise(synthesize(events, floe.medium, xyz, fs_hz=FS,
                                              duration_s=12.0, progress=False),
                                   AmbientNoise(80.0, "flat", seed=1))
        clock, cpu = time.perf_counter(), time.process_time()
        found = catalogue(record, floe.medium, region=(0.0, 30.0, 0.0, 30.0), progress=False)
        whole, cpu = time.perf_counter() - clock, time.process_time() - cpu
        t = found.location.meta["timings_s"]
        print(f"| {label} | {found.location.meta['picks']} | {found.location.meta['located']} | "
              f"{t['picking']:.1f} | {t['association_and_location']:.1f} | {t['sizes']:.1f} | "
              f"{whole:.1f} | {cpu:.1f} |")


# Array shapes no test and no other row holds, as a field team might lay them.
SHAPES = {
    "5 in an L along the west and south edges, 6 m deep": np.array(
        [[-2.0, 0.0, 6.0], [-2.0, 15.0, 6.0], [-2.0, 30.0, 6.0], [15.0, -2.0, 6.0],
         [30.0, -2.0, 6.0]]),
    "6 in a line 10 m off the east edge, 4-14 m deep": np.column_stack(
        [np.full(6, 40.0), np.linspace(0.0, 30.0, 6), np.arange(4.0, 15.0, 2.0)]),
    "4 in a cluster 6 m across off the north-east corner, 5-9 m deep": np.array(
        [[33.0, 33.0, 5.0], [39.0, 33.0, 7.0], [33.0, 39.0, 9.0], [39.0, 39.0, 6.0]]),
    "5 scattered under and around the floe, 3-25 m deep": np.array(
        [[5.0, 25.0, 3.0], [28.0, 3.0, 25.0], [15.0, 15.0, 12.0], [-3.0, 8.0, 9.0],
         [33.0, 20.0, 18.0]]),
    "3 in a line off the north edge, 5 m deep": np.array(
        [[5.0, 33.0, 5.0], [15.0, 33.0, 5.0], [25.0, 33.0, 5.0]]),
}


def shapes(floe):
    """:data:`SHAPES` at 75 and 85 dB (noise seed 7), and over 45 m of
    seafloor depth at 80 dB."""
    print(f"\nOther array shapes ({floe.folder})\n")
    print("| array | seafloor, noise (dB) | well-heard located | false events | in 95 % ellipse "
          "| error median / p90 (m) | within 1 m |")
    print("|---|---|---|---|---|---|---|")
    deeper = Floe(floe.folder, 45.0)
    for depth, level, source in ((30, 75.0, floe), (30, 85.0, floe), (45, 80.0, deeper)):
        for name, xyz in SHAPES.items():
            found, _, _ = source.row(name, xyz, AmbientNoise(level, "flat", seed=7))
            c = found.summary["comparison_with_breaks"]
            a, w = c["all"], c["well_heard"]
            heard = (f"{w['located']}/{w['bursts']}" if w["bursts"]
                     else f"{a['located']}/{a['bursts']} (all bursts)")
            print(f"| {name} | {depth} m, {level:g} | {heard} | {c['false_events']} of "
                  f"{c['located_events']} | {percent(c['in_95_ellipse'])} | "
                  f"{metres(w['error_m_median'])} / {metres(w['error_m_p90'])} | "
                  f"{percent(w['within_1m'])} |")


def scatter_alone(floe):
    """How far the hydrophones' sizes of one jump disagree: jumps heard alone
    (60 a record, 150 ms apart, random places on the floe and directions,
    lengths 0.4–0.8 m, two seeds; the run's stack and crack source), at the
    three hydrophones around the floe
    and three other arrays, 70–90 dB flat; the scatter of log₁₀ L·D₀ between
    the hydrophones of each located jump, none let go
    (``SizeModel.max_scatter_log10``, which it sets, None); and then, on the
    floe's own record, what that limit lets go."""
    print("\nThe scatter of log10 L*D0 between hydrophones, jumps heard alone\n")
    print("| array | jumps located | median | 90 % | 99 % | largest |")
    print("|---|---|---|---|---|---|")
    names = ("3 around, 5-14 m deep", "4 off the edges' middles, 5 m deep (default)",
             "4 in a line 3 m off the south edge, 5-8 m deep",
             "8 on a ring of 17 m, 5 and 8 m deep")
    every = dict(ARRAYS, **CASES)
    alone = {name: [] for name in names}
    for seed in (101, 102):
        rng = np.random.default_rng(seed)
        n = 60
        angle, length = rng.uniform(0, 2 * np.pi, n), rng.uniform(0.4, 0.8, n)
        jumps = {"t_s": 0.05 + 0.15 * np.arange(n), "iter": np.arange(n, dtype=float),
                 "id1": np.arange(n, dtype=float), "id2": np.arange(n) + 1.0,
                 "x_m": rng.uniform(2, 28, n), "y_m": rng.uniform(2, 28, n),
                 "length_m": length, "nx": np.cos(angle), "ny": np.sin(angle),
                 "opening_m": rng.uniform(0.8e-4, 1.6e-4, n) * length, "energy_j": np.ones(n)}
        for name in names:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the last windows cut at the end
                clean = synthesize(jumps, floe.medium, every[name], fs_hz=FS,
                                   duration_s=jumps["t_s"][-1] + 0.3, source=floe.source,
                                   progress=False)
            for level in (70.0, 80.0, 90.0):
                found = catalogue(add_noise(clean, AmbientNoise(level, "flat", seed=seed)),
                                  floe.medium, region=(0.0, 30.0, 0.0, 30.0), progress=False,
                                  sizes=dataclasses.replace(floe.sizes(),
                                                            max_scatter_log10=None))
                alone[name].extend(found.events["size_scatter_log10"])
    for name, values in alone.items():
        v = np.asarray(values)
        v = v[np.isfinite(v)]
        q = np.percentile(v, [50, 90, 99])
        print(f"| {name} | {v.size} | {q[0]:.2f} | {q[1]:.2f} | {q[2]:.2f} | {v.max():.2f} |")
    print("\nThe floe's record at three hydrophones, flat noise: let go with max_scatter_log10 "
          f"= {SizeModel().max_scatter_log10:g} / none\n")
    print("| noise (dB) | bursts located | false events | in 95 % ellipse |")
    print("|---|---|---|---|")
    name = names[0]
    for level in (70.0, 80.0, 90.0):
        record = floe.record(name, every[name], AmbientNoise(level, "flat", seed=1))
        rows = []
        for limit in (SizeModel().max_scatter_log10, None):
            found = catalogue(record, floe.medium, region=(0.0, floe.size, 0.0, floe.size),
                              breaks=floe.breaks, progress=False,
                              sizes=dataclasses.replace(floe.sizes(), max_scatter_log10=limit))
            rows.append(found.summary["comparison_with_breaks"])
        print(f"| {level:g} | " + " | ".join(" / ".join(cell(c) for c in rows) for cell in (
            lambda c: f"{c['all']['located']}/{c['all']['bursts']}",
            lambda c: f"{c['false_events']} of {c['located_events']}",
            lambda c: percent(c["in_95_ellipse"]))) + " |")


def cases(floe, extra_runs):
    table(floe, CASES, (70.0, 80.0, 90.0), "Other arrays, 70-90 dB flat")
    default = {"4 off the edges' middles, 5 m deep (default)":
               ARRAYS["4 off the edges' middles, 5 m deep (default)"]}
    print("\nOther noise, default array\n")
    print("| noise | well-heard located | error median (m) | false events | in 95 % ellipse |")
    print("|---|---|---|---|---|")
    name, xyz = next(iter(default.items()))
    for noise in (AmbientNoise(80.0, "flat", seed=2), AmbientNoise(80.0, "flat", seed=3),
                  AmbientNoise(75.0, "knudsen", seed=1), AmbientNoise(85.0, "knudsen", seed=1)):
        found, _, _ = floe.row(name, xyz, noise)
        c = found.summary["comparison_with_breaks"]
        w = c["well_heard"]
        print(f"| {noise.level_db:g} dB {noise.spectrum}, seed {noise.seed} | "
              f"{w['located']}/{w['bursts']} ({percent(w['fraction_located'])}) | "
              f"{metres(w['error_m_median'])} | {c['false_events']} of {c['located_events']} | "
              f"{percent(c['in_95_ellipse'])} |")
    for folder in extra_runs:
        table(Floe(folder), default, (80.0,), "Another floe run")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=pathlib.Path, default=pathlib.Path("out/floe30m"))
    parser.add_argument("--run2", type=pathlib.Path, action="append", default=[],
                        help="another finished floe run for --cases")
    parser.add_argument("--seafloor-depth", type=float, metavar="M",
                        help="the seafloor's depth below the ice's top, m (default: the run's "
                             "stack, 30 m)")
    measurements = {
        "table": lambda floe: table(floe, ARRAYS, (70.0, 80.0, 90.0),
                                    "The catalogue of the 30 m floe's record"),
        "scaled": lambda floe: table(floe, scaled_arrays(floe.size), (70.0, 80.0, 90.0),
                                     f"The arrays drawn for a {floe.size:g} m floe"),
        "bursts": bursts, "picks": picks, "cost": cost,
        "cases": lambda floe: cases(floe, args.run2), "shapes": shapes,
        "scatter": scatter_alone,
        "losses": lambda floe: losses(floe, dict(ARRAYS, **CASES)),
        "speed": speed_resolution, "sizes": sizes_read_back, "quality": error_cuts,
        "depths": hydrophone_depths,
        "survey": survey_errors, "rates": sampling_rates,
        "seafloor": lambda floe: seafloor_depths(floe.folder), "mixed-depths": mixed_depths}
    for flag in measurements:
        parser.add_argument(f"--{flag}", action="store_true")
    args = parser.parse_args(argv)
    chosen = [flag for flag in measurements if getattr(args, flag.replace("-", "_"))]
    floe = Floe(args.run, args.seafloor_depth)
    for flag in chosen or measurements:
        measurements[flag](floe)


if __name__ == "__main__":
    main()
