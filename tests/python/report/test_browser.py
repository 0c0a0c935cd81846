"""The report in a real browser: headless Chromium (Debian's chromium + chromium-driver, through
selenium) opens report.html of a test-sized run from disk with no network, runs its scripts, and
every plot renders (plotly's graph elements in the DOM, WebGL canvases for the 3-D ones), the
sliders and the animation work, and the console stays free of errors. A full-page screenshot
is kept beside the report and, when FREESWING_ARTEFACTS names a folder (.ci/run sets it), there
as a CI artefact.

Slow tier: starting Chromium and software WebGL take several seconds."""
import base64
import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import freeswing as fs

from page_specs import page_specs

pytestmark = pytest.mark.slow


def chrome():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    driver = shutil.which("chromedriver") or "/usr/lib/chromium/chromedriver"
    binary = shutil.which("chromium") or shutil.which("chromium-browser")
    if not (Path(driver).exists() and binary):
        pytest.fail("headless Chromium is needed: apt-get install chromium chromium-driver (tools/setup.sh does)")
    o = webdriver.ChromeOptions()
    o.binary_location = binary
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--enable-unsafe-swiftshader",
              "--use-angle=swiftshader", "--window-size=1280,1000", "--hide-scrollbars"):
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=o)


@pytest.fixture(scope="module")
def report(tiny_scenario, tmp_path_factory):
    """The tiny run with both kinds of figures (the PNGs from the process pool)."""
    out = tmp_path_factory.mktemp("tiny_both")
    t = fs.treat(tiny_scenario, out, figures="both", workers=2)
    assert t.result.outcome.name == "done", t.result.message
    return out, dict(t.summary(), files=list(t.files))


@pytest.fixture(scope="module")
def browser(report):
    d = chrome()
    d.set_script_timeout(180)
    d.get((report[0] / "report.html").as_uri())
    # wait for the loader: every figure rendered or failed
    d.execute_async_script("""
        var done = arguments[arguments.length - 1];
        (function poll(){ var s = window.freeswingReport;
          if (s && s.done) done(true); else setTimeout(poll, 100); })();""")
    yield d
    d.quit()


def severe(logs):
    return [e for e in logs if e["level"] == "SEVERE"]


def test_every_plot_renders_without_console_errors(report, browser):
    d = browser
    st = d.execute_script("return window.freeswingReport")
    n = d.execute_script("return document.querySelectorAll('.fs-plot').length")
    assert st["errors"] == [] and st["rendered"] == st["total"] == n >= 8, st
    plots = d.execute_script("""
        return Array.from(document.querySelectorAll('.fs-plot')).map(function(e){ return {
          id: e.id, plotly: e.classList.contains('js-plotly-plot'), rendered: e.getAttribute('data-rendered'),
          svg: e.querySelectorAll('.main-svg').length, traces: (e._fullData || []).length,
          scene: !!(e._fullLayout && e._fullLayout.scene), canvas: e.querySelectorAll('canvas').length,
          height: e.getBoundingClientRect().height}; });""")
    for p in plots:
        assert p["plotly"] and p["rendered"] == "1" and p["svg"] >= 1 and p["traces"] >= 1 and p["height"] > 200, p
        if p["scene"]:  # 3-D figures draw with WebGL
            assert p["canvas"] >= 1, p
    assert {p["id"] for p in plots if p["scene"]} == {"fig-arm", "fig-workspace"}
    # the end-effector excursion of the adjustment: both stages drawn as SVG lines
    ex = d.execute_script("""var e = document.getElementById('fig-excursion');
        return e ? {traces: e._fullData.map(function(t){ return t.name; }),
                    paths: e.querySelectorAll('.scatterlayer .trace path.js-line').length} : null;""")
    assert ex == {"traces": ["underactuated stage", "healthy-joint stage"], "paths": 2}, ex
    # the static PNGs load too
    imgs = d.execute_script("""return Array.from(document.images).map(function(i){
        i.loading = 'eager'; return [i.getAttribute('src'), i.complete, i.naturalWidth]; });""")
    assert len(imgs) == sum(1 for f in report[1]["files"] if f.endswith(".png"))
    d.execute_script("document.querySelectorAll('details').forEach(function(x){ x.open = true; })")
    d.execute_async_script("""
        var done = arguments[arguments.length - 1];
        Promise.all(Array.from(document.images).map(function(i){
          return i.complete ? 0 : new Promise(function(r){ i.onload = i.onerror = r; }); })).then(done);""")
    widths = d.execute_script("return Array.from(document.images).map(function(i){ return i.naturalWidth; })")
    assert min(widths) > 100, imgs
    assert severe(d.get_log("browser")) == []


def test_sliders_and_animation_work_in_the_browser(report, browser):
    d = browser
    # the z section plane's 3rd position, then the IKPI floor at U_min, as the sliders do it
    res = d.execute_async_script("""
        var done = arguments[arguments.length - 1];
        var gd = document.getElementById('fig-workspace');
        var z = gd.layout.sliders[3].steps[3], floor = gd.layout.sliders[0].steps.filter(function(s){
            return s.label.indexOf('U_min') >= 0; })[0];
        Plotly.restyle(gd, z.args[0], z.args[1]).then(function(){
          return Plotly.restyle(gd, floor.args[0], floor.args[1]); }).then(function(){
          var t = gd._fullData[z.args[1][0]];
          done({section: t.visible, rows: t.surfacecolor.length, hidden: gd.data.filter(function(x){
              return x.legendgroup === 'cloud' && x.visible === false; }).length,
                floorHidden: floor.args[0].visible.filter(function(v){ return !v; }).length});
        }, function(e){ done({error: String(e)}); });""")
    assert res.get("section") is True and res["rows"] > 0, res
    assert res["hidden"] == res["floorHidden"] > 0, res
    # the figure keeps its own height through the restyles (plotly.js 4 shrank a responsive one
    # in an unsized div to 200 px)
    h = d.execute_script("return document.getElementById('fig-workspace')._fullLayout.height")
    assert h == page_specs((report[0] / "report.html").read_text())["workspace"]["layout"]["height"]
    # jump the arm to the last frame: the drawn links are that frame's
    res = d.execute_async_script("""
        var done = arguments[arguments.length - 1];
        var gd = document.getElementById('fig-arm');
        var f = gd._transitionData._frames[gd._transitionData._frames.length - 1];
        Plotly.animate(gd, [f.name], {mode: 'immediate', frame: {duration: 0, redraw: true},
                                      transition: {duration: 0}}).then(function(){
          done({name: f.name, drawn: Array.from(gd._fullData[0].x)}); },
          function(e){ done({error: String(e)}); });""")
    assert "error" not in res, res
    frames = page_specs((report[0] / "report.html").read_text())["arm"]["frames"]
    last = next(f for f in frames if f["name"] == res["name"])
    assert res["name"] == frames[-1]["name"]
    np.testing.assert_allclose(res["drawn"], last["data"][0]["x"], atol=1e-6)
    assert not np.allclose(res["drawn"], frames[0]["data"][0]["x"], atol=1e-3)
    assert severe(d.get_log("browser")) == []


def test_screenshot_is_kept_as_an_artefact(report, browser):
    from PIL import Image

    d = browser
    # the whole page through the DevTools protocol (a window screenshot stops at the viewport)
    # in tiles (one capture taller than the GPU's texture limit wraps around), stitched here
    size = d.execute_cdp_cmd("Page.getLayoutMetrics", {})["cssContentSize"]
    w, h = int(size["width"]), int(min(size["height"], 30000))
    page = Image.new("RGB", (w, h), "white")
    for y in range(0, h, 2000):
        th = min(2000, h - y)
        png = d.execute_cdp_cmd("Page.captureScreenshot", {
            "format": "png", "captureBeyondViewport": True,
            "clip": {"x": 0, "y": y, "width": w, "height": th, "scale": 1}})
        page.paste(Image.open(io.BytesIO(base64.b64decode(png["data"]))).convert("RGB"), (0, y))
    shot = report[0] / "report_screenshot.png"
    page.save(shot)
    art = os.environ.get("FREESWING_ARTEFACTS")
    if art:
        Path(art).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(art) / "report_screenshot.png")
    im = np.asarray(Image.open(shot).convert("RGB"))
    assert im.shape[0] == h > 6000 and im.shape[1] == w >= 1200
    # the 3-D workspace was drawn: its box in the page shows many colours (not a blank canvas)
    r = d.execute_script("var b = document.querySelector('#fig-workspace canvas').getBoundingClientRect();"
                         "return [b.top + window.scrollY, b.left, b.height, b.width];")
    top, left, hh, ww = (int(x) for x in r)
    crop = im[top:top + hh, left:left + ww].reshape(-1, 3)
    assert len(np.unique(crop // 8, axis=0)) > 50
