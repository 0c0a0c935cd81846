"""Figure specs → JSON for plotly.js. numpy arrays become plotly.js typed arrays (base64 of the
raw little-endian bytes, ``{"dtype": "f4", "bdata": ..., "shape": "r, c"}``): compact, exact,
and fast to write and to parse. Floating-point arrays are sent as float32 (7 significant
digits, far below what a figure can show); NaN stays NaN (a gap)."""
from __future__ import annotations

import base64
import json
import math

import numpy as np

_DTYPES = {np.dtype("float32"): "f4", np.dtype("float64"): "f8", np.dtype("int8"): "i1",
           np.dtype("uint8"): "u1", np.dtype("int16"): "i2", np.dtype("uint16"): "u2",
           np.dtype("int32"): "i4", np.dtype("uint32"): "u4"}


def typed_array(a: np.ndarray) -> dict | list:
    """The plotly.js typed-array spec of a numpy array (a list for bool, str, object arrays)."""
    if a.dtype.kind == "f":
        a = a.astype("<f4", copy=False)
    elif a.dtype.kind in "iu":
        fits = a.size == 0 or (a.min() >= -2**31 and a.max() < 2**31)
        a = a.astype("<i4" if fits else "<f8", copy=False)
    else:
        return a.tolist()
    if a.size == 0:
        return []
    spec = {"dtype": _DTYPES[a.dtype.newbyteorder("=")],
            "bdata": base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")}
    if a.ndim > 1:
        spec["shape"] = ", ".join(map(str, a.shape))
    return spec


def _plain(x):
    """Replace numpy arrays and scalars (and non-finite floats) by JSON-able values."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return typed_array(x)
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def figure_json(spec: dict) -> str:
    """The figure spec as compact JSON, safe inside an HTML <script> element."""
    text = json.dumps(_plain(spec), separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text.replace("</", "<\\/")
