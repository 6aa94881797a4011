"""Command line: ``python3 -m icefrac_study run TABLE [options]``,
``python3 -m icefrac_study report ROOT [--table TABLE]`` and
``python3 -m icefrac_study identify OBS [OBS ...] --out DIR --vary ... --vary ...``."""
import argparse
import pathlib
import sys

from .table import output_folders, read_table


def _parser():
    parser = argparse.ArgumentParser(prog="python3 -m icefrac_study",
                                     description="Studies of many floe runs.")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser(
        "run", help="every row of a yade-batch table as one Dask task",
        description="Run every row of a yade-batch table (columns named like FloeSpec "
                    "fields) as one Dask task: yade -n -x floe.py on a worker. Ends with "
                    "study.csv and the report, in the folder that holds the rows' folders.")
    run.add_argument("table", type=pathlib.Path, help="yade-batch table")
    run.add_argument("--out-root", type=pathlib.Path, default=pathlib.Path("."), metavar="DIR",
                     help="folder the 'out' column is relative to, or that gets one folder "
                          "per description without it (default: the current folder)")
    _cluster_options(run, retries=2,
                     resume="keep the rows whose runs are complete, run the others",
                     overwrite="run rows again even where a complete run is (deleting it)")
    run.add_argument("--shared-fs", action="store_true",
                     help="workers write the row folders in place (one file system, same "
                          "paths, on all machines) instead of sending them back")
    run.add_argument("--yade", default="yade", metavar="CMD",
                     help="YADE on the workers (default: yade)")
    run.add_argument("--script", metavar="PATH",
                     help="floe script as the workers see it (default: yade_scripts/floe.py "
                          "of the icefrac installed on each worker)")
    run.add_argument("--no-report", dest="report", action="store_false",
                     help="skip the report at the end")

    report = commands.add_parser("report", help="size-effect report from finished floe runs")
    report.add_argument("root", type=pathlib.Path, help="folder holding the run folders")
    report.add_argument("--out", type=pathlib.Path,
                        help="report folder (default ROOT/report)")
    report.add_argument("--table", type=pathlib.Path,
                        help="yade-batch table whose rows' folders are the runs expected")
    report.add_argument("--out-root", type=pathlib.Path, default=pathlib.Path("."),
                        metavar="DIR", help="the table's --out-root (default: the current "
                                            "folder)")

    identify = commands.add_parser(
        "identify", help="observed records -> link strength and particle spacing",
        description="Identify the links' strength ft and the minimum particle distance lmin "
                    "(and so the micro-fracture energy G_f^m and the mean spacing) from "
                    "observed records: every grid point x seed x observed test is a floe run "
                    "with the test's geometry and loading, its records made at the test's "
                    "hydrophones, in the observation's noise and at a range of crack speeds, "
                    "all as Dask tasks. Writes identified.json, misfit.csv and "
                    "figures/misfit.png in --out.")
    identify.add_argument("observations", type=pathlib.Path, nargs="+", metavar="OBS",
                          help="observation folder (observation.json + pressure.npz) or a "
                               "floe run's folder (run.json + pressure.npz)")
    identify.add_argument("--out", type=pathlib.Path, required=True, metavar="DIR",
                          help="output folder (the runs go in DIR/runs)")
    identify.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI:N",
                          help="grid of a parameter, N values from LO to HI: strength (Pa) "
                               "and lmin (m), one --vary each (NAME=VALUE fixes one)")
    identify.add_argument("--seeds", type=int, default=3, metavar="K",
                          help="seeds per grid point (default 3; at least 2)")
    identify.add_argument("--refine", type=int, default=0, metavar="N",
                          help="N rounds more, each a finer grid centred on the best fit "
                               "(and up to N more while the best fit or its interval is on "
                               "the grid's edge); runs made before are reused")
    identify.add_argument("--noise-level", type=float, metavar="DB",
                          help="ambient noise of every observation, dB re 1 uPa^2/Hz (flat), "
                               "added to the simulated records (default: observation.json's "
                               "noise_level_db, else measured from the record)")
    identify.add_argument("--truth", metavar="strength=PA,lmin=M",
                          help="the true values, when known (a synthetic test), to draw")
    _cluster_options(identify, retries=1,
                     resume="keep the complete runs of an earlier identification in DIR",
                     overwrite="run again where complete runs are (deleting them)")
    return parser


def _cluster_options(parser, retries, resume, overwrite):
    """Where the floe runs go (--scheduler, --workers), how often a failed one
    is tried again (--retries) and what complete runs become (--resume |
    --overwrite)."""
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786",
                        help="a running Dask scheduler (default: a local cluster)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="local cluster's single-threaded workers (default: one per core)")
    parser.add_argument("--retries", type=int, default=retries, metavar="N",
                        help=f"more attempts for a run whose YADE fails (default {retries})")
    keep = parser.add_mutually_exclusive_group()
    keep.add_argument("--resume", action="store_true", help=resume)
    keep.add_argument("--overwrite", action="store_true", help=overwrite)


def _run(args):
    from .runner import run_study
    try:
        study = run_study(args.table, args.out_root, scheduler=args.scheduler,
                          workers=args.workers, retries=args.retries, resume=args.resume,
                          overwrite=args.overwrite, shared_fs=args.shared_fs, yade=args.yade,
                          script=args.script, report=args.report)
    except (ValueError, RuntimeError, OSError) as error:
        raise SystemExit(f"icefrac_study run: {error}") from None
    except KeyboardInterrupt as stop:
        raise SystemExit(f"icefrac_study run: stopped by {str(stop) or 'SIGINT'}; run "
                         "again with --resume") from None
    return 0 if study.count("complete") == len(study.rows) else 1


def _report(args):
    from .report import build_report
    expected = ()
    try:
        if args.table:
            expected = list(output_folders(read_table(args.table), args.out_root).values())
        path, failures = build_report(args.root, args.out, expected=expected)
    except (ValueError, OSError) as error:
        raise SystemExit(f"icefrac_study report: {error}") from None
    print(f"wrote {path}")
    for folder, reason in failures:
        print(f"  failed run: {reason}", file=sys.stderr)
    return 1 if failures else 0


def _identify(args):
    from .identify import identify, parse_truth
    from .simulate import parse_vary
    try:
        grid = parse_vary(args.vary)
        truth = parse_truth(args.truth) if args.truth else None
        identify(args.observations, args.out, grid, args.seeds, refine=args.refine,
                 noise_db=args.noise_level, scheduler=args.scheduler, workers=args.workers,
                 truth=truth, resume=args.resume, overwrite=args.overwrite,
                 retries=args.retries)
    except (ValueError, RuntimeError, OSError) as error:
        raise SystemExit(f"icefrac_study identify: {error}") from None
    except KeyboardInterrupt as stop:
        raise SystemExit(f"icefrac_study identify: stopped by {str(stop) or 'SIGINT'}; "
                         "run again with --resume") from None
    return 0


def main(argv=None):
    args = _parser().parse_args(argv)
    return {"run": _run, "report": _report, "identify": _identify}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
