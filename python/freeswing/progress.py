"""The one progress bar of every long command: drawn on a terminal, silent otherwise.

``Progress`` is a callable ``(stage, fraction)`` (what the C++ progress hooks call) and also
counts work items (``advance``/``update``), so a loop over planners or a Dask task graph reports
through the same line::

    with Progress("compare", total=len(jobs)) as bar:
        for job in jobs:
            run(job)
            bar.advance(note=job.name)

It writes to stderr only when stderr is a terminal (or ``enabled=True``), redraws at most ten
times a second, and is safe to call from several threads.
"""
from __future__ import annotations

import sys
import threading
import time

WIDTH = 30  # characters of the bar


def _fmt_time(s: float) -> str:
    return f"{s:5.1f} s" if s < 100 else f"{int(s) // 60:3d} min {int(s) % 60:02d} s"


class Progress:
    """One redrawn line per stage: ``label: stage [####......]  40.0%  12/30  3.2 s``."""

    def __init__(self, label: str = "", total: int | None = None, stream=None,
                 enabled: bool | None = None, min_interval: float = 0.1):
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.label = label
        self.total = total
        self.done = 0
        self.stage = None
        self.note = ""
        self.min_interval = min_interval
        self.t0 = time.perf_counter()
        self._t_stage = self.t0
        self._last = -1e9
        self._fraction = 0.0
        self._counted = False
        self._lock = threading.Lock()

    # -- the (stage, fraction) hook ---------------------------------------------------------
    def __call__(self, stage: str, fraction: float) -> None:
        """Report that ``stage`` is ``fraction`` (0..1) done; a new stage name starts a new line."""
        if not self.enabled:
            return
        with self._lock:
            self._set(str(stage), float(fraction), counted=False)

    # -- counted work ---------------------------------------------------------------------------
    def update(self, done: int, total: int | None = None, stage: str | None = None,
               note: str | None = None) -> None:
        """``done`` of ``total`` items finished (total defaults to the one given before);
        ``stage`` starts a new line when it changes, ``note`` is shown at the end of this one."""
        self._count(lambda _: done, total, stage, note)

    def advance(self, n: int = 1, stage: str | None = None, note: str | None = None) -> None:
        """One (or ``n``) more item finished (safe to call from several threads)."""
        self._count(lambda d: d + n, None, stage, note)

    def _count(self, new_done, total, stage, note):
        with self._lock:
            st = self.stage if stage is None else str(stage)
            if st != self.stage:
                self._end_stage()
            if total is not None:
                self.total = total
            self.done = new_done(self.done)
            if note is not None:
                self.note = str(note)
            if not self.enabled:
                return
            frac = self.done / self.total if self.total else 0.0
            self._set(st, frac, counted=True)

    def close(self) -> None:
        """Finish the current line (drawn full) and move to the next."""
        if not self.enabled:
            return
        with self._lock:
            if self.stage is not None:
                self._draw(self.stage, 1.0 if self._fraction >= 0.999 else self._fraction, end="\n")
                self.stage = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    # -- drawing --------------------------------------------------------------------------------
    def _end_stage(self):
        """Draw the current stage finished and forget its note."""
        if self.enabled and self.stage is not None:
            self._draw(self.stage, 1.0, end="\n")
        self.stage, self.note = None, ""

    def _set(self, stage, fraction, counted):
        now = time.perf_counter()
        self._counted = counted
        if stage != self.stage:
            if self.stage is not None:
                self._draw(self.stage, 1.0, end="\n")  # the stage before is finished
            self.stage, self._t_stage, self._last = stage, now, -1e9
            if not counted:
                self.note = ""
        elif fraction < 1.0 and now - self._last < self.min_interval:
            self._fraction = fraction
            return
        self._fraction = fraction
        self._last = now
        self._draw(stage, fraction)

    def _draw(self, stage, fraction, end=""):
        f = max(0.0, min(1.0, fraction))
        k = int(round(f * WIDTH))
        pre = f"{self.label}: " if self.label else ""
        items = f" {self.done}/{self.total}" if self._counted and self.total else ""
        note = f" {self.note}" if self.note else ""
        el = time.perf_counter() - self._t_stage
        self.stream.write(f"\r{pre}{(stage or ''):<24} [{'#' * k}{'.' * (WIDTH - k)}] {f * 100:5.1f}%"
                          f"{items} {_fmt_time(el)}{note}\x1b[K{end}")
        self.stream.flush()
