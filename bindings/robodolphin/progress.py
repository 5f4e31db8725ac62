"""Progress of long work on stderr: a one-line bar with the rate and the time left."""

from __future__ import annotations

import math
import sys
import time


class Progress:
    """A one-line progress bar on stderr."""

    def __init__(self, total: int, label: str = "sweep", enabled: bool = True, already: int = 0):
        self.total, self.label, self.enabled = total, label, enabled
        self.done = already
        self.t0 = time.perf_counter()
        self.start_done = already

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        el = time.perf_counter() - self.t0
        rate = (self.done - self.start_done) / el if el > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        width = 30
        fill = int(width * self.done / max(1, self.total))
        bar = "#" * fill + "-" * (width - fill)
        eta_s = f"{eta:.0f}s" if math.isfinite(eta) else "?"
        sys.stderr.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {el:.1f}s eta {eta_s}")
        if self.done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()
