"""report.html of a test-sized run: offline (plotly.js beside the page), every figure a valid
plotly figure (plotly's own schema), and the drawn numbers equal to the run's files read here
independently (map.npz, summary.json, the CSVs, the robot file)."""
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

import freeswing as fs
from freeswing.report import RunData, build_report, check_mode
from freeswing.voxelmap import VoxelMap

from page_specs import page_specs


@pytest.fixture(scope="module")
def page(tiny_html):
    out, s = tiny_html
    html = (out / "report.html").read_text()
    return out, s, html, page_specs(html)


def test_offline_page_with_plotly_js_beside_it(page):
    import plotly

    out, s, html, specs = page
    js = out / "plotly.min.js"
    assert js.read_bytes() == (Path(plotly.__file__).parent / "package_data" / "plotly.min.js").read_bytes()
    assert re.findall(r"<script src='([^']+)'", html) == ["plotly.min.js"]
    # nothing is fetched from the network: no absolute URL in any src/href
    assert not re.search(r"(src|href)\s*=\s*['\"]?(https?:)?//", html)
    assert html.count("class='fs-plot'") == len(specs) >= 8
    assert {"lock", "stage1", "stage2", "excursion", "arm", "workspace", "profile-near", "traj-near",
            "traj-far"} <= set(specs)
    assert "report.html" in s["files"] and "plotly.min.js" in s["files"]


def test_every_figure_passes_plotly_validation(page):
    import plotly.graph_objects as go

    for key, spec in page[3].items():
        go.Figure(spec)  # raises on any property plotly does not know


def test_cloud_is_the_maps_reachable_cells(page):
    out, s, _, specs = page
    ws = specs["workspace"]
    vmap = VoxelMap.load(out / "map.npz")
    reach = np.argwhere(np.isfinite(vmap.ikpi))
    assert len(reach) <= 30_000  # no merging at this size: one point per cell
    cloud = [t for t in ws["data"] if t.get("legendgroup") == "cloud"]
    P = np.concatenate([np.column_stack([t["x"], t["y"], t["z"]]) for t in cloud])
    U = np.concatenate([t["marker"]["color"] for t in cloud])
    centres = vmap.origin + vmap.cell * (reach + 0.5)
    order = lambda A: np.lexsort(np.round(A, 3).T[::-1])
    np.testing.assert_allclose(P[order(P)], centres[order(centres)], atol=1e-5)
    np.testing.assert_allclose(np.sort(U), np.sort(vmap.ikpi[tuple(reach.T)]), atol=1e-6)
    # the floor slider: each step leaves visible exactly the cells at or above its floor
    floor = ws["layout"]["sliders"][0]
    assert any("U_min" in st["label"] for st in floor["steps"])
    for st in floor["steps"]:
        level = float(st["label"].split()[0])
        vis, idx = st["args"]
        shown = sum(len(ws["data"][i]["x"]) for i, v in zip(idx, vis["visible"]) if v)
        assert shown == int(np.sum(vmap.ikpi[np.isfinite(vmap.ikpi)] >= level - 1e-6)), level


def test_section_planes_show_the_map_layers(page):
    out, _, _, specs = page
    ws = specs["workspace"]
    vmap = VoxelMap.load(out / "map.npz")
    for axis, slider in zip(range(3), ws["layout"]["sliders"][1:4]):
        steps = slider["steps"]
        assert steps[0]["label"] == "off" and len(steps) > 1
        for st in steps[1:]:
            pos = float(st["label"].split()[0])
            k = int(np.floor((pos - vmap.origin[axis]) / vmap.cell))
            expect = np.take(vmap.ikpi, k, axis=axis).T
            got = np.asarray(st["args"][0]["surfacecolor"][0], float)
            np.testing.assert_allclose(got, expect, atol=1e-6)
            plane = np.asarray(st["args"][0]["xyz"[axis]][0], float)
            assert np.all(np.isnan(plane) == np.isnan(expect))
            np.testing.assert_allclose(plane[np.isfinite(plane)], pos, atol=1e-5)


def test_paths_start_goal_drawn_from_the_summary(page):
    _, s, _, specs = page
    data = specs["workspace"]["data"]
    for t in s["tasks"]:
        group = [d for d in data if d.get("legendgroup") == f"task {t['name']}" and d["type"] == "scatter3d"
                 and d.get("mode", "").startswith("lines")]
        drawn = {d["name"]: np.column_stack([d["x"], d["y"], d["z"]]) for d in group}
        np.testing.assert_allclose(drawn["improved A*, reduced"], t["path"]["waypoints"], atol=1e-5)
        np.testing.assert_allclose(drawn["improved A*"], t["path_unreduced"]["waypoints"], atol=1e-5)
        np.testing.assert_allclose(drawn["traditional A*"], t["compare"][0]["waypoints"], atol=1e-5)
        np.testing.assert_allclose(drawn["straight line"], [t["start"], t["goal"]], atol=1e-5)


def test_excursion_is_the_end_effectors_distance_from_the_pose_at_failure(page, tiny_data):
    """The excursion figure's healthy-joint stage is |FK(q(t)) - p_failure| of the stage's joint
    angles (the robot's FK here, from the CSV's angles), on the clock that follows the
    underactuated stage; a scenario's bound is drawn as a line at its value."""
    from freeswing.report.interactive import excursion_interactive

    out, s, _, specs = page
    ex = {t["name"]: t for t in specs["excursion"]["data"]}
    p1 = np.genfromtxt(out / "adjust_passive.csv", delimiter=",", names=True)
    p2 = np.genfromtxt(out / "adjust_healthy.csv", delimiter=",", names=True)
    robot = tiny_data.robot
    Q = np.radians(np.column_stack([p2[f"J{i + 1}_deg"] for i in range(robot.n)]))
    dist = np.linalg.norm(robot.positions(Q) - np.asarray(s["pose_at_failure"]["position_m"]), axis=1)
    h = ex["healthy-joint stage"]
    np.testing.assert_allclose(h["y"], dist, atol=1e-4)
    np.testing.assert_allclose(h["x"], p1["t_s"][-1] + p2["t_s"], atol=1e-4)
    np.testing.assert_allclose(ex["underactuated stage"]["y"], p1["ee_excursion_m"], atol=1e-5)
    bound = s["adjustment"].get("max_ee_excursion_bound_m")
    assert len(specs["excursion"]["layout"].get("shapes", [])) == (bound is not None)
    f = excursion_interactive(tiny_data.series["adjust_passive.csv"], tiny_data.series["adjust_healthy.csv"], 0.25,
                              s["adjustment"]["healthy_max_ee_excursion_m"])
    (line,) = f.spec["layout"]["shapes"]
    assert line["y0"] == line["y1"] == 0.25 and "0.25" in f.spec["layout"]["annotations"][0]["text"]


def test_arm_animation_follows_the_trajectory(page):
    """The end of the drawn arm is the end-effector the trajectory CSV records (the C++ FK
    along the path), and every link keeps its length in every frame (a rigid DH chain)."""
    out, s, _, specs = page
    arm = specs["arm"]
    frames = arm["frames"]
    assert {f["group"] for f in frames} == {"underactuated stage", "healthy-joint stage", "task near", "task far"}
    tr = np.genfromtxt(out / "trajectory_far.csv", delimiter=",", names=True)
    ee_csv = np.column_stack([tr["x_m"], tr["y_m"], tr["z_m"]])
    far = [f for f in frames if f["group"] == "task far"]
    assert 2 <= len(far) <= 60
    tips = np.array([[f["data"][0][c][-1] for c in "xyz"] for f in far])
    # each drawn tip is one of the recorded samples, the first and last among them
    d = np.linalg.norm(tips[:, None] - ee_csv[None], axis=2).min(axis=1)
    assert d.max() < 1e-4
    np.testing.assert_allclose(tips[[0, -1]], ee_csv[[0, -1]], atol=1e-4)
    # the end-effector trace of a frame runs from the motion's start to its tip
    last = far[-1]["data"][1]
    np.testing.assert_allclose([last[c][-1] for c in "xyz"], tips[-1], atol=1e-6)
    L = [np.linalg.norm(np.diff(np.column_stack([f["data"][0][c] for c in "xyz"]), axis=0), axis=1) for f in frames]
    np.testing.assert_allclose(np.std(L, axis=0), 0, atol=1e-4)
    assert len(arm["layout"]["sliders"][0]["steps"]) <= 80


def test_joint_limit_bands_are_the_robot_files_limits(page):
    """Shaded bands start at the limits written in the robot file (read here with PyYAML)."""
    _, s, _, specs = page
    doc = yaml.safe_load(fs.data_path("robots", "ssrms_bupt.yaml").read_text())
    limits = [j["limits_deg"] for j in doc["joints"]]
    fig = specs["traj-far"]
    n = len(limits)
    # panel k = row (joint) * 3 + column (angle, rate, acceleration); angle bands on y{3 j + 1}
    for j, (lo, hi) in enumerate(limits):
        yref = "y" + ("" if j == 0 else str(3 * j + 1))
        ys = sorted({(sh["y0"], sh["y1"]) for sh in fig["layout"]["shapes"] if sh["yref"] == yref})
        assert ys[0][1] == pytest.approx(lo) and ys[1][0] == pytest.approx(hi), (j, ys)
    assert len(fig["data"]) == 3 * n


def test_lock_angle_curve_and_tied_band(page):
    _, s, _, specs = page
    fig = specs["lock"]
    la = s["lock_angle"]
    mean = next(d for d in fig["data"] if d["name"] == "mean volume")
    x, y = np.asarray(mean["x"], float), np.asarray(mean["y"], float)
    ok = np.isfinite(x)
    cands = sorted(la["candidates"], key=lambda c: c["angle_deg"])
    np.testing.assert_allclose(x[ok], [c["angle_deg"] for c in cands], atol=1e-4)
    np.testing.assert_allclose(y[ok], [c["volume_m3"] for c in cands], rtol=1e-6)
    tied = [c["angle_deg"] for c in cands if c["tied"]]
    for a in tied:  # every tied angle lies inside a shaded band
        assert any(sh["x0"] <= a <= sh["x1"] for sh in fig["layout"]["shapes"])
    star = next(d for d in fig["data"] if d["name"].startswith("chosen"))
    assert star["x"][0] == pytest.approx(la["best_angle_deg"])
    rule = la["choice"]["rule"]  # the legend names the rule that chose
    assert ("least joint motion" if rule == "nearest" else "best IKPI") in star["name"]


def test_same_run_same_page(tiny_data, tmp_path):
    a = build_report(tmp_path / "a", tiny_data, "html")
    build_report(tmp_path / "b", tiny_data, "html")
    assert (tmp_path / "a" / "report.html").read_bytes() == (tmp_path / "b" / "report.html").read_bytes()
    assert a == ["plotly.min.js", "report.html"]


def test_no_figures_mode_writes_the_numbers_only(tiny_data, tmp_path):
    files = build_report(tmp_path, tiny_data, "none")
    html = (tmp_path / "report.html").read_text()
    assert files == ["report.html"] and not (tmp_path / "plotly.min.js").exists()
    assert "<script" not in html and "Stage times" in html and "tiny_j2" in html


def test_bad_figure_mode_is_named(capsys):
    from freeswing.cli import main

    with pytest.raises(ValueError, match="figures: expected one of html, png, both, none"):
        check_mode("pdf")
    with pytest.raises(SystemExit) as e:
        main(["treat", "x.yaml", "--out", "o", "--figures", "pdf"])
    assert e.value.code == 2 and "--figures" in capsys.readouterr().err


def test_report_command_rewrites_a_folder(tiny_html, tiny_scenario, tmp_path, capsys):
    """`freeswing report` on a run's files (as the compiled app leaves them: no page) gives the
    page the treatment wrote, as a new run whose manifest lists it."""
    import json
    import shutil

    from freeswing.cli import main

    src, s = tiny_html
    run = tmp_path / "run"
    shutil.copytree(src, run)
    (run / "report.html").unlink()
    (run / "plotly.min.js").unlink()
    assert main(["report", str(run), "--scenario", str(tiny_scenario), "--figures", "html"]) == 0
    assert (run / "report.html").read_text() == (src / "report.html").read_text()
    m = json.loads((run / "manifest.json").read_text())
    names = {f["name"] for f in m["files"]}
    assert m["tool"] == "freeswing report" and {"report.html", "plotly.min.js", "summary.json", "map.npz"} <= names
    assert names == {p.name for p in run.iterdir()} - {"manifest.json"}
    # the PNGs of a former report (say --figures both) go
    (run / "task_near").mkdir()
    for f in ("fig3_lock_angle.png", "task_near/fig9_paths.png"):
        (run / f).write_bytes(b"\x89PNG old")
    assert main(["report", str(run), "--scenario", str(tiny_scenario), "--figures", "html"]) == 0
    assert not list(run.rglob("*.png")) and not (run / "task_near").exists()
    assert {f["name"] for f in json.loads((run / "manifest.json").read_text())["files"]} == names
    assert main(["report", str(tmp_path / "nowhere"), "--scenario", str(tiny_scenario)]) == 2
    assert "summary.json" in capsys.readouterr().err
    # a folder without a manifest (not a run) is written in place
    loose = tmp_path / "loose"
    loose.mkdir()
    for f in ["summary.json", "map.npz"] + [f for f in s["files"] if f.endswith(".csv")]:
        shutil.copy(src / f, loose / f)
    assert main(["report", str(loose), "--scenario", str(tiny_scenario), "--figures", "none"]) == 0
    assert (loose / "report.html").is_file() and not (loose / "manifest.json").exists()

def test_png_jobs_in_the_pool_from_a_plain_script(tiny_html, tmp_path):
    """Two of the static figures through the process pool (the whole set: test_browser.py),
    started from a script without an `if __name__ == "__main__"` guard: the workers must not
    run the script again (it prints once) and the PNGs are whole."""
    import subprocess
    import sys

    from PIL import Image

    script = tmp_path / "plain.py"
    script.write_text(f"""
import freeswing as fs
from freeswing.report import RunData
from freeswing.report.static import StaticRender, static_jobs
d = RunData.from_folder({str(tiny_html[0])!r}, {str(fs.data_path("robots", "ssrms_bupt.yaml"))!r})
jobs = [j for j in static_jobs(d) if j.func.__name__ in ("lock_angle_png", "trajectory_png")][:2]
out = StaticRender({str(tmp_path)!r}, jobs, workers=2).wait()
print("RAN", *[f for imgs in out.values() for _, f in imgs])
""")
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RAN")]
    assert len(lines) == 1, p.stdout
    names = lines[0].split()[1:]
    assert len(names) == 2 and "freeswing:" not in p.stderr and "Warning" not in p.stderr, p.stderr
    for f in names:
        with Image.open(tmp_path / f) as im:
            assert im.format == "PNG" and im.size[0] > 500


def test_obstacles_of_the_summary_are_drawn(tiny_data, tmp_path):
    """Obstacles listed in the summary (collision.obstacles, as the treatment writes them) appear
    in the workspace and the arm figures, where they are."""
    import copy

    d = copy.copy(tiny_data)
    d.obstacles = [
        {"name": "truss", "kind": "box", "center": [3, 3, 1], "rotation": np.eye(3).tolist(), "size": [1, 2, 0.5]},
        {"name": "tank", "kind": "sphere", "center": [-2, 1, 0], "rotation": np.eye(3).tolist(), "radius": 0.8}]
    build_report(tmp_path, d, "html")
    specs = page_specs((tmp_path / "report.html").read_text())
    for key in ("workspace", "arm"):
        meshes = {t["name"]: t for t in specs[key]["data"] if t["type"] == "mesh3d"}
        assert set(meshes) == {"truss", "tank"}
        box = np.column_stack([meshes["truss"][c] for c in "xyz"])
        np.testing.assert_allclose(box.min(0), [2.5, 2.0, 0.75], atol=1e-6)
        np.testing.assert_allclose(box.max(0), [3.5, 4.0, 1.25], atol=1e-6)
        ball = np.column_stack([meshes["tank"][c] for c in "xyz"])
        np.testing.assert_allclose(np.linalg.norm(ball - [-2, 1, 0], axis=1), 0.8, atol=1e-6)


def test_an_infeasible_run_still_gets_its_page(tiny_scenario, tmp_path):
    """No angle passes the thresholds: no adjustment, map or path; the page says so and every
    figure that can be drawn is (here none but the empty lock-angle study's)."""
    text = tiny_scenario.read_text().replace("manipulability: 100,", "manipulability: 1.0e12,")
    p = tmp_path / "infeasible.yaml"
    p.write_text(text)
    r = fs.treat(p, tmp_path / "out", figures="both", workers=1).result
    assert r.outcome.name == "infeasible" and r.status == 3
    html = (tmp_path / "out" / "report.html").read_text()
    assert "infeasible" in html and "Stage times" in html
    specs = page_specs(html)
    assert "workspace" not in specs and "arm" not in specs


def test_choice_and_stage_limits_on_the_page(page):
    """The page shows the chosen configuration and the other rule's runner-up (motion, IKPI,
    volume) and, per adjustment stage, the peak ratios to the limits and the excursion, with the
    summary's numbers."""
    out, s, html, _ = page
    ch = s["lock_angle"]["choice"]
    assert f"chosen ({ch['rule']})" in html
    assert f"{ch['winner']['motion_deg']:.1f}°" in html
    if ch.get("other_rule"):
        assert "first)" in html and f"{ch['other_rule']['motion_deg']:.1f}°" in html
    hs = s["adjustment"]["healthy_stage"]
    assert "healthy-joint motion" in html and f"{hs['duration_s']:.1f} s; peak speed" in html


def test_result_tables_are_the_written_csv_files(smaller_scenario):
    """The report draws from a TreatmentResult's tables or from a run's CSV files alike: the same
    files, the same columns in the same order, the same numbers (to the CSV's 10 digits)."""
    from freeswing import _core
    from freeswing.report.data import parse_csv, table_columns

    res = _core.treat(str(smaller_scenario))
    tables = table_columns(res.tables())
    files = dict(res.series_csv())
    assert list(tables) == list(files) and len(files) >= 3  # adjust_passive, adjust_healthy, a trajectory
    for name, text in files.items():
        written = parse_csv(text)
        assert list(tables[name]) == list(written), name
        for col, a in written.items():
            assert tables[name][col].shape == a.shape and len(a) > 1, (name, col)
            np.testing.assert_allclose(tables[name][col], a, rtol=1e-9, atol=1e-9, err_msg=f"{name} {col}")


def test_reachable_bands_figure_and_table_are_summary_json_s(page):
    """The adjustment section draws and tabulates summary.json's adjustment.reachable_bands: one
    row per healthy joint, its intervals, and the chosen angle (read back from the page here)."""
    import html as html_mod
    import json

    out, _, html, specs = page
    ad = json.loads((out / "summary.json").read_text())["adjustment"]
    bands = ad["reachable_bands"]
    # Six healthy joints, and all of them at once braked in motion (unless the brake is settled).
    assert len(bands) in (6, 7) and any(b["intervals_deg"] for b in bands)
    assert all("+" in b["active_joint"] for b in bands[6:])
    fig = specs["bands"]
    assert [t["name"] for t in fig["data"]] == [b["active_joint"] for b in bands]
    for t, b in zip(fig["data"], bands):
        x = [v for v in t["x"] if v is not None]
        np.testing.assert_allclose(np.reshape(x, (-1, 2)) if x else np.empty((0, 2)),
                                   np.reshape(b["intervals_deg"], (-1, 2)), rtol=0, atol=1e-9)
    line = fig["layout"]["shapes"][0]
    assert line["x0"] == line["x1"] == pytest.approx(ad["target_deg"], abs=1e-9)
    # The table: one row per joint, its intervals at 0.01°, and whether the chosen angle is inside.
    table = re.search(r"<table class='fs-bands'>(.*?)</table>", html, re.S).group(1)
    rows = re.findall(r"<tr><td>(J[\d+J]+)</td><td>(.*?)</td><td>(yes|no)</td>", table)
    assert [r[0] for r in rows] == [b["active_joint"] for b in bands]
    for (_, text, inside), b in zip(rows, bands):
        got = [tuple(map(float, m)) for m in re.findall(r"\[(-?[\d.]+), (-?[\d.]+)\]", html_mod.unescape(text))]
        np.testing.assert_allclose(np.reshape(got, (-1, 2)) if got else np.empty((0, 2)),
                                   np.reshape(b["intervals_deg"], (-1, 2)), atol=0.005 + 1e-9)
        t = ad["target_deg"]
        assert (inside == "yes") == any(lo - 1e-9 <= t <= hi + 1e-9 for lo, hi in b["intervals_deg"])
    assert rows[[b["active_joint"] for b in bands].index(ad["active_joint"])][2] == "yes"
