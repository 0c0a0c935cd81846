"""Every file the report writes goes through here (the page, plotly.js, the figures), each
written whole or not at all, and listed in the order written."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from ..io import atomic_write

PLOTLY_JS = "plotly.min.js"


def plotly_js_source() -> Path:
    """plotly.js as shipped inside the plotly Python package (no network)."""
    import importlib.util

    spec = importlib.util.find_spec("plotly")  # its location only: importing plotly is slow
    if spec is None or not spec.origin:  # pragma: no cover - plotly is a declared dependency
        raise RuntimeError("the interactive report needs the 'plotly' package (pip install plotly)")
    p = Path(spec.origin).parent / "package_data" / PLOTLY_JS
    if not p.is_file():  # pragma: no cover
        raise RuntimeError(f"{p}: plotly.js is missing from the plotly package")
    return p


class ReportFiles:
    """Writer of one output folder: ``text``, ``bytes``, ``path_for`` (for writers that take a
    path, e.g. matplotlib's savefig through ``atomic_write``) and ``plotly_js``."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.written: list[str] = []

    def _target(self, name: str) -> Path:
        p = self.folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def text(self, name: str, text: str) -> Path:
        def w(tmp):
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(text)

        return self._record(name, atomic_write(self._target(name), w))

    def bytes(self, name: str, data: bytes) -> Path:
        return self._record(name, atomic_write(self._target(name), lambda tmp: Path(tmp).write_bytes(data)))

    def plotly_js(self) -> str:
        """Writes plotly.js once beside the page (kept when an identical copy is there already);
        returns its file name for the page's <script src>."""
        src = plotly_js_source()
        dst = self._target(PLOTLY_JS)
        if not (dst.is_file() and dst.stat().st_size == src.stat().st_size
                and dst.read_bytes()[:256] == src.read_bytes()[:256]):
            atomic_write(dst, lambda tmp: shutil.copyfile(src, tmp))
        self._record(PLOTLY_JS, dst)
        return PLOTLY_JS

    def record(self, name: str) -> None:
        """List a file that a worker process wrote into the folder."""
        if (self.folder / name).is_file():
            self._record(name, self.folder / name)

    def _record(self, name: str, path: Path) -> Path:
        name = os.fspath(name)
        if name not in self.written:
            self.written.append(name)
        return path
