"""The fixed-attitude-branch DWWIKP through Python: layers, files, CLI, and on the paper scenario
(the state the C++ treatment leaves the arm in) paths planned on it that the joint trajectory
actually follows, unlike paths planned on the all-branch map."""
import json
import subprocess
import sys

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.data import data_dir
from freeswing.voxelmap import VoxelMap

LOCKED = np.radians(92.0)
PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
RANGES = {"manipulability": [2.1e-7, 215.3], "condition_number": [4.43, 7.04e7],
          "min_singular_value": [7.9e-8, 0.99993]}


def small_box(robot, q, half=3.0):
    p = robot.fk(q)[:3, 3]
    return [*(p - half), *(p + half)]


def test_layers_meta_and_round_trip(bupt, tmp_path):
    box = small_box(bupt, PAPER_Q)
    m = fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="fixed-attitude-branch", box=box, cell=0.5,
                     ranges=RANGES, progress=False)
    f = fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="fixed-attitude", box=box, cell=0.5,
                     ranges=RANGES, progress=False)
    p = fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="fixed-attitude-branch", box=box, cell=0.5,
                     ranges=RANGES, progress=False, branch_solver="per-cell")
    assert m.meta["mode"] == "fixed-attitude-branch"
    assert m.meta["branch"]["start_continued"] and m.meta["branch"]["max_step_deg"] == pytest.approx(25)
    assert m.meta["branch"]["solver"] == "continuation" and p.meta["branch"]["solver"] == "per-cell"
    Q = fs.branch_configurations(m)
    assert Q.shape == (*m.shape, 7) and Q.dtype == np.float32
    on = np.isfinite(m.ikpi)
    assert np.array_equal(on, np.isfinite(Q[..., 0]))
    # Newton continuation between neighbours = the per-cell all-solutions branch (same cells,
    # same configurations); count is 1 on the continued branch, the solutions per centre per cell.
    P = fs.branch_configurations(p)
    assert np.array_equal(on, np.isfinite(P[..., 0]))
    # The start cell holds the arm's own configuration (at its exact end-effector position, not
    # the cell's centre: the trajectory starts there); per-cell, the solution at the centre.
    start = tuple(np.floor((bupt.fk(PAPER_Q)[:3, 3] - m.origin) / m.cell).astype(int))
    np.testing.assert_allclose(Q[start], PAPER_Q, atol=1e-6)
    on_start = on.copy()
    on[start] = False  # the other cells: the centre's solutions
    np.testing.assert_allclose(Q[on], P[on], atol=1e-6)
    assert np.array_equal(m.layers["count"], on_start.astype(np.int32))
    # Subset of the all-branch map, never below its minimum; same solution counts.
    assert not np.any(on & ~np.isfinite(f.ikpi))
    assert np.all(m.ikpi[on] >= f.ikpi[on])
    assert np.array_equal(p.layers["count"], f.layers["count"])
    assert 0 < on_start.sum() < np.isfinite(f.ikpi).sum()
    # FK of the stored configurations (numpy side) = the cell centres, with the start's attitude.
    idx = np.argwhere(on)[::7]
    R0 = bupt.fk(PAPER_Q)[:3, :3]
    for i in idx:
        T = bupt.fk(Q[tuple(i)].astype(float))
        assert np.linalg.norm(T[:3, 3] - (m.origin + m.cell * (i + 0.5))) < 2e-5
        assert np.linalg.norm(T[:3, :3] - R0) < 2e-6
    # The value is the IKPI of the stored configuration (the map's normalization).
    u = fs.ikpi(bupt, Q[on][:50].astype(float), "J2", ranges=m.meta["ranges"])
    np.testing.assert_allclose(m.ikpi[on][:50], u, atol=1e-4)
    m.save(tmp_path / "b.npz")
    back = VoxelMap.load(tmp_path / "b.npz")
    np.testing.assert_array_equal(fs.branch_configurations(back), Q)
    assert back.meta["branch"] == m.meta["branch"]


def test_argument_errors(bupt):
    with pytest.raises(ValueError, match="branch_start"):
        fs.build_map(bupt, "J2", LOCKED, bupt.fk(PAPER_Q), mode="fixed-attitude-branch", progress=False)
    q = PAPER_Q.copy()
    q[1] = np.radians(80)
    with pytest.raises(fs.InputError, match="locked angle"):
        fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="fixed-attitude-branch", branch_start=q,
                     box=small_box(bupt, PAPER_Q), ranges=RANGES, progress=False)
    with pytest.raises(ValueError, match="branch_start"):
        fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="fixed-attitude", branch_start=PAPER_Q,
                     progress=False)


def test_cli(tmp_path):
    base = [sys.executable, "-m", "freeswing.cli", "map", "--robot",
            str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2", "--mode",
            "fixed-attitude-branch", "--samples", "2000", "--cell", "2", "--out", str(tmp_path / "m.npz")]
    q = ["114.46", "92", "46.85", "105.59", "-75.09", "-77.02", "-160.61"]
    r = subprocess.run(base + ["--locked-deg", "92", "--q-deg", *q], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    m = VoxelMap.load(tmp_path / "m.npz")
    assert m.meta["mode"] == "fixed-attitude-branch" and "branch_q7" in m.layers
    r = subprocess.run(base + ["--locked-deg", "93", "--q-deg", *q], capture_output=True, text=True)
    assert r.returncode == 2 and "--locked-deg" in r.stderr


def state_of(bupt, out, s):
    """The state the C++ treatment left the arm in (from its files): q_final, lock, pose, map."""
    assert s["map"]["mode"] == "fixed-attitude-branch"
    q_final = np.radians(s["adjustment"]["final_configuration_deg"])
    lock = np.radians(s["map"]["locked_angle_deg"])
    q_final[1] = lock
    pose = bupt.fk(np.radians(s["q_at_failure_deg"]))
    return q_final, lock, pose, VoxelMap.load(out / "map.npz")


def _newton_track(robot, locked, qa, pa, pb, R, steps=20):
    """Newton, written here, from configuration qa (end-effector at pa, attitude R) along the
    straight segment to pb, the locked joint fixed: the configuration it arrives at."""
    q = np.array(qa, float)
    free = [i for i in range(robot.n) if i != locked]
    for k in range(1, steps + 1):
        p = pa + k / steps * (pb - pa)
        for _ in range(50):
            T = robot.fk(q)
            Re = R @ T[:3, :3].T
            w = np.arccos(np.clip((np.trace(Re) - 1) / 2, -1, 1))
            ax = np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])
            rot = ax * (w / (2 * np.sin(w))) if w > 1e-12 else 0.5 * ax
            e = np.r_[p - T[:3, 3], rot]
            if np.linalg.norm(e) < 1e-11:
                break
            q[free] += np.linalg.solve(robot.jacobian(q)[:, free], e)
    return q


@pytest.mark.slow
def test_paper_scenario_both_tasks_plan_and_follow(bupt, paper_treated):
    out, s = paper_treated
    _, _, pose, m = state_of(bupt, out, s)
    assert s["exit_code"] == 0, s["message"]
    assert [t["ok"] for t in s["tasks"]] == [True, True]
    # The second goal lies across J1's axis, where the joints change fast from cell to cell (up to
    # 25.6° to a corner neighbour 0.87 m away, within the step per distance); its straight line
    # is on the branch: between every two consecutive cells it crosses, Newton written here from
    # one cell's stored configuration along the segment between their centres lands on the
    # other's (one branch, no seam).
    detour = s["tasks"][1]
    origin, cell = np.asarray(m.origin), m.cell
    Q = np.stack([np.asarray(m.layers[f"branch_q{i + 1}"], float) for i in range(7)], axis=-1)
    a, b = np.asarray(detour["start"]), np.asarray(detour["goal"])
    cells = []
    for x in np.linspace(0, 1, 2000):
        c = tuple(np.floor((a + x * (b - a) - origin) / cell).astype(int))
        if not cells or cells[-1] != c:
            cells.append(c)
    assert len(cells) > 10
    for c, d in zip(cells, cells[1:]):
        assert np.isfinite(Q[c]).all() and np.isfinite(Q[d]).all(), (c, d)
        centre = lambda i: origin + cell * (np.asarray(i) + 0.5)  # noqa: E731
        q = _newton_track(bupt, 1, Q[c], centre(c), centre(d), pose[:3, :3])
        np.testing.assert_allclose(q, Q[d], atol=2e-5)  # float32 storage
    assert detour["path"]["cells_unreachable"] == 0


def test_paths_on_the_branch_map_are_followed(bupt, treated):
    scenario, out, s = treated
    q_final, lock, pose, tm = state_of(bupt, out, s)
    sc = _core.load_scenario(str(scenario), str(data_dir()))
    kw = dict(seed=1, cell=sc["map"]["cell"], samples=sc["map"]["samples"], progress=False)  # the scenario's
    from freeswing.collision import scenario_world

    world = scenario_world(scenario)  # the scenario's collision settings (the paper's: self-collision)
    m = fs.build_map(bupt, "J2", lock, pose, mode="fixed-attitude-branch", branch_start=q_final, collision=world,
                     **kw)
    # The same map as the treatment's (same ranges, box, branch start, collision world).
    np.testing.assert_array_equal(m.ikpi, tm.ikpi)
    f = fs.build_map(bupt, "J2", lock, pose, mode="fixed-attitude", **kw)
    p0 = bupt.fk(q_final)[:3, 3]
    start = np.asarray(s["pose_at_failure"]["position_m"])
    rng = np.random.default_rng(5)

    def follow_rate(vmap, n):
        cells = np.argwhere(np.isfinite(vmap.ikpi) & (vmap.ikpi >= 1.2))
        planned = followed = 0
        for c in cells[rng.permutation(len(cells))]:
            goal = vmap.origin + vmap.cell * (c + 0.5)
            r = fs.plan(vmap, start, goal, planner="astar-ikpi", reduce=True)
            if not r.found:
                continue
            wp = np.asarray(r.waypoints)
            wp[0] = p0
            planned += 1
            followed += _core.joint_trajectory(bupt, "J2", q_final, wp).ok
            if planned == n:
                break
        return planned, followed

    planned, followed = follow_rate(m, 25)
    assert planned == 25 and followed == 25
    # The all-branch map plans paths the arm cannot follow (measured: 5 of 25 fail on the
    # test-sized scenario, ~3 in 4 on the paper's).
    planned, followed = follow_rate(f, 25)
    assert planned == 25 and followed < planned


def test_treatment_returns_the_branch_layers(bupt, treated):
    _, out, s = treated
    q_final, _, _, m = state_of(bupt, out, s)
    Q = fs.branch_configurations(m)
    on = np.isfinite(m.ikpi)
    assert Q.shape == on.shape + (7,) and np.array_equal(on, np.isfinite(Q[..., 0]))
    # The start cell's configuration is q_final carried to the cell centre: close to q_final.
    i = tuple(int(x) for x in np.floor((bupt.fk(q_final)[:3, 3] - m.origin) / m.cell))
    assert on[i] and np.abs(Q[i] - q_final).max() < np.radians(25)
