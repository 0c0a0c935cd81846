"""The atlas on Dask: rows equal to the direct `freeswing lock-angle` / `freeswing adjust` runs of
the same state, joint, samples and seed, whatever the cluster; complete after a worker is killed
mid-run; resumed after an interruption. Test-sized: two states, coarse sweeps, few samples, 10 ms
integration steps (the full packaged mission is in the slow tier)."""
import json
import os
import signal
from pathlib import Path

import numpy as np
import yaml
import pandas as pd
import pytest

import freeswing as fs
from freeswing.atlas.mission import write_mission
from freeswing.cli import main

from third_party_arms import erd_path

pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def dask_client():
    """One LocalCluster of 2 worker processes for these tests (the kill test's victim is
    restarted by its nanny)."""
    from distributed import Client

    from freeswing.atlas.run import local_cluster

    cluster = local_cluster(2)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()

# Computed by the workers; these columns say who and how long, not what.
RUN_COLUMNS = ["worker", "time_s", "cpu_time_s"]

BUPT_Q = [115.624920541, 76.0, 45.641606240, 105.431264912, -76.433979715, -82.051102988, -176.106940347]
PANDA_Q = [11.459156, -22.918312, 5.729578, -114.591559, 5.729578, 103.132403, 40.107046]
CANADARM2_Q = [-22.994777795, -29.840938795, 40.0, -58.849295014, 24.675684796, 21.327769333, 20.469985595]

# Per arm: two states (the second moved and moving) and two joints: one whose study finds an
# angle (the neighbour can drive the joint there, or - canadarm2's moving state - cannot), one
# where set B is empty; test-sized options. ssrms_bupt's J2 sweep is 96° and 111°: within J1's
# speed and acceleration limits the moving state can bring J2 to rest at 96° (reachable 94.5-104°),
# the state at rest cannot (52-76°). Panda's sweep is 0-90°, where Panda's J1 can bring J2 to rest.
CASES = {
    "ssrms_bupt": dict(q=BUPT_Q, moved=(1, 1.0), rates=[0, 4, 0, 0, 0, 0, 0], joints=["J2", "J5"],
                       opts=dict(samples=400, step_deg=15, range_deg=(96.0, 111.0), seeds=1, dt=0.02,
                                 thresholds=(100.0, 9.0, 0.85))),
    "panda": dict(q=PANDA_Q, moved=(5, 3.0), rates=[0, 0, 0, 0, 0, 10, 0], joints=["J2", "J6"],
                  opts=dict(samples=400, step_deg=15, range_deg=(0.0, 90.0), seeds=1, dt=0.02, cell=0.05,
                            thresholds=(0.01, 50.0, 0.05))),
    "canadarm2": dict(q=CANADARM2_Q, moved=(1, -2.0), rates=[0, 0.5, 0, 0, 0, 0, 0], joints=["J2", "J4"],
                      opts=dict(samples=400, step_deg=15, seeds=1, dt=0.02, cell=0.75,
                                thresholds=(100.0, 20.0, 0.5))),
}


@pytest.fixture(scope="module")
def bupt_ref(tmp_path_factory):
    """The ssrms_bupt case's mission and its rows computed here, without Dask."""
    case = CASES["ssrms_bupt"]
    m = _mission(tmp_path_factory.mktemp("bupt"), case)
    kw = dict(robot="ssrms_bupt", mission=m, joints=case["joints"], progress=False, **case["opts"])
    return kw, fs.atlas(scheduler="inline", **kw)


@pytest.fixture(scope="module")
def bupt_front_ref(tmp_path_factory):
    """The same with the paper's controller only (J2 driven by J1): the kill and resume tests are
    about the cluster and the store, not about which joints drive J2, and `auto` would solve an
    ocp (every healthy joint at once, about 5 s of CPU) for the J2 row at rest in every run."""
    case = CASES["ssrms_bupt"]
    m = _mission(tmp_path_factory.mktemp("bupt_front"), case)
    kw = dict(robot="ssrms_bupt", mission=m, joints=case["joints"], progress=False, active="front",
              **case["opts"])
    return kw, fs.atlas(scheduler="inline", **kw)


def _mission(tmp_path, case):
    q2 = list(case["q"])
    i, d = case["moved"]
    q2[i] += d
    return write_mission(tmp_path / "mission.csv", [0.0, 1.5], [case["q"], q2],
                         [[0] * 7, case["rates"]])


def _robot_file(name):
    if name == "panda":  # a third-party arm, from its unmodified URDF
        return str(erd_path("panda_description/urdf/panda.urdf"))
    return str(fs.data_path("robots", f"{name}.yaml"))


def _same_rows(a, b):
    cols = [c for c in a.columns if c not in RUN_COLUMNS]
    pd.testing.assert_frame_equal(a[cols].reset_index(drop=True), b[cols].reset_index(drop=True))


def _direct(tmp_path, robot_name, row, kw, stop_after="adjustment", base=None):
    """`freeswing treat`'s pipeline (_core.treat) of a scenario with the row's state, joint and
    seed and the atlas's options (keyword arguments `kw`, or the scenario fields `base`; without
    tasks, a scenario needs one: the pipeline is stopped after the adjustment). Returns
    (TreatmentResult, the excursion from FK of its series)."""
    from freeswing.atlas.options import keyword_layer

    d = dict(base) if base is not None else keyword_layer(
        {k: v for k, v in kw.items() if k not in ("robot", "mission", "joints", "progress")})
    d.update(robot=_robot_file(robot_name), failed_joint=row["failed_joint"],
             q_at_failure_deg=[float(x) for x in row["q_deg"]],
             dq_at_failure_deg_s=[float(x) for x in row["rate_deg_s"]], seed=int(row["seed"]))
    d.setdefault("planning", {}).setdefault("tasks", [{"name": "unused", "goal": [0, 0, 0]}])
    p = tmp_path / f"scenario_{row['failed_joint']}_{row['t_s']}.yaml"
    p.write_text(json.dumps(d))
    R = fs._core.treat(str(p), str(fs.data_path()), stop_after=getattr(fs._core.StopAfter, stop_after))
    robot = fs.Robot.from_file(_robot_file(robot_name))
    q0 = np.radians(np.asarray(row["q_deg"], float))
    excursion = np.nan
    adj = R.adjustment
    s1 = adj.passive.series
    if len(s1.t):  # stage 1 moves the active and passive joints (the others braked at q0), stage 2 the rest
        Q1 = np.tile(q0, (len(s1.t), 1))
        Q1[:, robot.joint_index(adj.active_joint)] = s1.qa
        Q1[:, robot.joint_index(adj.failed_joint)] = s1.qp
        Q2 = np.asarray(adj.healthy.Q, float).reshape(-1, robot.n)
        excursion = float(np.max(np.linalg.norm(robot.positions(np.vstack([Q1, Q2])) - robot.fk(q0)[:3, 3], axis=1)))
    return R, excursion


def _same_as_treat(row, R, excursion):
    """The row's study, adjustment and tasks are those of the TreatmentResult R."""
    L = R.lock
    assert (row["set_a_count"], row["set_b_count"], row["set_c_count"]) == (L.set_a_count, L.set_b_count, L.set_c_count)
    assert row["status"] == ("done" if R.status == 0 else "infeasible")
    assert R.message in row["message"]
    if R.stage == fs._core.Stage.lock_angle:  # the study decided: no angle
        assert np.isnan(row["best_angle_deg"]) and row["message"] == f"lock angle: {R.message}"
        return
    if not L.ok:  # the adjustment reached none of the study's angles: the row has the study's choice
        assert row["best_angle_deg"] == round(float(np.degrees(R.unrestricted_best_angle)), 10) and np.isnan(row["volume_m3"])
    else:
        assert row["best_angle_deg"] == L.best_angle_deg
        assert row["best_configuration_deg"].tolist() == list(L.best_configuration_deg)
        assert row["volume_m3"] == L.candidates[L.best].volume
    a = R.adjustment
    ran = len(a.passive.series.t) > 0
    feasible = ran and a.passive.settled and a.healthy_done and a.healthy.settled and a.status == 0 \
        and not R.collision.passive_pair and not R.collision.healthy_pair
    assert row["adjust_feasible"] == bool(feasible)
    if ran:
        assert row["locked_at_deg"] == np.degrees(a.passive.passive_final)
        assert row["settle_time_s"] == pytest.approx(a.passive.passive_settle_time, nan_ok=True, abs=0)
        assert row["ee_excursion_m"] == pytest.approx(excursion, rel=1e-12, abs=1e-12)
    for t in R.tasks:  # the path, not whether the arm can fly it (the row stops before the trajectory)
        assert row[f"task_{t.name}_reachable"] == bool(t.main.found)
        if t.main.found:
            assert row[f"task_{t.name}_path_length_m"] == t.main.length_m


# ssrms_bupt's J2 row at rest is treated by ocp (every healthy joint at once) in each of the runs
# compared here: 10 s of CPU, over the default tier's budget; the third-party arm stays in it.
@pytest.mark.parametrize("robot_name", [pytest.param("ssrms_bupt", marks=pytest.mark.slow), "panda",
                                        pytest.param("canadarm2", marks=pytest.mark.slow)])
def test_rows_equal_direct_runs_and_do_not_depend_on_the_cluster(tmp_path, dask_client, request, robot_name):
    case = CASES[robot_name]
    if robot_name == "ssrms_bupt":  # the fixture only here: it solves an ocp (slow tier)
        kw, here = request.getfixturevalue("bupt_ref")
    else:
        kw = dict(robot=_robot_file(robot_name), mission=_mission(tmp_path, case), joints=case["joints"],
                  progress=False, **case["opts"])
        here = fs.atlas(scheduler="inline", **kw)
    two = fs.atlas(scheduler=dask_client, out=tmp_path / "two.parquet", **kw)
    assert len(two) == 2 * len(case["joints"]) and two.attrs["atlas"]["workers"] == 2
    assert set(two["worker"]) <= set(dask_client.scheduler_info()["workers"])
    assert set(here["worker"]) == {"local"}
    _same_rows(two, here)
    # Read back from the Parquet folder by pandas alone: the same table.
    _same_rows(pd.read_parquet(tmp_path / "two.parquet").sort_values(["t_s", "joint"]), two)
    statuses = set()
    for _, row in two.iterrows():
        _same_as_treat(row, *_direct(tmp_path, robot_name, row, kw))
        statuses.add(row["status"])
        if not np.isnan(row["best_angle_deg"]):
            # The sweep grid's own value (docs/lock_angle.md): from the range's lower end, or 0, by steps.
            lo, st = case["opts"].get("range_deg", (0.0,))[0], case["opts"]["step_deg"]
            assert row["best_angle_deg"] == round(lo + round((row["best_angle_deg"] - lo) / st) * st, 10)
    # Panda's rows were partly infeasible only through the pd-shooting set-point jump (a reference
    # corner at a sample instant), fixed: they may now all be done.
    # canadarm2: since the passive stage keeps J1 within its 4 deg/s and 2 deg/s^2, J2 settles only
    # within about [-60, -29] deg from either state, and the study's angle (-180 / 165 deg) is
    # outside, so every row is infeasible; the rows are still compared with the direct runs above.
    if robot_name == "canadarm2":
        assert statuses == {"infeasible"} and any("pd-shooting" in m for m in two["message"])
    else:
        assert "done" in statuses and (robot_name == "panda" or "infeasible" in statuses)


@pytest.mark.slow  # 2.3 s of CPU; the default tier keeps the resumed run (an interrupted atlas)
def test_a_worker_killed_mid_run_is_retried_and_the_table_is_complete(tmp_path, dask_client, bupt_front_ref):
    kw, ref = bupt_front_ref
    pids = dask_client.run(os.getpid)
    killed = []

    def kill_one_busy_worker(stage, fraction):
        if killed:
            return
        busy = [w for w, keys in dask_client.processing().items() if keys]
        if busy:
            os.kill(pids[busy[0]], signal.SIGKILL)
            killed.append(busy[0])

    df = fs.atlas(scheduler=dask_client, out=tmp_path / "k.parquet", flush_rows=1,
                  **{**kw, "progress": kill_one_busy_worker})
    assert killed, "no worker was busy after the first row: nothing was killed"
    assert len(df) == len(ref) and (df["status"] != "error").all()
    _same_rows(df, ref)
    dask_client.wait_for_workers(2, timeout=60)  # the nanny restarted it


def test_resume_after_an_interrupted_run(tmp_path, dask_client, bupt_front_ref):
    kw, ref = bupt_front_ref
    out = tmp_path / "r.parquet"
    def interrupt(stage, fraction):
        if round(fraction * len(ref)) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        fs.atlas(scheduler=dask_client, out=out, flush_rows=1, **{**kw, "progress": interrupt})
    parts = sorted(out.glob("*.parquet"))
    first = pd.read_parquet(out)
    assert len(parts) == 2 and len(first) == 2            # the two rows taken, one partition each
    assert not list(out.glob(".*"))                         # no temporary file left behind
    # A partition a crash left half-written would be a hidden temporary file: readers skip it.
    (out / ".part-crashed.parquet").write_bytes(b"PAR1 half")
    df = fs.atlas(scheduler=dask_client, out=out, **kw)
    assert df.attrs["atlas"]["skipped"] == 2 and df.attrs["atlas"]["computed"] == len(ref) - 2
    _same_rows(df, ref)
    kept = df.merge(first[["t_s", "failed_joint", "time_s"]], on=["t_s", "failed_joint"], suffixes=("", "_first"))
    assert len(kept) == 2 and (kept["time_s"] == kept["time_s_first"]).all()  # not recomputed
    again = fs.atlas(scheduler="inline", out=out, **kw)
    assert again.attrs["atlas"]["computed"] == 0
    _same_rows(again, ref)
    # Other options would mix two atlases in one table: refused, naming the option.
    with pytest.raises(ValueError, match=r"r\.parquet holds an atlas made with other options "
                                         r"\(row_options\.lock_angle\.samples: 400 then, 500 now\)"):
        fs.atlas(scheduler="inline", out=out, **{**kw, "samples": 500})


def test_cli_with_an_atlas_file_and_tasks_on_a_running_scheduler(tmp_path, dask_client, capsys):
    case = CASES["ssrms_bupt"]
    _mission(tmp_path, case)
    cfg = tmp_path / "atlas.yaml"
    body = {"lock_angle": {"samples": 400, "step_deg": 15, "range_deg": [96, 111], "seeds": 1,
                           "thresholds": {"manipulability": 100, "condition_number": 9, "min_singular_value": 0.85}},
            "adjustment": {"dt": 0.02, "active": "front"}, "map": {"cell": 1.0, "samples": 4000}, "trajectory": {"ds": 0.05, "dt": 0.2},
            "planning": {"tasks": [{"name": "near", "goal": [4.5, 2.4, 0.3]}, {"name": "far", "goal": [12.5, 0, 0]}]}}
    cfg.write_text("robot: ssrms_bupt\nmission: mission.csv\njoints: [J3]\nout: cli.parquet\n"
                   + "".join(f"{k}: {json.dumps(v)}\n" for k, v in body.items()))  # JSON is YAML
    # The command line overrides the file (joints); the out folder is relative to the file.
    code = main(["atlas", str(cfg), "--joints", "J2", "5", "--scheduler", dask_client.scheduler.address])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "4 rows (2 states x 2 joints)" in text and "on 2 workers" in text
    df = pd.read_parquet(tmp_path / "cli.parquet").sort_values(["t_s", "joint"])
    assert df["failed_joint"].tolist() == ["J2", "J5"] * 2
    # J2: the near goal has a path on the map at the braked angle, at least as long as the
    # straight line from where the arm stopped (less a cell); the far one (within the whole arm's
    # 12.6 m reach, so not refused at load) lies outside the
    # degraded workspace. J5: no lock angle, so no task is tried.
    robot = fs.Robot.from_file(_robot_file("ssrms_bupt"))
    for _, r in df.iterrows():
        # The row is `freeswing treat` of its state (the whole pipeline, the trajectory too).
        _same_as_treat(r, *_direct(tmp_path, "ssrms_bupt", r, None, stop_after="trajectory", base=body))
        if r["failed_joint"] == "J5":
            assert r["task_near_reachable"] is None and np.isnan(r["task_near_path_length_m"])
            continue
        if r["t_s"] == 0:  # J2 at rest at failure: J1 within its limits can bring it to 52-76° only
            # (with `auto`, ocp drives every healthy joint at once and reaches: the slow tier's
            # cluster-equality test of ssrms_bupt)
            assert r["adjust_feasible"] is False and "settles only within" in r["message"]
            continue
        assert r["adjust_feasible"] is True
        q_end = np.array(r["best_configuration_deg"])
        q_end[1] = r["locked_at_deg"]
        line = np.linalg.norm(robot.fk(np.radians(q_end))[:3, 3] - np.array([4.5, 2.4, 0.3]))
        assert r["task_near_reachable"] is True and r["task_near_path_length_m"] >= line - 1.0
        assert r["task_far_reachable"] is False and np.isnan(r["task_far_path_length_m"])
        assert r["status"] == "infeasible" and r["message"].startswith("task 'far': ")
    rep = tmp_path / "cli_report"
    for f in ("atlas_status_volume.png", "atlas_lock_angle.png", "report.html"):
        assert (rep / f).stat().st_size > 1000
    page = (rep / "report.html").read_text()
    assert "atlas_status_volume.png" in page and "J5" in page


def test_cli_errors_name_the_input(tmp_path, capsys):
    bad = tmp_path / "m.csv"
    bad.write_text("t_s,J1_deg\n0,0\n")
    assert main(["atlas", "--robot", "ssrms_bupt", "--mission", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "m.csv: missing column 'J2_deg'" in capsys.readouterr().err
    assert main(["atlas", "--robot", "no_such_arm", "--mission", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "command line: field 'robot': no robot file 'no_such_arm'" in capsys.readouterr().err
    m = _mission(tmp_path, CASES["ssrms_bupt"])
    assert main(["atlas", "--robot", "ssrms_bupt", "--mission", str(m), "--joints", "J9",
                 "--out", str(tmp_path / "o")]) == 2
    assert "joints: 'J9' is not a joint of robot 'ssrms_bupt'" in capsys.readouterr().err


@pytest.mark.slow
def test_packaged_mission_whole_atlas_with_two_workers_killed(tmp_path, dask_client):
    """The packaged mission (20 states x 7 joints, the paper's goal as a task) at a moderate
    resolution, with a worker killed twice along the way: complete, no errors, and the rows of
    one state equal the direct runs."""
    opts = dict(samples=3000, step_deg=3, seeds=1)
    pids = {}
    kills = []

    def kill(stage, fraction):
        n = round(fraction * 140)
        if (n >= 10 and len(kills) == 0) or (n >= 70 and len(kills) == 1):
            pids.update(dask_client.run(os.getpid))
            busy = [w for w, keys in dask_client.processing().items() if keys]
            if busy:
                os.kill(pids[busy[0]], signal.SIGKILL)
                kills.append(busy[0])

    cfg = fs.data_path("missions", "paper_task.yaml")
    df = fs.atlas(cfg, scheduler=dask_client, out=tmp_path / "p.parquet", progress=kill,
                  report=tmp_path / "report", **opts)
    assert len(kills) == 2
    assert len(df) == 140 and (df["status"] != "error").all(), df[df["status"] == "error"]["message"].tolist()
    assert (tmp_path / "report" / "report.html").exists()
    t = sorted(set(df["t_s"]))[10]
    # The rows of one state are `freeswing treat` of that state: the mission file's options with
    # the same overrides, through the planning stage as the rows are.
    base = yaml.safe_load(cfg.read_text())
    for k in ("mission", "joints", "out"):
        base.pop(k, None)
    base["lock_angle"].update(samples=opts["samples"], step_deg=opts["step_deg"], seeds=opts["seeds"])
    for _, row in df[df["t_s"] == t].iterrows():
        _same_as_treat(row, *_direct(tmp_path, "ssrms_bupt", row, None, stop_after="plan", base=base))


@pytest.mark.slow
def test_cli_on_a_cluster_started_with_dask_scheduler_and_dask_worker(tmp_path, bupt_ref):
    """The README's multi-machine recipe on one machine: `dask scheduler`, `dask worker
    --nworkers 2 --nthreads 1`, then `freeswing atlas --scheduler`: the same rows."""
    import subprocess
    import sys
    import time

    kw, ref = bupt_ref
    sched_file = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(fs.__file__).resolve().parent.parent), os.environ.get("PYTHONPATH", "")])}
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [subprocess.Popen(dask + ["--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(600):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2", "--nthreads", "1",
             "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        # Every option the reference was made with, on the command line (an option left out
        # would give other rows: the sweep range and the set-B filter decide the statuses).
        o = kw
        args = ["atlas", "--robot", "ssrms_bupt", "--mission", str(o["mission"]), "--joints", *o["joints"],
                "--samples", str(o["samples"]), "--step-deg", str(o["step_deg"]), "--seeds", str(o["seeds"]),
                "--range-deg", *map(str, o["range_deg"]), "--thresholds", *map(str, o["thresholds"]),
                "--dt", str(o["dt"]), "--out", str(tmp_path / "d.parquet"), "--scheduler", address, "--no-report"]
        assert main(args) == 0
        # The options the table records are the reference's, field by field.
        from freeswing.atlas.options import resolve_options

        want = resolve_options(**{k: (str(v) if k == "mission" else v) for k, v in kw.items() if k != "progress"})
        got = json.loads((tmp_path / "d.parquet" / "_atlas.json").read_text())["row_options"]
        assert got == json.loads(json.dumps(want.row_options(), default=list))
        df = pd.read_parquet(tmp_path / "d.parquet").sort_values(["t_s", "joint"])
        _same_rows(df, ref)
        assert len(set(df["worker"])) >= 1 and all(w.startswith("tcp://") for w in df["worker"])
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs[::-1]:
            p.wait(timeout=60)
