"""The mission CSV and the atlas options: what is read, and errors that name file, column/field
and row."""
import json

import numpy as np
import pandas as pd
import pytest

import freeswing as fs
from freeswing.atlas.mission import read_mission, write_mission
from freeswing.atlas.options import resolve_options
from freeswing.atlas.row import task_seed

def read_atlas_file(path):
    """An atlas file alone, read by the C++ scenario reader."""
    return fs._core.load_atlas([(str(path), "", "atlas")], str(fs.data_path()))


Q = [115.624920541, 76.0, 45.641606240, 105.431264912, -76.433979715, -82.051102988, -176.106940347]


def _csv(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return path


def test_mission_roundtrip_sorted_and_extra_columns_ignored(tmp_path, bupt):
    cols = ["t_s", "segment"] + [f"J{i}_deg" for i in range(1, 8)] + [f"J{i}_rate_deg_s" for i in range(1, 8)] \
        + [f"J{i}_acc_deg_s2" for i in range(1, 8)]
    rows = [[2.0, 0, *Q, *range(7), *[0] * 7], [1.0, 0, *Q, *[0] * 7, *[0] * 7]]
    m = read_mission(_csv(tmp_path / "m.csv", cols, rows), bupt)
    assert m.t_s.tolist() == [1.0, 2.0]          # sorted by time, rates follow their rows
    assert m.rate_deg_s[1].tolist() == list(map(float, range(7)))
    assert m.q_deg.shape == (2, 7) and np.array_equal(m.q_deg[0], Q)
    write_mission(tmp_path / "w.csv", m.t_s, m.q_deg, m.rate_deg_s)
    m2 = read_mission(tmp_path / "w.csv", bupt)
    assert np.allclose(m2.q_deg, m.q_deg, rtol=1e-9) and np.allclose(m2.rate_deg_s, m.rate_deg_s)
    m3 = read_mission(_csv(tmp_path / "n.csv", ["t_s"] + cols[2:9], [[0, *Q]]), bupt)
    assert m3.rate_deg_s is None                  # no rate columns: at rest


@pytest.mark.parametrize("header,rows,match", [
    (["t_s"] + [f"J{i}_deg" for i in range(1, 7)], [[0, *Q[:6]]], r"m\.csv: missing column 'J7_deg'"),
    (["t_s"] + [f"J{i}_deg" for i in range(1, 9)], [[0, *Q, 0]], r"column 'J8_deg' is not a joint column"),
    (["t_s"] + [f"J{i}_deg" for i in range(1, 8)], [[0, *Q], [1, *Q[:3], 200, *Q[4:]]],
     r"column 'J4_deg', row 2: 200 deg is outside the joint's limits \[-180, 180\]"),
    (["t_s"] + [f"J{i}_deg" for i in range(1, 8)], [[0, *Q], [0, *Q]], r"rows 1 and 2 have the same time 0 s"),
    (["t_s"] + [f"J{i}_deg" for i in range(1, 8)], [["x", *Q]], r"column 't_s', row 1: 'x' is not a finite number"),
    (["t_s"] + [f"J{i}_deg" for i in range(1, 8)] + ["J1_rate_deg_s"], [[0, *Q, 1]],
     r"rate columns are all or none; missing 'J2_rate_deg_s'"),
])
def test_mission_errors_name_file_column_row(tmp_path, bupt, header, rows, match):
    with pytest.raises(ValueError, match=match):
        read_mission(_csv(tmp_path / "m.csv", header, rows), bupt)


def test_packaged_mission_and_atlas_file(bupt):
    o = resolve_options(fs.data_path("missions", "paper_task.yaml"))
    m = read_mission(o.mission, bupt)
    assert len(m) == 20 and m.rate_deg_s is not None
    assert o.tasks == [{"name": "paper_goal", "goal": [4.5, 2.4, 0.3], "start": None}]
    # The packaged states lie on the trajectory the file says: the end-effector moves from the
    # pose at failure of paper_j2 towards the paper's goal, at a fixed attitude.
    P = bupt.fk(np.radians(m.q_deg))
    goal = np.array([4.5, 2.4, 0.3])
    d = np.linalg.norm(P[:, :3, 3] - goal, axis=1)
    assert d[-1] < 0.02 and np.all(np.diff(d) < 1e-9)
    assert np.allclose(P[:, :3, :3], P[0, :3, :3], atol=1e-6)


def test_atlas_file_errors_name_the_field(tmp_path):
    f = tmp_path / "a.yaml"
    f.write_text("robot: ssrms_bupt\nmission: m.csv\nlock_angle: {samples: -3}\n")
    with pytest.raises(ValueError, match=r"a\.yaml: field 'lock_angle\.samples': must be an integer >= 1"):
        read_atlas_file(f)
    f.write_text("robot: ssrms_bupt\nplanning: {tasks: [{name: a b, goal: [1, 2, 3]}]}\n")
    with pytest.raises(ValueError, match=r"field 'planning\.tasks\[0\]\.name'"):
        read_atlas_file(f)
    f.write_text("robot: ssrms_bupt\nlockangle: {}\n")
    with pytest.raises(ValueError, match=r"field 'lockangle': unknown field"):
        read_atlas_file(f)
    # Keyword arguments (the command line) override the file.
    f.write_text("robot: ssrms_bupt\nmission: m.csv\nlock_angle: {samples: 7, seeds: 2}\n")
    o = resolve_options(f, samples=9)
    la = o.settings["lock_angle"]
    assert (la["samples"], la["seeds"], o.mission) == (9, 2, str(tmp_path / "m.csv"))


def test_task_seed_depends_on_seed_time_and_joint_only():
    s = task_seed(1, 0.5, 2)
    assert s == task_seed(1, 0.5, 2) and 0 <= s < 2**49 <= 1e15  # a scenario's seed
    others = {task_seed(2, 0.5, 2), task_seed(1, 0.5 + 1e-12, 2), task_seed(1, 0.5, 3)}
    assert s not in others and len(others) == 3
    assert task_seed(1, 0.0, 1) == task_seed(1, -0.0, 1)


def test_rows_written_as_errors_are_kept_unless_retried(tmp_path, bupt):
    """An error row (a worker that died each time it ran the row) is part of the table; a rerun
    skips it, a rerun with retry_errors computes it, and the new row replaces it."""
    from freeswing.atlas.mission import write_mission
    from freeswing.atlas.row import empty_row
    from freeswing.atlas.store import AtlasStore

    m = write_mission(tmp_path / "m.csv", [0.0], [Q])
    kw = dict(robot="ssrms_bupt", mission=m, joints=["J5"], samples=200, step_deg=30, seeds=1,
              thresholds=(100.0, 9.0, 0.85), scheduler="inline", progress=False, out=tmp_path / "a.parquet")
    done = fs.atlas(**kw)
    assert done["status"].tolist() == ["infeasible"]
    # Replace the table by one whose row is an error, as a KilledWorker leaves it.
    meta = json.loads((tmp_path / "a.parquet" / "_atlas.json").read_text())
    for f in (tmp_path / "a.parquet").glob("*.parquet"):
        f.unlink()
    job = {"t_s": 0.0, "joint": 5, "joint_name": "J5", "seed": int(done["seed"][0]), "q_deg": list(done["q_deg"][0]),
           "rate_deg_s": None, "options": meta["row_options"]}
    AtlasStore(tmp_path / "a.parquet", meta).write([{**empty_row(job), "message": "KilledWorker: …", "worker": "",
                                                      "time_s": float("nan"), "cpu_time_s": float("nan")}])
    kept = fs.atlas(**kw)
    assert kept["status"].tolist() == ["error"] and kept.attrs["atlas"]["computed"] == 0
    again = fs.atlas(**kw, retry_errors=True)
    assert again.attrs["atlas"]["computed"] == 1
    cols = [c for c in done.columns if c not in ("worker", "time_s", "cpu_time_s")]
    pd.testing.assert_frame_equal(again[cols], done[cols])


# The command line's options are read by the scenario reader too: its messages, naming the field.
@pytest.mark.parametrize("kw,match", [
    (dict(range_deg=(50, 40)), r"^command line: field 'lock_angle\.range_deg': lower must be below upper"),
    (dict(map_box=(0, 0, 0, 1, -1, 1)), r"^command line: field 'map\.box': each max must exceed its min"),
    (dict(samples=0), r"^command line: field 'lock_angle\.samples': must be an integer >= 1"),
    (dict(seed=-1), r"^command line: field 'seed': must be an integer >= 0"),
    (dict(controller="nope"), r"^command line: field 'adjustment\.controller': unknown 'nope'"),
    (dict(step_deg=float("nan")), r"^command line: field 'lock_angle\.step_deg': must be finite"),
])
def test_options_checked_before_any_row(kw, match):
    with pytest.raises(ValueError, match=match):
        resolve_options(robot="ssrms_bupt", mission="m.csv", **kw)


def test_atlas_on_a_chain_of_a_urdf_tree(tmp_path):
    """robot: {file, base_link, tip_link} (or --base-link/--tip-link) picks the chain; the rows
    are those of the treatment (`freeswing treat`) of a scenario on the same chain, and differ
    from the default chain's (the Panda's TCP sits 0.1034 m past panda_link8, so the indices
    differ)."""
    import json

    from freeswing.atlas.mission import write_mission
    from freeswing.cli import main
    from third_party_arms import erd_path

    urdf = str(erd_path("panda_description/urdf/panda.urdf"))
    q = [0, -45, 0, -135, 0, 90, 45]
    m = write_mission(tmp_path / "m.csv", [0.0], [q], [[0] * 7])
    f = tmp_path / "a.yaml"
    f.write_text(f"robot: {{file: '{urdf}', tip_link: panda_link8}}\nmission: m.csv\n")
    o = resolve_options(f)
    assert (o.robot, o.base_link, o.tip_link) == (urdf, None, "panda_link8")
    f.write_text("robot: {tip_link: panda_link8}\n")
    with pytest.raises(ValueError, match=r"a\.yaml: field 'robot\.file': missing"):
        read_atlas_file(f)
    opts = dict(mission=m, joints=["J6"], samples=400, step_deg=30, seeds=1, cell=0.05, dt=0.02,
                progress=False)
    rows = {tip: fs.atlas(scheduler="inline", robot=urdf, tip_link=tip, out=tmp_path / f"{tip}.parquet", **opts)
            for tip in ("panda_link8", None)}
    sc = tmp_path / "s.yaml"
    sc.write_text(json.dumps({"robot": {"file": urdf, "tip_link": "panda_link8"}, "failed_joint": "J6",
                              "q_at_failure_deg": q, "seed": int(rows["panda_link8"]["seed"][0]),
                              "lock_angle": {"samples": 400, "seeds": 1, "step_deg": 30, "cell": 0.05},
                              "adjustment": {"dt": 0.02}, "planning": {"tasks": [{"goal": [0, 0, 0]}]}}))
    direct = fs._core.treat(str(sc), str(fs.data_path()), stop_after=fs._core.StopAfter.adjustment)
    r8, tcp = rows["panda_link8"].iloc[0], rows[None].iloc[0]
    assert r8["set_a_count"] == direct.lock.set_a_count and r8["set_b_count"] == direct.lock.set_b_count
    assert r8["best_angle_deg"] == direct.lock.best_angle_deg
    assert r8["volume_m3"] != tcp["volume_m3"]
