"""The whole treatment: the invariants checked independently (FK of the trajectory against the
path, the map's cells along the path), the compiled app against the Python pipeline, and bad
scenario files. The default tier checks the test-sized copy of the paper's case, the slow tier
also the packaged scenario itself (the `treated` fixture, tests/python/conftest.py)."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import freeswing as fs
from freeswing.voxelmap import VoxelMap
from numpy_geometry import seg_seg
from toppra_check import toppra_written_time

SCEN = fs.data_path("scenarios", "paper_j2.yaml")
REPO = Path(__file__).resolve().parents[3]


def app_path():
    """The app built with the freeswing under test: the source tree's dev build when freeswing is
    imported from python/, else the one installed beside this Python (pip install .)."""
    from_source = Path(fs.__file__).resolve().is_relative_to(REPO / "python")
    cands = [os.environ.get("FREESWING_TREAT")]
    cands += ([REPO / "build" / "dev" / "freeswing-treat"] if from_source else
              [Path(sys.executable).parent / "freeswing-treat", shutil.which("freeswing-treat")])
    for p in cands:
        if p and Path(p).exists():
            return str(p)
    pytest.fail("freeswing-treat is not built (it should come with the package)")


def seg_dist(p, a, b):
    u = b - a
    t = np.clip(np.dot(p - a, u) / max(np.dot(u, u), 1e-300), 0, 1)
    return np.linalg.norm(p - (a + t * u))


def test_treatment_files(treated):
    _, out, s = treated
    for f in ("summary.json", "report.html", "map.npz", "map.vti", "lock_angle.csv", "adjust_passive.csv",
              "adjust_healthy.csv", "plotly.min.js"):
        assert (out / f).exists(), f
    html = (out / "report.html").read_text()  # the interactive report (PNGs: tests/python/report)
    assert "Stage times" in html and html.count("class='fs-plot'") >= 8
    assert set(s["stage_times_s"]) >= {"lock_angle", "underactuated", "healthy", "map", "planning", "trajectory"}
    # lock_angle.csv: the candidates of summary.json at the grid's own angles, with the choice's columns.
    import csv

    with open(out / "lock_angle.csv") as f:
        rows = list(csv.DictReader(f))
    la = s["lock_angle"]
    assert [float(r["angle_deg"]) for r in rows] == [c["angle_deg"] for c in la["candidates"]]
    # The packaged scenarios sweep by whole degrees: every angle written is an integer.
    assert all(float(r["angle_deg"]).is_integer() for r in rows) and float(la["best_angle_deg"]).is_integer()
    chosen = [r for r in rows if r["chosen"] == "1"]
    assert len(chosen) == 1 and float(chosen[0]["angle_deg"]) == la["best_angle_deg"]
    front = {m["angle_deg"] for m in la["choice"]["pareto"]}
    assert {float(r["angle_deg"]) for r in rows if int(r["pareto"]) > 0} == front
    # Reachable: inside one of the healthy joints' bands of the adjustment (their union, here).
    ivs = [iv for b in s["adjustment"]["reachable_bands"] for iv in b["intervals_deg"]]
    assert ivs, s["adjustment"]["reachable_bands"]
    inside = lambda a: any(lo - 1e-6 <= a <= hi + 1e-6 for lo, hi in ivs)
    assert [r["reachable"] == "1" for r in rows] == [inside(float(r["angle_deg"])) for r in rows]
    assert inside(la["best_angle_deg"])  # a reachable angle is chosen


def test_treatment_invariants(treated):
    _, out, s = treated
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    la, ad = s["lock_angle"], s["adjustment"]
    # the chosen configuration keeps the pose at failure and passes the thresholds
    qb = np.radians(la["best_configuration_deg"])
    T0 = robot.fk(np.radians(s["q_at_failure_deg"]))
    np.testing.assert_allclose(robot.fk(qb), T0, atol=1e-9)
    d = fs.degraded_indices(robot, qb, failed_joint="J2")
    assert d.manipulability > 100 and d.condition_number < 9 and d.min_singular_value > 0.85
    # passive joint settled at the chosen angle; stage 2 returns the end-effector to T0
    assert ad["settled"] and abs(ad["passive_final_deg"] - la["best_angle_deg"]) < 0.1
    qf = np.radians(ad["final_configuration_deg"])
    assert np.linalg.norm(robot.fk(qf)[:3, 3] - T0[:3, 3]) < 1e-3
    assert np.radians(ad["passive_final_deg"]) == pytest.approx(qf[1])
    vmap = VoxelMap.load(out / "map.npz")
    for t in s["tasks"]:
        p = t["path"]
        assert p["found"] and p["cells_below_u_min"] == 0 and p["min_ikpi"] >= t["u_min"]
        W = np.array(p["waypoints"])
        np.testing.assert_allclose(W[0], t["start"], atol=1e-9)
        np.testing.assert_allclose(W[-1], t["goal"], atol=1e-9)
        # every cell along the straight segments (dense points, independent of the library's
        # traversal) holds U >= U_min
        for a, b in zip(W, W[1:]):
            for x in np.linspace(0, 1, int(np.linalg.norm(b - a) / (vmap.cell / 20)) + 2):
                i = vmap.locate(a + x * (b - a))
                assert i is not None and vmap.ikpi[i] >= t["u_min"] - 1e-6
        # trajectory: FK of every sample follows the path within the stated tolerance
        tr = np.genfromtxt(out / f"trajectory_{t['name']}.csv", delimiter=",", names=True)
        Q = np.radians(np.column_stack([tr[f"J{i}_deg"] for i in range(1, 8)]))
        P = robot.positions(Q)
        W2 = np.vstack([robot.fk(qf)[:3, 3], W[1:]])
        seg = tr["segment"].astype(int)
        err = max(seg_dist(P[m], W2[seg[m]], W2[seg[m] + 1]) for m in range(len(P)))
        assert err <= t["trajectory"]["path_tolerance_m"]
        assert t["trajectory"]["ok"] and t["trajectory"]["max_velocity_ratio"] <= 1.0
        np.testing.assert_allclose(P[-1], t["goal"], atol=1e-4)
        assert np.all(np.abs(np.diff(Q, axis=0)) < np.radians(2))  # one branch, no jumps


def test_app_gives_the_same_numbers(treated, tmp_path):
    scenario, out, s = treated
    p = subprocess.run([app_path(), str(scenario), "--out", str(tmp_path), "--quiet"], capture_output=True,
                       text=True, timeout=1800)
    assert p.returncode == 0, p.stderr
    status = json.loads(p.stdout.strip().splitlines()[-1])
    assert status["status"] == "done" and status["exit_code"] == 0
    a = json.loads((tmp_path / "summary.json").read_text())

    def strip(d):
        if isinstance(d, dict):
            return {k: strip(v) for k, v in d.items()
                    if k not in ("stage_times_s", "time_s", "reduce_time_s", "timings_s", "files")}
        if isinstance(d, list):
            return [strip(v) for v in d]
        return d

    assert strip(a) == strip(s)
    for f in ("lock_angle.csv", "adjust_passive.csv", "adjust_healthy.csv"):
        assert (tmp_path / f).read_text() == (Path(out) / f).read_text()


@pytest.mark.parametrize("old, new, field", [
    ("failed_joint: J2", "failed_joint: J9", "failed_joint"),
    ("samples: 400000", "samples: lots", "lock_angle.samples"),
    ("controller: pd-shooting", "controller: magic", "adjustment.controller"),
    ("path_tolerance: 0.001}", "path_tolerance: 0.001, corners: round}", "trajectory.corners"),
])
def test_bad_scenarios_exit_2_naming_the_field(tmp_path, old, new, field):
    text = SCEN.read_text()
    assert old in text
    (tmp_path / "robots").mkdir()
    shutil.copy(fs.data_path("robots", "ssrms_bupt.yaml"), tmp_path / "robots")
    (tmp_path / "scenarios").mkdir()
    p = tmp_path / "scenarios" / "bad.yaml"
    p.write_text(text.replace(old, new, 1))
    for cmd in ([app_path(), str(p), "--out", str(tmp_path / "o1")],
                [sys.executable, "-m", "freeswing.cli", "treat", str(p), "--out", str(tmp_path / "o2")]):
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert r.returncode == 2, (cmd, r.stdout, r.stderr)
        assert field in r.stderr and "Traceback" not in r.stderr


# Packaged scenarios whose documented answer is "infeasible" (exit 3) under the default planner,
# with the reason checked independently in their own test.
# (bupt_j1 was one: since its J1 can be braked within the band of every healthy joint at once, it
# locks where the far goal is reached without corner cutting, and is treated like the others.)
INFEASIBLE = {"bupt_j4": "task 'far_goal': no path from start to goal above u_min = 1.2 without corner cutting"}
# bupt_j6: the paper's J5 motion brings the end link against the boom and is refused; another
# joint treats it (test_bupt_j6_colliding_motion_is_refused_and_another_treats).
OTHER = sorted(p.stem for p in fs.data_path("scenarios").glob("*.yaml")
               if p.stem not in ("paper_j2", "bupt_j6", *INFEASIBLE))


@pytest.mark.slow
@pytest.mark.parametrize("name", OTHER)
def test_every_packaged_scenario_is_treated(name, tmp_path):
    """Each packaged scenario goes through every stage with the compiled app (exit 0), and its
    numbers hold up against FK computed here."""
    p = subprocess.run([app_path(), str(fs.data_path("scenarios", f"{name}.yaml")), "--out", str(tmp_path),
                        "--quiet"], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    robot = fs.Robot.from_file(fs._core.load_scenario(str(fs.data_path("scenarios", f"{name}.yaml")))["robot_path"])
    k = robot.joint_index(s["failed_joint"])
    qf = np.radians(s["adjustment"]["final_configuration_deg"])
    T0 = robot.fk(np.radians(s["q_at_failure_deg"]))
    assert np.linalg.norm(robot.fk(qf)[:3, 3] - T0[:3, 3]) < 1e-3
    assert abs(np.degrees(qf[k]) - s["lock_angle"]["best_angle_deg"]) < 0.1
    for t in s["tasks"]:
        assert t["ok"] and t["path"]["cells_below_u_min"] == 0
        assert t["trajectory"]["max_path_error_m"] <= t["trajectory"]["path_tolerance_m"]
    check_written_series_within_limits(tmp_path, s, robot)
    check_written_trajectories_against_toppra(tmp_path, s, robot)


def _dh_origins(joints, q):
    """The DH frame origins O_0..O_n of a DH robot file's joints at q (standard convention),
    written here from the file's numbers."""
    T, out = np.eye(4), [np.zeros(3)]
    for j, th in zip(joints, q):
        th, al = th + np.radians(j["offset_deg"]), np.radians(j["alpha_deg"])
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        T = T @ np.array([[ct, -st * ca, st * sa, j["a"] * ct], [st, ct * ca, -ct * sa, j["a"] * st],
                          [0, sa, ca, j["d"]], [0, 0, 0, 1]])
        out.append(T[:3, 3].copy())
    return np.array(out)


def _bupt_l4_l7(joints, Q):
    """(L4–L7, L3–L7) capsule-axis distances (m) of ssrms_bupt along configurations Q, from the
    robot file's DH numbers (L_i: O_{i-1}–O_i)."""
    out = []
    for q in Q:
        O = _dh_origins(joints, q)
        out.append((seg_seg(O[None, 3], O[None, 4], O[None, 6], O[None, 7])[0],
                    seg_seg(O[None, 2], O[None, 3], O[None, 6], O[None, 7])[0]))
    return np.array(out)


@pytest.mark.slow
def test_bupt_j6_colliding_motion_is_refused_and_another_treats(tmp_path):
    """bupt_j6: J5 (the paper's neighbour) drives the free-swinging J6 to the study's angle, and
    that motion brings the end link's capsule (L7, 0.2 m) into the second boom's (L4, 0.2 m): a
    real contact of the robot file's geometry, not an adjacency rule (three joints and 0.71 m of
    wrist offsets lie between them). That motion is refused, naming the time and the pair, and
    the treatment goes on: J3 brakes J6 there along a motion that is clear (exit 0). Checked
    here with DH frames and segment distances computed in numpy: J5's motion (re-run by
    freeswing.adjust, no collision model) has 4 mm of clearance at failure and is in contact from
    the reported time on; the written adjust_passive.csv keeps both capsule pairs apart."""
    import csv
    import re

    import yaml

    scen = fs.data_path("scenarios", "bupt_j6.yaml")
    p = subprocess.run([app_path(), str(scen), "--out", str(tmp_path), "--quiet"], capture_output=True,
                       text=True, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    m = re.search(r"pd-shooting/J5 \(the passive-stage motion collides at t = ([0-9.e+-]+) s: links L4 and L7\)",
                  s["adjustment"]["decision"])
    assert m, s["adjustment"]["decision"]
    tc = float(m.group(1))
    assert s["collision"]["passive_stage"]["ok"] and s["adjustment"]["active_joint"] != "J5"
    joints = yaml.safe_load(fs.data_path("robots", "ssrms_bupt.yaml").read_text())["joints"]
    contact = 2 * joints[3]["collision"]["radius"]  # both capsules: 0.2 m
    assert contact == 2 * joints[6]["collision"]["radius"] == joints[2]["collision"]["radius"] * 2 == pytest.approx(0.4)
    # The refused motion: J5 to the same target, rest to rest.
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    q0 = np.radians(s["q_at_failure_deg"])
    target = np.radians(s["lock_angle"]["best_angle_deg"])
    r = fs.adjust(robot, 6, q0, target, fs.AdjustmentOptions(
        passive=fs.PassiveOptions(controller="pd-shooting", brake="settled"), active="J5", band_samples=0))
    S = r.passive.series
    Q = np.tile(q0, (len(S.t), 1))
    Q[:, 4], Q[:, 5] = S.qa, S.qp
    t, d = np.asarray(S.t), _bupt_l4_l7(joints, Q)[:, 0]
    assert d[0] > contact and d[0] - contact < 0.01   # free at failure, by 4 mm
    first = t[np.argmax(d < contact)]
    assert abs(first - tc) <= 0.011                   # the reported time, within one 10 ms sample
    assert np.all(d[t < tc - 0.011] > contact)
    assert d.min() < contact - 0.04                   # not grazing: 5 cm deep by the end
    # The motion chosen, as written: both pairs apart all along.
    with open(tmp_path / "adjust_passive.csv") as f:
        rows = list(csv.DictReader(f))
    Qw = np.radians([[float(row[f"J{i}_deg"]) for i in range(1, 8)] for row in rows])
    assert abs(np.degrees(Qw[-1, 5]) - s["lock_angle"]["best_angle_deg"]) < 0.1
    assert _bupt_l4_l7(joints, Qw).min() > contact


def test_console_healthy_time_is_the_written_series_duration(tiny_treatment, capsys):
    """`freeswing treat`'s "healthy" line gives the healthy stage's time as written: the last t of
    adjust_healthy.csv (read here), not the reference motion's duration; a result whose reference
    duration is made to differ by 1 s still prints the written figure."""
    import csv

    from freeswing.cli.treat import print_summary

    class Over:  # the object with some attributes replaced (results are read-only)
        def __init__(self, obj, **over):
            self._obj, self._over = obj, over

        def __getattr__(self, k):
            return self._over[k] if k in self._over else getattr(self._obj, k)

    t = tiny_treatment
    out = Path(t.folder)
    with open(out / "adjust_healthy.csv") as f:
        last_t = float(list(csv.DictReader(f))[-1]["t_s"])
    r, a = t.result, t.result.adjustment
    t2 = Over(t, result=Over(r, adjustment=Over(a, healthy=Over(a.healthy, duration=a.healthy.duration + 1.0))))
    for run in (t, t2):
        print_summary(run, out)
        (line,) = [x for x in capsys.readouterr().out.splitlines() if x.lstrip().startswith("healthy")]
        assert line.split()[1] == f"{last_t:.1f}", line


def test_treatment_folder_is_one_run_with_a_manifest(treated):
    """treat writes its folder as one unit: manifest.json lists every file with its sha256
    (checked with hashlib) and the scenario; VTK reads the same IKPI from map.vti as map.npz."""
    import hashlib

    scenario, out, s = treated
    m = json.loads((out / "manifest.json").read_text())
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()} - {"manifest.json"}
    assert {f["name"] for f in m["files"]} == files
    for f in m["files"]:
        assert f["sha256"] == hashlib.sha256((out / f["name"]).read_bytes()).hexdigest(), f["name"]
    assert m["scenario"]["sha256"] == hashlib.sha256(Path(scenario).read_bytes()).hexdigest()
    import vtk  # a test dependency: never skipped
    from vtk.util.numpy_support import vtk_to_numpy

    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(str(out / "map.vti"))
    r.Update()
    img = r.GetOutput()
    u = vtk_to_numpy(img.GetCellData().GetArray("ikpi")).reshape(np.array(img.GetDimensions()) - 1, order="F")
    np.testing.assert_array_equal(u, VoxelMap.load(out / "map.npz").ikpi)


def _cells(res, s, point):
    g = res.map.grid
    return tuple(np.floor((np.asarray(point) - np.asarray(g.origin)) / g.cell).astype(int))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(INFEASIBLE))
def test_far_goal_connects_only_through_edges_and_corners(name, tmp_path):
    """bupt_j4 (J4, the elbow, locked): at the fixed
    attitude the degraded arm's workspace on the 0.5 m branch map is thin: its traversable cells
    connect start and goal through edges and corners only. Conservative planning (a move or segment may pass a
    face, edge or corner only if every cell touching it is traversable, i.e. 6-connectivity) has
    no path to far_goal, and says that corner cutting has one. Checked by an independent cell walk
    (scipy's connected components) of the treatment's own map; then, with corner cutting on, the
    path is found and its written trajectory follows it (FK of the CSV) within the tolerance."""
    from scipy import ndimage

    from freeswing.data import data_dir

    path = fs.data_path("scenarios", f"{name}.yaml")
    res = fs._core.treat(str(path), str(data_dir()), None)
    s = json.loads(res.summary_json())
    assert s["exit_code"] == 3 and s["message"].startswith(INFEASIBLE[name]), s["message"]
    assert "corner_cutting: true" in s["message"]
    (t,) = s["tasks"]
    ik = np.asarray(res.map.ikpi, float)
    ok = np.isfinite(ik) & (ik >= t["u_min"])
    a, b = _cells(res, s, t["start"]), _cells(res, s, t["goal"])
    assert ok[a] and ok[b]
    six, _ = ndimage.label(ok, structure=ndimage.generate_binary_structure(3, 1))
    all26, _ = ndimage.label(ok, structure=ndimage.generate_binary_structure(3, 3))
    assert six[a] != six[b] and all26[a] == all26[b]
    # Even through cells that are merely reachable (any IKPI) there is no face-connected way.
    reach, _ = ndimage.label(np.isfinite(ik), structure=ndimage.generate_binary_structure(3, 1))
    assert reach[a] != reach[b]

    # The paper's geometry: corner cutting on.
    text = path.read_text().replace("../robots/", str(fs.data_path("robots")) + "/")
    text = text.replace("  reduce: true\n", "  reduce: true\n  corner_cutting: true\n", 1)
    assert "corner_cutting: true" in text
    cc = tmp_path / f"{name}_cc.yaml"
    cc.write_text(text)
    out = tmp_path / "out"
    p = subprocess.run([app_path(), str(cc), "--out", str(out), "--quiet"], capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    s2 = json.loads((out / "summary.json").read_text())
    (t2,) = s2["tasks"]
    assert t2["path"]["found"] and t2["ok"]
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    import csv

    with open(out / "trajectory_far_goal.csv") as f:
        rows = list(csv.DictReader(f))
    Q = np.radians([[float(r[f"J{i + 1}_deg"]) for i in range(7)] for r in rows])
    P = robot.fk(Q)[:, :3, 3]
    W = np.asarray(t2["path"]["waypoints"])
    W[0] = P[0]
    def dist(p):
        d = np.inf
        for u, v in zip(W, W[1:]):
            w = np.clip(np.dot(p - u, v - u) / np.dot(v - u, v - u), 0, 1)
            d = min(d, np.linalg.norm(p - (u + w * (v - u))))
        return d
    assert max(dist(p) for p in P) <= t2["trajectory"]["path_tolerance_m"]
    assert np.linalg.norm(P[-1] - np.asarray(t2["goal"])) <= t2["trajectory"]["path_tolerance_m"]


def _csv(path):
    import csv

    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def check_written_trajectories_against_toppra(out, s, robot):
    """Every task's written joint path, timed again by pip toppra under the limits the run used
    (the summary's, which a scenario may only tighten below the robot file's; rest to rest; split
    where the trajectory stops, at a Cartesian corner): the written duration is at most 2 %
    longer. Returns {task: written / toppra}."""
    vmax = np.radians(s["limits"]["max_velocity_deg_s"])
    amax = np.radians(s["limits"]["max_acceleration_deg_s2"])
    assert np.all(vmax <= robot.max_velocity * (1 + 1e-12))
    ratios = {}
    for t in s["tasks"]:
        if not t["ok"]:
            continue
        X = _csv(out / f"trajectory_{t['name']}.csv")
        QX = np.radians(np.column_stack([X[f"J{i + 1}_deg"] for i in range(robot.n)]))
        ref = toppra_written_time(X["t_s"], QX, X["segment"], vmax, amax)
        ratios[t["name"]] = X["t_s"][-1] / ref
        assert X["t_s"][-1] <= 1.02 * ref, (t["name"], X["t_s"][-1], ref)
        tr = t["trajectory"]
        assert tr["flight_time_s"] == pytest.approx(X["t_s"][-1], rel=1e-9)
        assert tr["rest_to_rest_lower_bound_s"] <= tr["flight_time_s"]
        assert tr["ratio_to_time_law"] == pytest.approx(tr["flight_time_s"] / tr["time_law_s"])
    return ratios


def check_written_series_within_limits(out, s, robot):
    """Every joint series the treatment wrote, against the robot file's limits by finite
    differences of the written positions (not the rates the files or the summary report): the
    active joint in adjust_passive.csv, all joints in adjust_healthy.csv and each trajectory.
    Speeds over each interval; accelerations by second differences, and from rest at both ends
    (every stage starts and ends at rest; the passive stage starts from the joint's rate at
    failure). Returns the largest ratios."""
    # A file without acceleration limits (every URDF) gets the documented default: the joint's
    # speed limit / 2 s (docs/defaults.md).
    vmax = robot.max_velocity
    amax = np.where(robot.max_acceleration_given, robot.max_acceleration, vmax / 2.0)
    worst = {}

    def check(name, t, Q, cols, v0=None):
        dt = np.diff(t)
        V = np.diff(Q, axis=0) / dt[:, None]
        A = np.diff(V, axis=0) / (0.5 * (dt[1:] + dt[:-1]))[:, None]
        end = [2 * (Q[-2] - Q[-1]) / dt[-1] ** 2]
        if v0 is None:
            end.append(2 * (Q[1] - Q[0]) / dt[0] ** 2)
        A = np.vstack([A, *end])
        rv = np.abs(V).max(0) / vmax[cols]
        ra = np.abs(A).max(0) / amax[cols]
        worst[name] = (rv.max(), ra.max())
        assert np.all(rv <= 1 + 1e-6), (name, rv)
        assert np.all(ra <= 1 + 1e-6), (name, ra)

    a = robot.joint_index(s["adjustment"]["active_joint"])
    P = _csv(out / "adjust_passive.csv")
    check("passive", P["t_s"], np.radians(P["active_deg"])[:, None], [a], v0=0)
    H = _csv(out / "adjust_healthy.csv")
    QH = np.radians(np.column_stack([H[f"J{i + 1}_deg"] for i in range(robot.n)]))
    check("healthy", H["t_s"], QH, list(range(robot.n)))
    for t in s["tasks"]:
        if t["ok"]:
            X = _csv(out / f"trajectory_{t['name']}.csv")
            QX = np.radians(np.column_stack([X[f"J{i + 1}_deg"] for i in range(robot.n)]))
            check(t["name"], X["t_s"], QX, list(range(robot.n)))
    return worst, H, QH


def check_excursion_and_choice(s, robot, H, QH):
    """The reported healthy-stage excursion is FK of the written series; the chosen configuration
    is the tied set-B member with the least joint motion from the arm once the passive joint is
    braked (brute force over the tied members, each joint the short way within its limits)."""
    ad, la = s["adjustment"], s["lock_angle"]
    p0 = np.asarray(s["pose_at_failure"]["position_m"])
    exc = np.linalg.norm(robot.fk(QH)[:, :3, 3] - p0, axis=1)
    np.testing.assert_allclose(exc, H["ee_excursion_m"], atol=1e-6)
    assert abs(exc.max() - ad["healthy_max_ee_excursion_m"]) < 1e-3
    assert exc.max() <= ad["healthy_max_ee_excursion_m"] + 1e-6  # the CSV has 10 digits
    frm = np.radians(la["choice"]["motion_from_deg"])

    def motion(b):
        d = []
        for i in range(robot.n):
            eq = [b[i] + 2 * np.pi * k for k in range(-3, 4)]
            eq = [x for x in eq if robot.lower[i] - 1e-9 <= x <= robot.upper[i] + 1e-9]
            d.append(min((x - frm[i] for x in eq), key=abs))
        return np.degrees(np.linalg.norm(d))

    lo, hi = la["reachable_range_deg"] or (-np.inf, np.inf)
    tied = [c for c in la["tied_configurations"] if lo - 1e-9 <= c["angle_deg"] <= hi + 1e-9]
    best = min(tied, key=lambda c: motion(np.radians(c["configuration_deg"])))
    # The same configuration up to whole turns of a joint with more than a turn of travel (the
    # xArm7's ±360° joints: q and q + 360° are one pose and the same short-way motion).
    d = np.subtract(la["choice"]["winner"]["configuration_deg"], best["configuration_deg"])
    np.testing.assert_allclose((d + 180) % 360 - 180, 0, atol=1e-9)
    assert la["choice"]["winner"]["motion_deg"] == pytest.approx(motion(np.radians(best["configuration_deg"])))
    return best


def test_every_written_series_within_limits(treated):
    """The test-sized run (default tier) and `freeswing demo` on the paper scenario (slow tier,
    the one session run shared with the other tests)."""
    _, out, s = treated
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    assert s["lock_angle"]["choice"]["rule"] == "nearest"
    _, H, QH = check_written_series_within_limits(out, s, robot)
    check_written_trajectories_against_toppra(out, s, robot)
    check_excursion_and_choice(s, robot, H, QH)
    # the healthy stage's end is the final configuration, back at the pose at failure
    np.testing.assert_allclose(QH[-1], np.radians(s["adjustment"]["final_configuration_deg"]), atol=1e-6)


@pytest.mark.slow
def test_paper_j2_failing_at_rest_within_limits(tmp_path):
    """paper_j2 with J2 at rest at failure: the same checks on what the app writes."""
    text = SCEN.read_text().replace("../robots/", str(fs.data_path("robots")) + "/")
    text = text.replace("dq_at_failure_deg_s: [0, 4, 0, 0, 0, 0, 0]", "dq_at_failure_deg_s: [0, 0, 0, 0, 0, 0, 0]")
    assert "dq_at_failure_deg_s: [0, 0, 0, 0, 0, 0, 0]" in text
    p = tmp_path / "rest.yaml"
    p.write_text(text)
    out = tmp_path / "out"
    r = subprocess.run([app_path(), str(p), "--out", str(out), "--quiet"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    _, H, QH = check_written_series_within_limits(out, s, robot)
    check_excursion_and_choice(s, robot, H, QH)
