"""A progress bar for long work, shown only on a terminal (stderr), silent otherwise."""
from __future__ import annotations

import sys
import time


class Progress:
    """Callable ``(stage, fraction)`` for the C++ progress hooks: one line per stage, redrawn."""

    def __init__(self, label: str = "", stream=None, enabled: bool | None = None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.label = label
        self.stage = None
        self.t0 = time.perf_counter()
        self._last = 0.0

    def __call__(self, stage: str, fraction: float) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if stage != self.stage:
            if self.stage is not None:
                self._draw(self.stage, 1.0, end="\n")
            self.stage, self.t0 = stage, now
        elif fraction < 1.0 and now - self._last < 0.1:
            return
        self._last = now
        self._draw(stage, fraction)

    def _draw(self, stage, fraction, end=""):
        width = 30
        k = int(round(max(0.0, min(1.0, fraction)) * width))
        el = time.perf_counter() - self.t0
        pre = f"{self.label}: " if self.label else ""
        self.stream.write(f"\r{pre}{stage:<22} [{'#' * k}{'.' * (width - k)}] {fraction * 100:5.1f}% {el:6.1f} s{end}")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.stage is not None:
            self._draw(self.stage, 1.0, end="\n")
            self.stage = None
