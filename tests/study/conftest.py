"""What the identification's tests share: its command line, run in this process."""
import contextlib
import io

import pytest

from icefrac_study.cli import main


def _identify(*argv):
    """Run ``identify``; return (exit status or SystemExit's message, what it printed)."""
    stream = io.StringIO()
    with contextlib.redirect_stderr(stream):
        try:
            status = main(["identify", *map(str, argv)])
        except SystemExit as stop:
            status = stop.code
    return status, stream.getvalue()


@pytest.fixture(scope="session")
def identify_cli():
    return _identify
