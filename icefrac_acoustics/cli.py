"""Command line: ``python3 -m icefrac_acoustics synth BREAKS.csv --out DIR``."""
import argparse
import json
import pathlib
import sys

from .medium import medium_for_run
from .green import MODELS
from .output import write_record
from .synthesis import synthesize


def _hydrophone_arg(text):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {text!r}") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def _parser():
    parser = argparse.ArgumentParser(prog="python3 -m icefrac_acoustics",
                                     description="Hydrophone records of sea-ice crack jumps.")
    commands = parser.add_subparsers(dest="command", required=True)
    synth = commands.add_parser("synth", help="breaks.csv → pressure.npz, .wav, rms.csv, figures")
    synth.add_argument("breaks", type=pathlib.Path, help="crack-jump table (breaks.csv)")
    synth.add_argument("--out", type=pathlib.Path, required=True, help="output folder")
    synth.add_argument("--hydrophone", type=_hydrophone_arg, metavar="X,Y,Z",
                       help="hydrophone position, m (default: hydrophone_xyz_m of the "
                            "run.json beside BREAKS, which may also give "
                            "ice_thickness_m and ice_density_kg_m3)")
    synth.add_argument("--fs", type=float, default=20000.0, metavar="HZ",
                       help="sampling rate, Hz (default 20000)")
    synth.add_argument("--duration", type=float, metavar="S",
                       help="record length, s (default: long enough for every jump)")
    synth.add_argument("--model", choices=MODELS, default="exact",
                       help="field model (default exact)")
    synth.add_argument("--window", type=float, default=0.2, metavar="S",
                       help="window per jump, s (default 0.2)")
    return parser


def _run_json(breaks):
    path = breaks.with_name("run.json")
    if not path.exists():
        return {}
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise SystemExit(f"icefrac_acoustics: {path} is not valid JSON: {error}") from None


def main(argv=None):
    args = _parser().parse_args(argv)
    run = _run_json(args.breaks)
    hydrophone = args.hydrophone or run.get("hydrophone_xyz_m")
    if hydrophone is None:
        raise SystemExit("icefrac_acoustics: no hydrophone position: pass --hydrophone X,Y,Z "
                         f"or give hydrophone_xyz_m in {args.breaks.with_name('run.json')}")
    medium = medium_for_run(run)
    try:
        record = synthesize(args.breaks, medium, hydrophone, fs_hz=args.fs,
                            duration_s=args.duration, model=args.model, window_s=args.window)
        paths = write_record(record, args.out)
    except (ValueError, OSError) as error:
        raise SystemExit(f"icefrac_acoustics: {error}") from None
    timings = record.meta["timings_s"]
    print(f"{record.meta['events']} crack jumps → {record.p_pa.size} samples at "
          f"{record.fs_hz:g} Hz ({record.meta['duration_s']:.3f} s), model {args.model}; "
          f"transfer function {timings['transfer_function']:.2f} s, "
          f"synthesis {timings['synthesis']:.2f} s")
    for path in paths:
        print(f"  wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
