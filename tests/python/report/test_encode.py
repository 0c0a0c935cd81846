"""Figure JSON: numpy arrays as plotly.js typed arrays that decode to the same numbers."""
import json

import numpy as np

from freeswing.report.encode import figure_json

from page_specs import decode


def test_typed_arrays_round_trip():
    x = np.linspace(-3, 3, 7)
    m = np.arange(12, dtype=np.int64).reshape(3, 4)
    big = np.array([2**40, 1])
    spec = {"data": [{"x": x, "z": m, "b": big, "s": np.array(["a", "b"]), "n": np.float64("nan"),
                      "k": np.int64(3), "t": np.bool_(True)}]}
    out = json.loads(figure_json(spec))
    d = out["data"][0]
    assert d["x"]["dtype"] == "f4" and d["z"]["dtype"] == "i4" and d["z"]["shape"] == "3, 4"
    back = decode(out)["data"][0]
    np.testing.assert_array_equal(back["x"], x.astype(np.float32))
    np.testing.assert_array_equal(back["z"], m)
    np.testing.assert_array_equal(back["b"], big)  # beyond int32: sent as float64, exact here
    assert d["s"] == ["a", "b"] and d["n"] is None and d["k"] == 3 and d["t"] is True


def test_safe_inside_a_script_element():
    text = figure_json({"layout": {"title": "</script><b>"}})
    assert "</script>" not in text and json.loads(text.replace("<\\/", "</"))["layout"]["title"] == "</script><b>"
