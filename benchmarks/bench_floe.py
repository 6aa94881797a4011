"""Benchmark: the README's first run, the 30 m floe for 12 s, end to end, and one damping alternative.

    /usr/bin/python3 benchmarks/bench_floe.py [--out DIR] [--alt-damping 0.0] [--skip-alt]

Runs ``yade -n -x yade_scripts/floe30m.py`` (acoustics included) as a child
process on one core and prints its wall time, the split between YADE's own
step and icefrac's engines (jack ramp and servo, break detector, history),
steps per second, the child's peak memory, the energy balance and the crack
path; then the same run with another local-damping coefficient (no
acoustics) and what that changes: peak load, its time, number of breaks,
servo tracking.  Target: the whole run within 10 minutes on one core.  The
paper needed about 2 h on a workstation of its day for its 40,000 steps.
"""
import argparse
import os
import resource
import subprocess
import tempfile
import time

from icefrac_acoustics.floerun import RUN_FILE, read_run_json

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(ROOT, "yade_scripts", "floe30m.py")


def run(out, *extra):
    """One child run; returns (run.json as dict, wall time s, child peak RSS MiB, CPU time s)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(["yade", "--threads=1", "-n", "-x", SCRIPT, "--out", out,
                    "--progress-every", "1e9", *extra], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    rec = read_run_json(os.path.join(out, RUN_FILE), complete=True)
    # ru_maxrss is the largest child so far (KiB on Linux): exact for the first run
    return rec, wall, max(after.ru_maxrss, before.ru_maxrss) / 1024.0, cpu


def summary(rec):
    r = rec["results"]
    return (f"peak load {r['peak_load_n'] / 1e6:.3f} MN at {r['peak_time_s']:.2f} s, "
            f"{r['breaks']} breaks, 50 % post-peak at "
            f"{r['half_post_peak_time_s'] if r['half_post_peak_time_s'] is None else round(r['half_post_peak_time_s'], 2)} s, "
            f"COD error before peak {100 * r['servo_max_rel_error_before_peak']:.1f} %")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="folder for the runs (default: a temporary one)")
    p.add_argument("--alt-damping", type=float, default=0.0,
                   help="local damping of the comparison run (default 0: undamped)")
    p.add_argument("--skip-alt", action="store_true", help="only the main run")
    args = p.parse_args()
    base = args.out or tempfile.mkdtemp(prefix="bench_floe_")
    rec, wall, rss, cpu = run(os.path.join(base, "floe30m"))
    m, r, s = rec["model"], rec["results"], rec["stages_s"]
    print(f"30 m floe, 12 s: {m['particles']} particles, {m['links']} links, "
          f"dt {m['dt_s'] * 1e3:.4f} ms (stable {m['dt_stable_s'] * 1e3:.4f} ms, paper 0.3 ms)")
    print(f"  whole run (yade start to acoustics done): {wall:.1f} s wall, {cpu:.1f} s of CPU "
          f"on one core; target < 600 s")
    print("  stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in s.items()))
    print(f"  time loop: {r['steps']} steps, {r['steps_per_s']:.0f} steps/s; YADE step "
          f"{r['yade_step_s']:.2f} s ({1e6 * r['yade_step_s'] / r['steps']:.0f} us/step), "
          f"icefrac engines {r['engines_s']:.2f} s = {r['engines_percent_of_yade']:.1f} % "
          f"of YADE's step ({r['break_scans']} link scans)")
    print(f"  peak memory (child RSS): {rss:.0f} MiB")
    print(f"  damping {rec['parameters']['damping']}: {summary(rec)}")
    e = rec["energy"]
    print("  energy (J): jack work {jack_work_j:.0f} = elastic {elastic_j:.0f} + kinetic "
          "{kinetic_j:.1f} + links {dissipated_by_links_j:.0f} + damping {damping_j:.0f}; "
          "imbalance {relative_imbalance:.2%}".format(**e))
    c = rec["crack_path"]["whole_record"]
    print(f"  crack path: {c['fraction_in_band']:.2f} of {c['breaks']} breaks within "
          f"{c['band_m']:g} m of the line, reach x = {c['reach_x_m']:.1f} m, spread "
          f"{c['spread_m']:.2f} m, speed {c['speed_m_s']:.0f} m/s")
    print(f"  acoustics: {rec['acoustics']['status']}")
    if not args.skip_alt:
        alt, alt_wall, _, _ = run(os.path.join(base, "alt_damping"), "--damping",
                               str(args.alt_damping), "--no-acoustics")
        print(f"  damping {args.alt_damping}: {summary(alt)} ({alt_wall:.1f} s wall)")
    print(f"outputs in {base}")


if __name__ == "__main__":
    main()
