"""Where the packaged robots and scenarios live (in the source tree or the installed wheel)."""
from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def data_dir() -> Path:
    """The data folder: ``freeswing/data`` in a wheel, ``<repo>/data`` in a source checkout."""
    for cand in (_HERE / "data", _HERE.parent.parent / "data"):
        if (cand / "robots").is_dir():
            return cand
    raise FileNotFoundError("freeswing data folder not found (robots/, scenarios/)")


def data_path(*parts: str) -> Path:
    """Path of a packaged file, e.g. ``data_path('robots', 'ssrms_bupt.yaml')``."""
    p = data_dir().joinpath(*parts)
    if not p.exists():
        raise FileNotFoundError(f"no packaged file {'/'.join(parts)} in {data_dir()}")
    return p
