"""The report drawn from the typed TreatmentResult is the report drawn from the files: its view
(report/view.py, built from the result's fields) holds the very numbers the core's serialiser
writes to summary.json, and the page drawn from either is the same bytes, on the test-sized
scenario and on its infeasible variant (no angle passes the thresholds). treat() draws its report
from the result alone (RunData without a summary) and parses nothing back."""
import json
import re
from pathlib import Path

import pytest

import freeswing as fs
from freeswing.report.page import render_page
from freeswing.report.view import run_view


@pytest.fixture(params=["done", "infeasible"])
def result(request, tiny_result, tiny_scenario, tmp_path):
    if request.param == "done":
        return tiny_result
    p = tmp_path / "infeasible.yaml"  # 0.2 s: the run stops after the lock-angle study
    p.write_text(tiny_scenario.read_text().replace("manipulability: 100,", "manipulability: 1.0e12,"))
    r = fs._core.treat(str(p), str(fs.data_path()))
    assert r.outcome.name == "infeasible"
    return r


def _same(view, ref, where="summary"):
    """Every key of the view is in the serialiser's JSON with the same value (exact numbers)."""
    if isinstance(view, dict):
        assert isinstance(ref, dict), where
        for k, v in view.items():
            assert k in ref, f"{where}.{k}: not in summary.json"
            _same(v, ref[k], f"{where}.{k}")
    elif isinstance(view, list):
        assert isinstance(ref, list) and len(view) == len(ref), where
        for i, (v, r) in enumerate(zip(view, ref)):
            _same(v, r, f"{where}[{i}]")
    else:
        assert type(view) is type(ref) and view == ref, f"{where}: {view!r} != {ref!r}"


def test_the_view_holds_the_serialisers_numbers(result, tmp_path):
    ref = json.loads(result.summary_json())
    view = run_view(result)
    _same(view, ref)
    # It holds what the report draws: the sections of a done run, the study of an infeasible one.
    done = result.outcome.name == "done"
    assert {"scenario", "robot", "lock_angle", "tasks", "stage_times_s"} <= set(view)
    assert ("adjustment" in view) == ("map" in view) == done
    if done:
        la = view["lock_angle"]
        assert la["choice"]["winner"] and la["choice"]["pareto"] and la["tied_configurations"]
        assert view["adjustment"]["reachable_bands"] and view["tasks"][0]["path"]["waypoints"]


def test_page_from_typed_result_is_byte_identical_to_page_from_summary_json(result, tmp_path):
    path = tmp_path / "summary.json"
    path.write_text(result.summary_json())
    page_json = render_page(json.loads(path.read_text()))
    page_typed = render_page(run_view(result))
    assert page_typed.encode() == page_json.encode()
    # The rows drawn are there (not two empty pages alike).
    for text in ("sets A / B / C", "Stage times", "ssrms_bupt", "tiny_j2", result.outcome.name):
        assert text in page_typed
    done = result.outcome.name == "done"
    assert ("reachable cells" in page_typed) == done and ("settles at" in page_typed) == done
    assert ("healthy-joint motion" in page_typed) == done and ("joint trajectory" in page_typed) == done
    assert ("chosen (nearest)" in page_typed) == done and ("reachable lock angles" in page_typed) == done


def test_treat_parses_nothing_back():
    """treat(), the report, the map's metadata and the CLIs' printouts read the typed results: no
    JSON parsing there (summary.json is read back only by RunData.from_folder, through
    io.read_summary)."""
    root = Path(fs.__file__).parent
    files = [root / "treatment.py", root / "dwwikp.py", *(root / "cli" / f"{c}.py" for c in ("treat", "adjust", "plan",
             "lock_angle", "map")), *sorted((root / "report").glob("*.py"))]
    found = [f.name for f in files if re.search(r"json\.loads?\(", f.read_text())]
    assert found == [], found


def test_written_report_equals_the_report_rebuilt_from_the_files(tiny_treated, tmp_path):
    """The whole report.html that treat() writes from the typed result (figures included) is the
    same bytes as the one drawn from what it wrote to disk: summary.json, the CSV series and
    map.npz (RunData.from_folder, no typed result)."""
    from freeswing.report import RunData, build_report

    out, _ = tiny_treated
    data = RunData.from_folder(out, fs.data_path("robots", "ssrms_bupt.yaml"))
    assert data.result is None
    build_report(tmp_path, data, "html")
    written = (out / "report.html").read_bytes()
    assert b"fs-plot" in written and b"sets A / B / C" in written
    assert (tmp_path / "report.html").read_bytes() == written
