"""The study's progress on the terminal: rows done, running, failed, time left."""
import sys
import time


class StudyProgress:
    """A status line, redrawn in place on a terminal and printed every
    ``every_s`` seconds otherwise (a log file), with event lines above it."""

    def __init__(self, total, stream=None, every_s=30.0):
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.every_s = 1.0 if self.tty else every_s
        self.start = time.perf_counter()
        self.last = -float("inf")
        self.line = ""

    def status(self, done, running, failed, left_s, force=False):
        now = time.perf_counter()
        if not force and now - self.last < self.every_s:
            return
        self.last = now
        left = "?" if left_s is None else _duration(left_s)
        self.line = (f"{done}/{self.total} rows done, {running} running, {failed} failed, "
                     f"{self.total - done - failed - running} queued; "
                     f"{_duration(now - self.start)} so far, about {left} left")
        if self.tty:
            self.stream.write("\r\033[K" + self.line)
        else:
            self.stream.write(self.line + "\n")
        self.stream.flush()

    def event(self, text):
        if self.tty and self.line:
            self.stream.write("\r\033[K")
        self.stream.write(text + "\n")
        if self.tty and self.line:
            self.stream.write(self.line)
        self.stream.flush()

    def close(self):
        if self.tty and self.line:
            self.stream.write("\n")
            self.stream.flush()


def _duration(seconds):
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.0f} s"
    if seconds < 3600:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"
