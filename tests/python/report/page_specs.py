"""Reading report.html back the way the browser does: the embedded figure JSON, with plotly.js
typed arrays decoded by numpy (independent of the writer)."""
import base64
import json
import re

import numpy as np

_CODES = {"f4": "<f4", "f8": "<f8", "i1": "i1", "u1": "u1", "i2": "<i2", "u2": "<u2", "i4": "<i4", "u4": "<u4"}


def decode(x):
    if isinstance(x, dict) and "bdata" in x and "dtype" in x:
        a = np.frombuffer(base64.b64decode(x["bdata"]), dtype=_CODES[x["dtype"]])
        if "shape" in x:
            a = a.reshape([int(s) for s in x["shape"].split(",")])
        return a
    if isinstance(x, dict):
        return {k: decode(v) for k, v in x.items()}
    if isinstance(x, list):
        return [decode(v) for v in x]
    return x


def page_specs(html: str) -> dict:
    """figure id (without 'fig-') → decoded spec."""
    out = {}
    for fid, text in re.findall(r"<script type='application/json' id='fig-(.+?)-spec'>(.*?)</script>", html, re.S):
        out[fid] = decode(json.loads(text.replace("<\\/", "</")))
    return out
