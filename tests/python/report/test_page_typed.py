"""The report is drawn from a typed TreatmentResult: the run's own, or its summary.json read back
by the C++ reader (fs.read_summary). The page drawn from either is the same bytes, on the
test-sized scenario and on its infeasible variant (no angle passes the thresholds): a check of the
reader against the run it read (every number the page prints comes through it). treat() draws
its report from the result alone and parses nothing back."""
import re
from pathlib import Path

import pytest

import freeswing as fs
from freeswing.report.page import render_page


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
    path.write_text(result.summary_json([("figures", 2.5)]))
    page_read = render_page(fs.read_summary(path).result)
    page_typed = render_page(result)
    assert page_typed.encode() == page_read.encode()
    # The rows drawn are there (not two empty pages alike).
    for text in ("sets A / B / C", "Stage times", "ssrms_bupt", "tiny_j2", result.outcome.name):
        assert text in page_typed
    done = result.outcome.name == "done"
    assert ("reachable cells" in page_typed) == done and ("settles at" in page_typed) == done
    assert ("healthy-joint motion" in page_typed) == done and ("joint trajectory" in page_typed) == done
    assert ("chosen (nearest)" in page_typed) == done and ("reachable lock angles" in page_typed) == done
    assert ">figures<" not in page_typed  # the times measured outside the pipeline are not rows


def test_treat_parses_nothing_back():
    """treat(), the report, the map's metadata and the CLIs' printouts read the typed results: no
    JSON parsing there (summary.json is read back by RunData.from_folder through the C++ reader,
    fs.read_summary)."""
    root = Path(fs.__file__).parent
    files = [root / "treatment.py", root / "dwwikp.py", *(root / "cli" / f"{c}.py" for c in ("treat", "adjust", "plan",
             "lock_angle", "map")), *sorted((root / "report").glob("*.py"))]
    found = [f.name for f in files if re.search(r"json\.loads?\(", f.read_text())]
    assert found == [], found


def test_written_report_equals_the_report_rebuilt_from_the_files(tiny_treated, tmp_path):
    """The whole report.html that treat() writes from the typed result (figures included) is the
    same bytes as the one drawn from what it wrote to disk: summary.json, the CSV series and
    map.npz (RunData.from_folder: summary.json read back into a TreatmentResult)."""
    from freeswing.report import RunData, build_report

    out, _ = tiny_treated
    data = RunData.from_folder(out, fs.data_path("robots", "ssrms_bupt.yaml"))
    build_report(tmp_path, data, "html")
    written = (out / "report.html").read_bytes()
    assert b"fs-plot" in written and b"sets A / B / C" in written
    assert (tmp_path / "report.html").read_bytes() == written


@pytest.mark.slow
def test_report_dir_redraws_every_file_of_the_run_byte_for_byte(tiny_scenario, tmp_path):
    """`figures="both"`: the page and every PNG that treat() draws from the run's typed result are
    the same bytes as those `freeswing report DIR` draws from the files (summary.json through the
    C++ reader, the CSV series, map.npz), PNG workers and all (about 6 s of CPU)."""
    from freeswing.report import RunData, build_report

    t = fs.treat(tiny_scenario, tmp_path / "run", figures="both", workers=2)
    data = RunData.from_folder(t.folder, fs.data_path("robots", "ssrms_bupt.yaml"))
    files = build_report(tmp_path / "redo", data, "both", workers=2)
    pngs = [f for f in files if f.endswith(".png")]
    assert len(pngs) >= 10 and "report.html" in files
    for f in files:
        assert (tmp_path / "redo" / f).read_bytes() == (t.folder / f).read_bytes(), f
