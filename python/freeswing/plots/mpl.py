"""matplotlib for the static figures, without pyplot: figures are ``matplotlib.figure.Figure``
objects that belong to no backend and no global state (library code never chooses or changes
the user's backend), and one saver writes them whole or not at all."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any


def figure(**kw: Any):
    """A new Figure (``matplotlib.figure.Figure(**kw)``); saving renders it with Agg."""
    from matplotlib.figure import Figure

    return Figure(**kw)


def save(fig, path: str | os.PathLike, dpi: int = 100) -> Path:
    """Write ``fig`` (format from the suffix, default png). PNGs use zlib level 1: about a third
    of the encoding time of the default for files ~25 % larger."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    from ..io import atomic_write

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        # tight_layout() already placed the axes; without this savefig draws everything twice
        fig.set_layout_engine(None)
    kw = {"pil_kwargs": {"compress_level": 1}} if fmt == "png" else {}
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, **kw))
    return path
