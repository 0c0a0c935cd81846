"""The report page drawn from the typed TreatmentResult is the same bytes as the page drawn from
summary.json read back from disk, on the test-sized scenario and on its
infeasible variant (no angle passes the thresholds). The typed path gets a summary with every
field it should read from the result removed, so a field still read from the dict would change
the page (or raise) and fail the comparison."""
import json

import pytest

import freeswing as fs
from freeswing.report.page import render_page

# What render_page reads from the result when it has one (the rest is still the summary's).
TYPED_TOP = ("robot", "failed_joint", "status", "message", "adjustment", "map", "tasks", "stage_times_s")
TYPED_NOT_YET = ("reachable_bands", "target_deg")  # the adjustment's, from the summary for now
TYPED_LOCK = ("set_a_count", "set_b_count", "set_c_count", "best_angle_deg", "best_configuration_deg",
              "best_indices", "samples")


@pytest.fixture(params=["done", "infeasible"])
def result(request, tiny_result, tiny_scenario, tmp_path):
    if request.param == "done":
        return tiny_result
    p = tmp_path / "infeasible.yaml"  # 0.2 s: the run stops after the lock-angle study
    p.write_text(tiny_scenario.read_text().replace("manipulability: 100,", "manipulability: 1.0e12,"))
    r = fs._core.treat(str(p), str(fs.data_path()))
    assert r.outcome.name == "infeasible"
    return r


def test_page_from_typed_result_is_byte_identical_to_page_from_summary_json(result, tmp_path):
    path = tmp_path / "summary.json"
    path.write_text(result.summary_json())
    from_json = json.loads(path.read_text())
    page_json = render_page(from_json)

    stripped = {k: v for k, v in from_json.items() if k not in TYPED_TOP}
    stripped["lock_angle"] = {k: v for k, v in from_json["lock_angle"].items() if k not in TYPED_LOCK}
    if from_json.get("adjustment"):  # still read from the summary: the bands table and its target
        stripped["adjustment"] = {k: from_json["adjustment"][k] for k in TYPED_NOT_YET}
    page_typed = render_page(stripped, result=result)

    assert page_typed.encode() == page_json.encode()
    # The rows the typed path draws are there (not two empty pages alike).
    for text in ("sets A / B / C", "Stage times", "ssrms_bupt", "lock_angle", result.outcome.name):
        assert text in page_typed
    done = result.outcome.name == "done"
    assert ("reachable cells" in page_typed) == done and ("settles at" in page_typed) == done
    assert ("healthy-joint motion" in page_typed) == done and ("joint trajectory" in page_typed) == done
    # The stripped summary alone lacks them: the typed rows came from the result.
    assert render_page(stripped).encode() != page_json.encode()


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
