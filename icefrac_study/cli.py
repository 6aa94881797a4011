"""Command line: ``python3 -m icefrac_study report ROOT [--table TABLE]``."""
import argparse
import ast
import pathlib
import sys

from .report import build_report, read_batch_table


def _parser():
    parser = argparse.ArgumentParser(prog="python3 -m icefrac_study",
                                     description="Studies of many floe runs.")
    commands = parser.add_subparsers(dest="command", required=True)
    report = commands.add_parser("report", help="size-effect report from finished floe runs")
    report.add_argument("root", type=pathlib.Path, help="folder holding the run folders")
    report.add_argument("--out", type=pathlib.Path,
                        help="report folder (default ROOT/report)")
    report.add_argument("--table", type=pathlib.Path,
                        help="yade-batch table whose 'out' column lists the runs expected")
    return parser


def _table_outs(path):
    """The ``out`` folders a yade-batch table's jobs write (YADE evaluates each
    value as Python, so a folder is a quoted string there)."""
    outs = []
    for row in read_batch_table(path):
        if "out" in row:
            try:
                outs.append(str(ast.literal_eval(row["out"])))
            except (ValueError, SyntaxError):
                outs.append(row["out"])
    return outs


def _report(args):
    expected = ()
    try:
        if args.table:
            expected = _table_outs(args.table)
        path, failures = build_report(args.root, args.out, expected=expected)
    except (ValueError, OSError) as error:
        raise SystemExit(f"icefrac_study report: {error}") from None
    print(f"wrote {path}")
    for folder, reason in failures:
        print(f"  failed run: {reason}", file=sys.stderr)
    return 1 if failures else 0


def main(argv=None):
    args = _parser().parse_args(argv)
    return _report(args)


if __name__ == "__main__":
    sys.exit(main())
