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


def fast_rc():
    """A context in which figures draw faster and look the same: titles sit at the top of their
    axes (matplotlib otherwise measures every tick label of the axes at each draw to see whether
    one pokes above it; ours never do)."""
    import matplotlib

    return matplotlib.rc_context({"axes.titley": 1.0})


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


def few_ticks(fig, nbins: int = 6) -> None:
    """At most ``nbins`` + 1 ticks on every axis of ``fig`` placed by matplotlib's default
    locator (2-D, 3-D and colour bars; fixed, log and hidden ticks are left alone), and none
    outside the view: the default locator makes one beyond each end, which is never drawn but
    is still built, formatted and measured. A tick with its label is the dearest artist of a
    figure; about 6 per axis, not 9, still reads at a glance."""
    from matplotlib import ticker

    class InView(ticker.MaxNLocator):
        def __call__(self):
            lo, hi = sorted(self.axis.get_view_interval())
            locs = super().__call__()
            tol = 1e-9 * (hi - lo)
            return locs[(locs >= lo - tol) & (locs <= hi + tol)]

    for ax in fig.axes:
        cb = getattr(ax, "_colorbar", None)
        for axis in (ax.xaxis, ax.yaxis, getattr(ax, "zaxis", None)):
            if axis is None:
                continue
            loc = axis.get_major_locator()
            if type(loc) not in (ticker.AutoLocator, ticker.MaxNLocator):
                continue
            n = getattr(loc, "_nbins", nbins)
            n = nbins if n == "auto" else n
            new = InView(nbins=min(n, nbins), steps=[1, 2, 2.5, 5, 10])
            if cb is not None and axis is cb.long_axis:
                cb.locator = new
            else:
                axis.set_major_locator(new)


def save(fig, path: str | os.PathLike, dpi: int = 100) -> Path:
    """Write ``fig`` (format from the suffix, default png). PNGs are drawn on Agg directly and
    their pixels written by write_png."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    from ..io import atomic_write

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        # tight_layout() already placed the axes; without this savefig draws everything twice
        fig.set_layout_engine(None)
    few_ticks(fig)
    if fmt == "png":
        write_png(path, canvas_pixels(fig, dpi))
    else:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt))
    return path


def canvas_pixels(fig, dpi=None):
    """The figure drawn on an Agg canvas: its pixels, (height, width, 3) uint8 RGB (the figures
    are opaque)."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if dpi is not None:
        fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3]


def png_bytes(rgb) -> bytes:
    """An RGB PNG of ``rgb`` ((height, width, 3) uint8): rows unfiltered, zlib level 1. PIL's
    encoder picks the best of five filters for every row, which costs more than the
    compression itself; a figure's flat backgrounds compress about as well without (the files
    are within ~10 % of PIL's at level 1, in ~60 % of the time)."""
    import struct
    import zlib

    import numpy as np

    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"png_bytes: expected (height, width, 3) uint8 pixels, got {rgb.shape} {rgb.dtype}")
    h, w, _ = rgb.shape
    rows = np.zeros((h, 3 * w + 1), np.uint8)  # column 0: each row's filter type, 0 = none
    rows[:, 1:] = rgb.reshape(h, 3 * w)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows.tobytes(), 1)) + chunk(b"IEND", b""))


def write_png(path: str | os.PathLike, rgb) -> Path:
    """Write the pixels ``rgb`` as a PNG file, whole or not at all (see png_bytes)."""
    from ..io import atomic_write

    data = png_bytes(rgb)
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))
