"""A terminal progress bar that stays silent on short runs."""
import sys
import time


class Progress:
    """Counts work done and, once a run has taken ``quiet_s`` seconds, shows
    a bar with the time left on ``stream`` (standard error by default)."""

    def __init__(self, total, label, quiet_s=2.0, stream=None, enabled=True):
        self.total, self.label, self.quiet_s = max(int(total), 1), label, quiet_s
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.done = 0
        self.start = time.perf_counter()
        self.shown = False

    def advance(self, amount=1):
        self.done = min(self.done + amount, self.total)
        elapsed = time.perf_counter() - self.start
        if not self.enabled or elapsed < self.quiet_s:
            return
        fraction = self.done / self.total
        left = elapsed * (1.0 - fraction) / fraction if fraction > 0 else float("nan")
        bar = "#" * int(30 * fraction)
        self.stream.write(f"\r{self.label} [{bar:<30}] {100 * fraction:5.1f} % "
                          f"{elapsed:6.1f} s, {left:6.1f} s left")
        self.stream.flush()
        self.shown = True

    def close(self):
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
