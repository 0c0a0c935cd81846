"""File writing that is whole or not at all: write to a temporary file beside the target and
rename it into place, so a crash never leaves a half-written result."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable


def atomic_write(path: str | os.PathLike, write: Callable[[str], Any]) -> Path:
    """Call ``write(tmp_path)`` and atomically move the temporary file to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def jsonable(x: Any) -> Any:
    """x with numpy values made plain Python and non-finite floats None (JSON has no NaN/Inf)."""
    import numpy as np

    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.floating,)):
        x = float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, float) and not np.isfinite(x):
        return None  # JSON has no NaN/Inf
    return x


DEG_PER_RAD = 180.0 / 3.14159265358979323846  # the core's kDegPerRad: x * it gives the degrees summary.json holds


def as_read_back(x: Any) -> Any:
    """A value as the core's JSON text reads back: non-finite floats as None, an integral float
    below 1e17 as an int (the serialiser writes 94.0 as "94"), arrays and tuples as lists. Values
    built from typed fields this way equal json.loads of the serialiser's text exactly."""
    import math

    import numpy as np

    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        if not math.isfinite(x):
            return None
        return int(x) if x.is_integer() and abs(x) < 1e17 else x
    if isinstance(x, np.ndarray):
        return [as_read_back(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [as_read_back(v) for v in x]
    if isinstance(x, dict):
        return {k: as_read_back(v) for k, v in x.items()}
    return x


def object_text(core_json: str, first: dict | None = None, last: dict | None = None) -> str:
    """The core serialiser's JSON object text with keys put before and after its own, unparsed
    (its numbers stay the core's text)."""
    body = core_json.strip()
    if not (body.startswith("{") and body.endswith("}")):
        raise ValueError("object_text: expected a JSON object")
    parts = [json.dumps(jsonable(first))[1:-1]] if first else []
    if body[1:-1].strip():
        parts.append(body[1:-1])
    if last:
        parts.append(json.dumps(jsonable(last))[1:-1])
    return "{" + ",".join(parts) + "}"


def write_json_text(path: str | os.PathLike, text: str) -> Path:
    """A JSON text (e.g. a result's to_json()) written whole, with a final newline."""
    def w(tmp: str) -> None:
        Path(tmp).write_text(text + "\n")

    return atomic_write(path, w)


def read_summary(folder: str | os.PathLike) -> dict:
    """A treatment folder's summary.json as a dict (the file's form, for tools; a run just made
    is read from its typed TreatmentResult instead)."""
    return json.loads((Path(folder) / "summary.json").read_text())


def write_json(path: str | os.PathLike, obj: Any) -> Path:
    def w(tmp: str) -> None:
        with open(tmp, "w") as f:
            json.dump(jsonable(obj), f, indent=2)
            f.write("\n")

    return atomic_write(path, w)
