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


def test_treatment_invariants(treated):
    _, out, s = treated
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    la, ad = s["lock_angle"], s["adjustment"]
    # the chosen configuration keeps the pose at failure and passes the thresholds
    qb = np.radians(la["best_configuration_deg"])
    T0 = robot.fk(np.radians(s["q_at_failure_deg"]))
    np.testing.assert_allclose(robot.fk(qb), T0, atol=1e-9)
    d = fs.degraded_indices(robot, qb, failed_joint="J2")
    assert d["manipulability"] > 100 and d["condition_number"] < 9 and d["min_singular_value"] > 0.85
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


OTHER = sorted(p.stem for p in fs.data_path("scenarios").glob("*.yaml") if p.stem != "paper_j2")  # paper: `treated`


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
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(str(out / "map.vti"))
    r.Update()
    img = r.GetOutput()
    u = vtk_to_numpy(img.GetCellData().GetArray("ikpi")).reshape(np.array(img.GetDimensions()) - 1, order="F")
    np.testing.assert_array_equal(u, VoxelMap.load(out / "map.npz").ikpi)
