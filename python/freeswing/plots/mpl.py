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


def margins(fig, left=0.8, right=0.25, bottom=0.55, top=0.45, wspace=0.9, hspace=0.8):
    """Place a figure's subplot grid with fixed margins and gaps in inches, sized for the
    figures' fonts (10-pt labels and titles). It stands in for tight_layout, which measures every
    text of the figure, several times over: about a third of a figure's drawing time."""
    w, h = fig.get_size_inches()
    gs = next((a.get_subplotspec().get_topmost_subplotspec().get_gridspec()
               for a in fig.axes if a.get_subplotspec()), None)
    ncols, nrows = (gs.ncols, gs.nrows) if gs is not None else (1, 1)
    aw = (w - left - right - wspace * (ncols - 1)) / ncols  # one axes' width and height
    ah = (h - bottom - top - hspace * (nrows - 1)) / nrows
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        wspace=wspace / aw, hspace=hspace / ah)


def save(fig, path: str | os.PathLike, dpi: int = 100) -> Path:
    """Write ``fig`` (format from the suffix, default png). PNGs are drawn on Agg directly and
    encoded as RGB with zlib level 1 (see _write_png)."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    from ..io import atomic_write

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        # tight_layout() already placed the axes; without this savefig draws everything twice
        fig.set_layout_engine(None)
    if fmt == "png":
        atomic_write(path, lambda tmp: _write_png(fig, tmp, dpi))
    else:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt))
    return path


def _write_png(fig, target, dpi) -> None:
    """Draw on an Agg canvas and encode its pixels as RGB (the figures are opaque: a quarter less
    to filter and compress than RGBA) with zlib level 1 (about a third of the default's encoding
    time for files ~25 % larger)."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[..., :3]
    Image.fromarray(np.ascontiguousarray(rgb)).save(target, format="png", compress_level=1)
