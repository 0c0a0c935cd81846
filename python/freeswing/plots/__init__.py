"""Figures (matplotlib, static PNG/PDF/SVG) of each stage.

Library code never chooses or changes matplotlib's backend: figures are made as
``matplotlib.figure.Figure`` objects (no pyplot, no GUI, nothing global) and written whole or not
at all."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..io import atomic_write


def new_figure(**kw: Any):
    """A matplotlib Figure that belongs to no backend or pyplot state (``Figure(**kw)``)."""
    from matplotlib.figure import Figure

    return Figure(**kw)


def save_figure(fig: Any, path: str | os.PathLike, dpi: int = 120) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix; PNG without one), atomically."""
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt))
