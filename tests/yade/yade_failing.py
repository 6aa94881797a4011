"""A floe run whose acoustics stage fails as the acoustics' command line once
did, with SystemExit.

    yade -n -x yade_failing.py OUT_DIR [floe options...]
"""
import sys

from icefloe import cli, sound


def fail(*args, **kwargs):
    raise SystemExit("icefrac_acoustics: no record today")


sound.make_record = fail
cli.main(sys.argv[2:] + ["--out", sys.argv[1]])
