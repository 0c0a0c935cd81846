"""matplotlib for the static figures: the Agg backend (no display needed) and one saver that
writes the file whole or not at all."""
from __future__ import annotations

from pathlib import Path

from ..io import atomic_write


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, dpi: int = 100) -> Path:
    """Write ``fig`` (format from the suffix, default png) and close it. PNGs use zlib level 1:
    about a third of the encoding time of the default for files ~25 % larger."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        # tight_layout() already placed the axes; without this savefig draws everything twice
        fig.set_layout_engine(None)
    kw = {"pil_kwargs": {"compress_level": 1}} if fmt == "png" else {}
    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, **kw))
    finally:
        pyplot().close(fig)
    return path
