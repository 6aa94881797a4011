"""Command line: ``python3 -m icefrac_acoustics synth BREAKS.csv --out DIR`` and
``python3 -m icefrac_acoustics locate RECORD_DIR --out DIR``."""
import argparse
from dataclasses import asdict
import pathlib
import sys

import numpy as np

from .events import read_breaks
from .floerun import read_history, read_run_json, run_json_beside
from .green import MODELS
from .hydrophones import read_array
from .catalogue import catalogue
from .crackfront import PLACED_SIGMA_M
from .locate import Locator, check_array
from .medium import DEFAULT_ICE, ICE_MODELS, medium_for_run
from .noise import SPECTRA, AmbientNoise, add_noise
from .output import read_record, write_catalogue, write_record
from .resources import available_memory_bytes
from .sizes import SizeModel
from .source import source_for_run
from .synthesis import synthesize


def _hydrophone_arg(text):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {text!r}") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def _number_arg(text, zero=False):
    """A finite number above zero (or, with ``zero``, at least zero)."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (np.isfinite(value) and (value >= 0 if zero else value > 0)):
        raise argparse.ArgumentTypeError(
            f"must be {'zero or ' if zero else ''}a positive number, got {text!r}")
    return value


def _positive_arg(text):
    """A length, duration or rate: a positive finite number."""
    return _number_arg(text)


def _non_negative_arg(text):
    """An error or a margin: a finite number, zero or more."""
    return _number_arg(text, zero=True)


def _limit_arg(text):
    """A positive limit, or "none" for no limit."""
    if text.strip().lower() == "none":
        return None
    try:
        return _positive_arg(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be a positive number or none, got {text!r}") \
            from None


def _parser():
    parser = argparse.ArgumentParser(prog="python3 -m icefrac_acoustics",
                                     description="Hydrophone records of sea-ice crack jumps.")
    commands = parser.add_subparsers(dest="command", required=True)
    synth = commands.add_parser("synth", help="breaks.csv → pressure.npz, .wav, rms.csv, figures")
    synth.add_argument("breaks", type=pathlib.Path, help="crack-jump table (breaks.csv)")
    synth.add_argument("--out", type=pathlib.Path, required=True, help="output folder")
    where_heard = synth.add_mutually_exclusive_group()
    where_heard.add_argument("--hydrophone", type=_hydrophone_arg, metavar="X,Y,Z",
                             action="append",
                             help="hydrophone position, m; repeat it for several (default: "
                                  "hydrophone_xyz_m of the run.json beside BREAKS, which may "
                                  "also give ice_thickness_m and ice_density_kg_m3)")
    where_heard.add_argument("--array", type=pathlib.Path, metavar="ARRAY.csv",
                             help="hydrophone array: columns x_m,y_m,z_m, one hydrophone a "
                                  "row (instead of --hydrophone)")
    synth.add_argument("--fs", type=_positive_arg, default=20000.0, metavar="HZ",
                       help="sampling rate, Hz (default 20000)")
    synth.add_argument("--duration", type=_positive_arg, metavar="S",
                       help="record length, s (default: long enough for every jump)")
    synth.add_argument("--model", choices=MODELS, default="exact",
                       help="field model (default exact)")
    synth.add_argument("--ice", choices=ICE_MODELS,
                       help="the ice: elastic (a solid plate, each jump a tensile crack) or "
                            "fluid (the paper's) (default: fluid with the paper's models "
                            "asymptotic and two-layer; else the run's own, parameters.ice in "
                            f"run.json, else {DEFAULT_ICE})")
    synth.add_argument("--seafloor-depth", type=_positive_arg, metavar="M",
                       help="depth of the seafloor below the top of the ice, m (default 30, "
                            "the paper's site)")
    synth.add_argument("--window", type=_positive_arg, default=0.2, metavar="S",
                       help="window per jump, s (default 0.2)")
    synth.add_argument("--crack-speed", type=float, metavar="M_S",
                       help="crack-front speed of the source, m/s (default: the floe's "
                            "measured crack speed from run.json, else 430)")
    synth.add_argument("--noise", type=float, metavar="LEVEL",
                       help="add ambient noise of this spectrum level, dB re 1 µPa²/Hz "
                            "(for knudsen: at 1 kHz), independent on each channel")
    synth.add_argument("--noise-spectrum", choices=SPECTRA, default="flat",
                       help="shape of the noise: flat, or knudsen (wind noise of the sea, "
                            "-5 dB/octave, Knudsen et al. 1948) (default flat)")
    synth.add_argument("--noise-seed", type=int, default=0, metavar="SEED",
                       help="seed of the noise (default 0)")
    synth.add_argument("--clean-out", type=pathlib.Path, metavar="DIR",
                       help="also write the noise-free record into this folder")
    where = commands.add_parser("locate", help="multichannel record → catalogue.csv, "
                                               "unlocated.csv, crack_front.csv, locate.json, "
                                               "figures")
    where.add_argument("record", type=pathlib.Path, metavar="RECORD_DIR",
                       help="folder holding pressure.npz (with hydrophones_xyz_m)")
    where.add_argument("--out", type=pathlib.Path, required=True, help="output folder")
    where.add_argument("--medium-from", type=pathlib.Path, metavar="run.json",
                       help="the floe run whose ice the sound crossed (unless the "
                            "record's metadata names its own, as synth writes it), whose floe "
                            "outline is drawn, whose crack speed and link length size the "
                            "jumps, and beside which history.csv gives the load (default: "
                            "run.json in RECORD_DIR, if any; else the default stack, its "
                            "ice --ice's)")
    where.add_argument("--ice", choices=ICE_MODELS,
                       help="the ice the sound crossed (default: the record's own, as synth "
                            "writes it; else the run's, parameters.ice in run.json; else "
                            f"{DEFAULT_ICE}); a record that names its own is heard in it")
    where.add_argument("--seafloor-depth", type=_positive_arg, metavar="M",
                       help="depth of the seafloor below the top of the ice, m (default: the "
                            "record's own, as synth writes it, else 30, the paper's site)")
    where.add_argument("--breaks", type=pathlib.Path, metavar="BREAKS.csv",
                       help="the true crack jumps, to compare with (default: breaks.csv "
                            "in RECORD_DIR, if any)")
    where.add_argument("--position-error", type=_non_negative_arg, default=0.0, metavar="M",
                       help="standard error of each hydrophone's surveyed horizontal "
                            "position, m; it widens the picks' errors and the locations' "
                            "ellipses (default 0: the positions are exact, as in synth)")
    where.add_argument("--max-scatter", type=_limit_arg,
                       default=SizeModel().max_scatter_log10, metavar="LOG10",
                       help="a jump located from three picks is kept only where its "
                            "hydrophones' log10 L*D0 scatter by at most this (default "
                            f"{SizeModel().max_scatter_log10:g}, what jumps heard alone "
                            "make); none: keep every one (a hydrophone whose gain is not "
                            "known)")
    return parser


def _run_json(breaks):
    try:
        return run_json_beside(breaks)
    except ValueError as error:
        raise SystemExit(f"icefrac_acoustics: {error}") from None


def _read_json(path):
    try:
        return read_run_json(path)
    except ValueError as error:
        raise SystemExit(f"icefrac_acoustics: {error}") from None


def _run_stack(run, run_path, ice=None, crack_speed_m_s=None, seafloor_depth_m=None):
    """The medium and the crack source of a run's ``run.json`` (``medium_for_run``,
    ``source_for_run``; the seafloor at ``seafloor_depth_m``, m, when given),
    one that cannot be refused naming the file (or the option that set it)."""
    try:
        medium = medium_for_run(run, ice)
    except ValueError as error:
        raise SystemExit(f"icefrac_acoustics: {run_path}: {error}") from None
    if seafloor_depth_m is not None:
        try:
            medium = medium.with_seabed(seafloor_depth_m)
        except ValueError:
            raise SystemExit(f"icefrac_acoustics: --seafloor-depth {seafloor_depth_m:g} m must "
                             f"exceed ice_thickness_m ({medium.ice_bottom_m:g} m)") from None
    try:
        source, speed_from = source_for_run(run, crack_speed_m_s)
    except ValueError as error:
        where = run_path if crack_speed_m_s is None else "--crack-speed"
        raise SystemExit(f"icefrac_acoustics: {where}: {error}") from None
    return medium, source, speed_from


def _hydrophones(args, run):
    """The hydrophone positions, and which option or file gave them."""
    if args.array:
        try:
            return read_array(args.array), f"--array {args.array}"
        except ValueError as error:
            raise SystemExit(f"icefrac_acoustics: {error}") from None
    if args.hydrophone:
        # One --hydrophone keeps the one-channel files of old.
        return (args.hydrophone[0] if len(args.hydrophone) == 1 else args.hydrophone,
                "--hydrophone")
    if run.get("hydrophone_xyz_m") is None:
        raise SystemExit("icefrac_acoustics: no hydrophone position: pass --hydrophone X,Y,Z "
                         f"or --array, or give hydrophone_xyz_m in "
                         f"{args.breaks.with_name('run.json')}")
    return run["hydrophone_xyz_m"], "run.json"


def _ice_from(run, given=None, model="exact"):
    """Which choice set the ice (the order of medium_for_run's)."""
    if given:
        return "--ice"
    if model != "exact":
        return f"--model {model} (the paper's fluid ice)"
    if "ice" in (run.get("parameters") or {}):
        return "run.json (parameters.ice)"
    return "the default (DEFAULT_ICE)"


#: Peak memory of synth against its record's float64 samples: 20-24 times them
#: (measured on 1 and 4 channels, 100-400 s at 20 kHz: the record, its noise,
#: its files and its figures' spectra).
SYNTH_MEMORY_PER_SAMPLE_BYTES = 24 * 8


def _check_duration(jumps, args):
    """Refuse a --duration that ends before some jumps, in the options' words
    (:func:`.synthesis.synthesize` names its own argument, duration_s)."""
    if args.duration is None:
        return
    late = np.flatnonzero(jumps["t_s"] >= args.duration)
    if late.size:
        raise SystemExit(f"icefrac_acoustics: --duration {args.duration:g} s ends before "
                         f"{late.size} of the {jumps['t_s'].size} crack jumps in {args.breaks} "
                         f"(the first at t = {jumps['t_s'][late[0]]:g} s): lengthen --duration "
                         "or leave it out")


def _check_record_fits(jumps, hydrophones, args):
    """Refuse a record too long for this machine's memory before making it (a
    t_s in ms or in iterations, read as seconds, makes one of days or years)."""
    last_s = float(jumps["t_s"].max()) if jumps["t_s"].size else 0.0
    seconds = args.duration if args.duration is not None else last_s + args.window
    channels = np.atleast_2d(hydrophones).shape[0]
    need = SYNTH_MEMORY_PER_SAMPLE_BYTES * channels * seconds * args.fs
    have = available_memory_bytes()
    if need > have:
        raise SystemExit(f"icefrac_acoustics: the record would be {seconds:.3g} s at "
                         f"{args.fs:g} Hz on {channels} channel(s), needing about "
                         f"{need / 2 ** 30:.3g} GiB, more than this machine's "
                         f"{have / 2 ** 30:.3g} GiB available: check t_s in {args.breaks} "
                         f"(its last jump at t = {last_s:.6g} s), --duration or --fs")


def _synth(args):
    if args.clean_out and args.clean_out.resolve() == args.out.resolve():
        # the noisy record would be written over it
        raise SystemExit(f"icefrac_acoustics: --clean-out {args.clean_out} is the --out folder: "
                         "give the noise-free record a folder of its own")
    try:
        # the breaks first: what follows (the hydrophone, the stack) is read beside them
        jumps = read_breaks(args.breaks)
    except (ValueError, OSError) as error:
        raise SystemExit(f"icefrac_acoustics: {error}") from None
    run = _run_json(args.breaks)
    hydrophones, hydrophones_from = _hydrophones(args, run)
    ice = args.ice or ("fluid" if args.model != "exact" else None)
    medium, source, speed_from = _run_stack(run, args.breaks.with_name("run.json"), ice,
                                            args.crack_speed, args.seafloor_depth)
    try:
        noise = (None if args.noise is None else
                 AmbientNoise(args.noise, args.noise_spectrum, args.noise_seed))
        _check_duration(jumps, args)
        _check_record_fits(jumps, hydrophones, args)
        record = synthesize(jumps, medium, hydrophones, fs_hz=args.fs,
                            duration_s=args.duration, model=args.model, source=source,
                            window_s=args.window)
        record.meta["source"]["crack_speed_from"] = speed_from
        beside = args.breaks.with_name("run.json")
        record.meta["inputs"] = {"breaks": str(args.breaks),
                                 "run_json": str(beside) if beside.is_file() else None,
                                 "hydrophones_from": hydrophones_from,
                                 "ice_from": _ice_from(run, args.ice, args.model)}
        clean, record = record, (record if noise is None else add_noise(record, noise))
        paths = write_record(clean, args.clean_out) if args.clean_out else []
        paths += write_record(record, args.out)
    except (ValueError, OSError) as error:
        raise SystemExit(f"icefrac_acoustics: {error}") from None
    timings = record.meta["timings_s"]
    channels = record.channels.shape[0]
    print(f"{record.meta['events']} crack jumps → {record.t_s.size} samples at "
          f"{record.fs_hz:g} Hz ({record.meta['duration_s']:.3f} s)"
          + (f", {channels} channels" if channels > 1 else "")
          + f", model {args.model}, {record.meta['ice']} ice, crack speed "
          f"{source.crack_speed_m_s:.0f} m/s ({speed_from})"
          + f"; transfer function {timings['transfer_function']:.2f} s, "
          f"synthesis {timings['synthesis']:.2f} s"
          + ("" if noise is None else
             f"; noise {noise.level_db:g} dB re 1 µPa²/Hz ({noise.spectrum}), seed {noise.seed}"))
    for path in paths:
        print(f"  wrote {path}")
    return 0


def _record_seafloor_m(record, record_path):
    """The seafloor's depth, m, of the stack a record's metadata gives (synth
    writes it), or None when it gives none."""
    stack = record.meta.get("medium")
    if stack is None:
        return None
    try:
        depth = float(stack["ice"]["thickness_m"]) + float(stack["water"]["thickness_m"])
    except (TypeError, KeyError, ValueError):
        depth = float("nan")
    if not (np.isfinite(depth) and depth > 0):
        raise SystemExit(f"icefrac_acoustics locate: {record_path}: its metadata's medium "
                         "must give ice and water thickness_m, positive numbers")
    return depth


def statistics_line(stats):
    """The catalogue's Gutenberg-Richter statistics (``gutenberg.statistics``) in one line."""
    if stats["mc"] is None:  # no jump could be sized
        return f"  no Mc: {stats['note']}"
    return f"  Mc {stats['mc']:.1f}" + (f", b {stats['b']:.2f} [{stats['b_lo']:.2f}, "
                                        f"{stats['b_hi']:.2f}]" if stats["b"] is not None
                                        else f", no b: {stats['note']}")


def _locate(args):
    run_path = args.medium_from or args.record / "run.json"
    if args.medium_from and not run_path.is_file():
        raise SystemExit(f"icefrac_acoustics: {run_path}: no such file")
    run = _read_json(run_path) if run_path.is_file() else None
    breaks_path = args.breaks or args.record / "breaks.csv"
    if args.breaks and not breaks_path.is_file():
        raise SystemExit(f"icefrac_acoustics: {breaks_path}: no such file")
    history_path = next((folder / "history.csv" for folder in (run_path.parent, args.record)
                         if (folder / "history.csv").is_file()), None)
    record_path = args.record / "pressure.npz" if args.record.is_dir() else args.record
    try:
        record = read_record(args.record)
        breaks = read_breaks(breaks_path) if breaks_path.is_file() else None
        history = (read_history(history_path, needs=("t_s", "jack_force_n"))
                   if history_path is not None else None)
    except ValueError as error:
        raise SystemExit(f"icefrac_acoustics locate: {error}") from None
    # A synthetic record says the ice its sound crossed (synth --ice); a field
    # record does not, and is heard in the one --ice names, else the run's.
    ice = record.meta.get("ice")
    if ice is not None and ice not in ICE_MODELS:
        raise SystemExit(f"icefrac_acoustics locate: {record_path}: its metadata's ice must "
                         f"be one of {ICE_MODELS}, got {ice!r}")
    if ice is not None and args.ice is not None and args.ice != ice:
        raise SystemExit(f"icefrac_acoustics locate: {record_path} was made in {ice} ice (its "
                         f"metadata), not the --ice {args.ice} given")
    ice_from = ("the record (its metadata)" if ice is not None else
                _ice_from(run or {}, args.ice))
    ice = ice or args.ice
    depth = (args.seafloor_depth if args.seafloor_depth is not None
             else _record_seafloor_m(record, record_path))
    medium, source, speed_from = _run_stack(run or {}, run_path, ice, None, depth)
    floe = ((run["floe_size_m"], run.get("notch_m", 0.0))
            if run is not None and "floe_size_m" in run else None)
    region = None if floe is None else (0.0, floe[0], 0.0, floe[0])
    try:
        hydrophones = check_array(record, medium)
        length = ((run or {}).get("model") or {}).get("mean_link_length_m")
        sizes = SizeModel(source=source, max_scatter_log10=args.max_scatter,
                          **({"jump_length_m": length} if length else {}))
        found = catalogue(record, medium, region=region, breaks=breaks, history=history,
                          notch_tip_xy=(run or {}).get("notch_tip_m"), sizes=sizes,
                          locator=Locator(position_sigma_m=args.position_error))
    except ValueError as error:
        raise SystemExit(f"icefrac_acoustics locate: {record_path}: {error}") from None
    inputs = {"record": str(args.record),
              "medium_from": str(run_path) if run is not None else "default stack",
              "breaks": str(breaks_path) if breaks is not None else None,
              "history": str(history_path) if history is not None else None,
              "crack_speed_from": speed_from, "ice_from": ice_from, "medium": asdict(medium)}
    try:
        paths = write_catalogue(found, args.out, floe=floe, breaks=breaks, inputs=inputs)
    except (ValueError, OSError) as error:
        raise SystemExit(f"icefrac_acoustics locate: {error}") from None
    meta, stats = found.location.meta, found.summary["statistics"]["record"]
    placed = int(np.count_nonzero(np.hypot(found.events["sx_m"], found.events["sy_m"])
                                  <= PLACED_SIGMA_M))
    print(f"{meta['picks']} picks on {hydrophones.shape[0]} channels ({meta['guided_picks']} "
          f"guided by the others) → {meta['located']} "
          f"crack jumps located ({placed} to within {PLACED_SIGMA_M:g} m by their stated "
          f"errors, as the crack front takes them), "
          f"{meta['unlocated']} detections not located, "
          f"{meta['picks_heard_again']} picks of seafloor paths; "
          f"{sum(meta['timings_s'].values()):.1f} s")
    print(statistics_line(stats))
    corrections = found.summary["station_corrections_log10"]
    print("  station corrections, log10 of L·D0 read over the other channels': "
          + " ".join("–" if c is None else f"{c:+.2f}" for c in corrections))
    if "comparison_with_breaks" in found.summary:
        c = found.summary["comparison_with_breaks"]
        e = c["all"]
        print(f"  against {breaks_path}: {e['located']} of {c['bursts']} bursts located "
              f"({c['jumps']} jumps; bursts: gaps < {1e3 * c['burst_gap_s']:g} ms), "
              f"{c['false_events']} false events"
              + (f", median error {e['error_m_median']:.2f} m" if e["error_m_median"] else ""))
    for path in paths:
        print(f"  wrote {path}")
    return 0


def main(argv=None):
    args = _parser().parse_args(argv)
    return _locate(args) if args.command == "locate" else _synth(args)


if __name__ == "__main__":
    sys.exit(main())
