"""The atlas's report page: its heat maps hold the table's numbers cell for cell (read back from
the page as the browser does), the PNGs and plotly.js are there, and (slow tier) every map
renders in headless Chromium without console errors."""
import re

import numpy as np
import pytest

import freeswing as fs
from freeswing.atlas.mission import write_mission
from freeswing.atlas.options import resolve_options
from freeswing.atlas.report import write_report
from freeswing.plots.atlas import STATUS

from page_specs import page_specs

Q = [115.624920541, 76.0, 45.641606240, 105.431264912, -76.433979715, -82.051102988, -176.106940347]


@pytest.fixture(scope="module")
def atlas_page(tmp_path_factory):
    d = tmp_path_factory.mktemp("atlas_report")
    q2 = list(Q)
    q2[1] += 1.0
    m = write_mission(d / "m.csv", [0.0, 2.0, 3.5], [Q, q2, Q], [[0, 4, 0, 0, 0, 0, 0]] * 3)
    kw = dict(robot="ssrms_bupt", mission=m, joints=["J2", "J5"], samples=300, step_deg=15, seeds=1,
              dt=0.02, tasks=[{"name": "near", "goal": [4.5, 2.4, 0.3]}], map_cell=1.0, map_samples=3000)
    df = fs.atlas(scheduler="inline", progress=False, **kw)
    files = write_report(df, d / "report", df.attrs["atlas"], resolve_options(**kw), "both")
    return d / "report", files, df


def test_heat_maps_hold_the_table(atlas_page):
    folder, files, df = atlas_page
    assert files[-1] == "report.html"
    assert {"atlas_status_volume.png", "atlas_lock_angle.png", "plotly.min.js"} <= set(files)
    html = (folder / "report.html").read_text()
    specs = page_specs(html)
    assert set(specs) == {"atlas-status", "atlas-volume", "atlas-angle"}
    times = sorted(set(df["t_s"]))
    for key, col in (("atlas-status", "status"), ("atlas-volume", "volume_m3"), ("atlas-angle", "best_angle_deg")):
        tr = specs[key]["data"][0]
        assert list(tr["x"]) == times and tr["y"] == ["J2", "J5"]
        Z = np.asarray(tr["z"], float)
        for _, r in df.iterrows():
            z = Z[tr["y"].index(r["failed_joint"]), times.index(r["t_s"])]
            want = STATUS.index(r["status"]) if col == "status" else r[col]
            if np.isnan(want):
                assert np.isnan(z)
            else:
                assert z == pytest.approx(want, rel=1e-6)  # float32 in the page
            text = tr["text"][tr["y"].index(r["failed_joint"])][times.index(r["t_s"])]
            assert f"{r['failed_joint']} fails at t = {r['t_s']:g} s: {r['status']}" in text
    # The reasons table counts every row that is not done, once.
    section = html.split("Why rows are not done", 1)[1].split("</table>", 1)[0]
    counts = [int(n) for n in re.findall(r"<tr><td>(\d+)</td><td>", section)]
    assert sum(counts) == int((df["status"] != "done").sum()) > 0


@pytest.mark.slow
def test_every_heat_map_renders_in_the_browser(atlas_page):
    from test_browser import chrome, severe

    folder, _, _ = atlas_page
    d = chrome()
    try:
        d.set_script_timeout(120)
        d.get((folder / "report.html").as_uri())
        d.execute_async_script("""var done = arguments[arguments.length - 1];
            (function poll(){ var s = window.freeswingReport;
              if (s && s.done) done(true); else setTimeout(poll, 100); })();""")
        st = d.execute_script("return window.freeswingReport")
        assert st["errors"] == [] and st["rendered"] == st["total"] == 3, st
        cells = d.execute_script("""return Array.from(document.querySelectorAll('.fs-plot')).map(
            function(e){ return e.querySelectorAll('.hm, image').length; });""")
        assert min(cells) >= 1
        assert severe(d.get_log("browser")) == []
    finally:
        d.quit()
