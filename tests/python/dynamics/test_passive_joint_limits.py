"""The passive joint's own position limits on a third-party arm (example-robot-data's xArm7, J6
limited to [-97°, 180°] by its URDF): a swing that reaches the limit stop is stopped there,
reported, and the written series never passes it; the lock-angle study sweeps inside the
limits only (Panda J6, [-1°, 215°])."""
import csv
import io
import json

import numpy as np

import freeswing as fs
from freeswing.report.page import _stage_limit_rows
from third_party_arms import erd_robots


def read(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_a_swing_into_the_limit_stop_is_stopped_and_reported():
    robot = erd_robots()["xarm7"]
    k = robot.joint_index("J6")
    q = np.radians([0, 20, 0, 60, 0, 40, 0])
    dq = np.zeros(robot.n)
    dq[k] = np.radians(-40)  # swinging toward its lower limit at 40°/s
    # Friction alone would carry it 5 s x 40°/s = 200° (to -160°), far past the -97° stop.
    res = fs.adjust(robot, "J6", q, np.radians(-96), fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.002)), dq=dq)
    r, files = json.loads(res.to_json()), dict(res.series_csv())  # as `freeswing adjust` writes them
    assert r["status"] == 0 and r["settled"], r["message"]
    stop = r["passive_stage"]["limit_stop"]
    assert stop["hits"] >= 1
    assert stop["angle_deg"] == np.degrees(robot.lower[k])
    P = read(files["adjust_passive.csv"])
    qp = np.radians(P["passive_deg"])
    assert np.all(qp >= robot.lower[k] - 1e-9)  # never past the stop (1e-9: the file's rounding)
    # The typed result's arrays are the file's columns (10 significant digits there).
    np.testing.assert_allclose(res.passive.series.qp, qp, rtol=1e-9, atol=1e-12)
    (table,) = [t for t in res.tables() if t.name == "adjust_passive.csv"]
    np.testing.assert_allclose(table.column("ee_excursion_m"), res.passive_excursion, rtol=1e-9, atol=1e-12)
    assert res.passive.stop_hits == stop["hits"] and res.passive.settled == r["settled"]
    at = np.flatnonzero(qp <= robot.lower[k] + 1e-6)
    assert len(at) and abs(P["t_s"][at[0]] - stop["first_time_s"]) <= 0.011  # 10 ms samples
    # It arrives swinging and the stop takes its speed (inelastic), by differences of positions.
    v = np.diff(qp) / np.diff(P["t_s"])
    assert v[at[0] - 2] < np.radians(-5)
    assert abs(v[at[0]]) < np.radians(0.5)
    assert abs(r["passive_final_deg"] - (-96)) < 0.05
    # The report says so (drawn from the typed result).
    rows = dict(_stage_limit_rows(res))
    assert "reached its limit stop at -97.00°" in rows["passive-joint limit stop"]


def test_the_lock_angle_study_sweeps_inside_the_passive_joints_limits():
    robot = erd_robots()["panda"]
    k = robot.joint_index("J6")
    q = np.radians([0, -45, 0, -135, 0, 90, 45])
    res = fs.lock_angle_study(robot, "J6", q=q, step=np.radians(10), samples=10000, seeds=1)
    angles = np.asarray(res.angles)
    lo, hi = robot.lower[k], robot.upper[k]
    # The multiples of the step inside the limits (docs/lock_angle.md): they cover the limits.
    assert lo <= angles[0] < lo + np.radians(10) and hi - np.radians(10) < angles[-1] <= hi
    assert np.all((angles >= lo) & (angles <= hi))
    assert lo <= np.radians(res.best_angle_deg) <= hi
    assert lo <= np.radians(res.best_configuration_deg[k]) <= hi
