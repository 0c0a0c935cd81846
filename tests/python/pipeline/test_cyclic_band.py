"""The band a free J1 of ssrms_bupt (cyclic: a fixed base in orbit) can be locked in, at the
packaged mission's first state, against the physics of the full arm written here (a numpy model
of the DH file, tests/python/pipeline/test_cyclic_treat.py): braked in motion with one healthy
joint j moving, mu (q1(T) - q1(0)) = p1(0) - p1(T) and p1(T) = M_1j(q(T)) qdot_j(T), so joint j's
band lies within rest +- max over q_j of |M_1j| v_j / mu (rest = q1(0) + p1(0) / mu), and it
holds the rest angle (v_j = 0). The issue's bound for several joints moving at once,
+- sum_j |M_1j| v_j / mu, is not reached by one joint at a time; the several-joint band (every
healthy joint at once braked in motion, the controller `cruise`) reaches it, and `treat` locks J1
at its edges with a motion checked here by the same momentum balance and by finite differences."""
import json

import numpy as np
import pandas as pd
import pytest
import yaml

import freeswing as fs
from test_cyclic_treat import dh_mass_matrix

pytestmark = pytest.mark.slow  # the bands: 6 joints x (25 set-points + 13 cruise speeds) simulations


@pytest.fixture(scope="module")
def j1_at_mission_start(tmp_path_factory):
    joints = yaml.safe_load(fs.data_path("robots", "ssrms_bupt.yaml").read_text())["joints"]
    m = pd.read_csv(fs.data_path("missions", "paper_task.csv"))
    q = m.iloc[0][[f"J{k}_deg" for k in range(1, 8)]].to_numpy(float)
    dq = m.iloc[0][[f"J{k}_rate_deg_s" for k in range(1, 8)]].to_numpy(float)
    d = dict(robot=str(fs.data_path("robots", "ssrms_bupt.yaml")), failed_joint="J1",
             q_at_failure_deg=q.tolist(), dq_at_failure_deg_s=dq.tolist(),
             lock_angle=dict(samples=300, seeds=1, step_deg=1),
             planning=dict(tasks=[dict(name="paper_goal", goal=[4.5, 2.4, 0.3])]))
    p = tmp_path_factory.mktemp("j1") / "j1.json"
    p.write_text(json.dumps(d))
    R = fs._core.treat(str(p), str(fs.data_path()), stop_after=fs._core.StopAfter.study)
    return joints, np.radians(q), np.radians(dq), R


def _physics(joints, q, dq):
    M = dh_mass_matrix(joints, q)
    mu = M[0, 0] / 5.0  # the default friction: M_pp / 5 s (docs/defaults.md)
    v = np.radians([j["max_velocity_deg_s"] for j in joints])
    rest = q[0] + (M @ dq)[0] / mu
    return M, mu, v, rest


def test_each_joints_band_is_within_what_its_momentum_allows(j1_at_mission_start):
    joints, q, dq, R = j1_at_mission_start
    M, mu, v, rest = _physics(joints, q, dq)
    bands = {k: v for k, v in R.adjustment.reachable_bands.items() if "+" not in k}
    assert sorted(bands) == [f"J{j}" for j in range(2, 8)]
    assert set(R.adjustment.reachable_bands) - set(bands) == {"J2+J3+J4+J5+J6+J7"}
    for name, ivs in bands.items():
        j = int(name[1:]) - 1
        assert ivs, name
        lo, hi = np.radians(joints[j]["limits_deg"])
        peak = 0.0
        for qj in np.linspace(lo, hi, 181):  # q1 does not enter M: only q_j moves
            qq = q.copy()
            qq[j] = qj
            peak = max(peak, abs(dh_mass_matrix(joints, qq)[0, j]))
        reach = peak * v[j] / mu
        flat = np.asarray(ivs, float)
        assert flat.min() >= rest - reach - 1e-6 and flat.max() <= rest + reach + 1e-6, (name, np.degrees(flat),
                                                                                          np.degrees([rest, reach]))
        assert any(a - 1e-6 <= rest <= b + 1e-6 for a, b in ivs), name  # holding still: the rest angle
    # The widest (J3 here) reaches at least a degree either way: the joint is not pinned to its rest angle.
    union = np.asarray([iv for ivs in bands.values() for iv in ivs])
    assert union.min() < rest - np.radians(1) and union.max() > rest + np.radians(1)


def test_band_is_at_least_the_sum_over_the_healthy_joints(j1_at_mission_start):
    joints, q, dq, R = j1_at_mission_start
    M, mu, v, rest = _physics(joints, q, dq)
    S = np.sum(np.abs(M[0, 1:]) * v[1:]) / mu
    single = np.asarray([iv for k, ivs in R.adjustment.reachable_bands.items() if "+" not in k for iv in ivs])
    assert single.min() > rest - S or single.max() < rest + S  # one joint at a time does not
    several = R.adjustment.reachable_bands["J2+J3+J4+J5+J6+J7"]
    assert any(a <= rest - S and b >= rest + S for a, b in several), (np.degrees(several), np.degrees([rest, S]))


@pytest.mark.parametrize("side", [-1, 1])
def test_cruise_locks_j1_beyond_every_single_joint(j1_at_mission_start, tmp_path, side):
    """At rest +- S (beyond what any one joint reaches), `adjust` with active auto brakes J1 there
    by several joints at once: the full arm's momentum balance on the written series (numpy
    model), the passive joint at rest at the lock angle, every series within the file's limits
    by finite differences."""
    from freeswing.report.data import table_columns

    joints, q, dq, R = j1_at_mission_start
    M, mu, v, rest = _physics(joints, q, dq)
    S = np.sum(np.abs(M[0, 1:]) * v[1:]) / mu
    target = rest + side * 1.02 * S
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    res = fs.adjust(robot, "J1", q, target, fs.AdjustmentOptions(band_samples=0), dq=dq)
    # Several joints at once: cruise where its root search brackets the target, else ocp.
    assert res.passive.settled and res.passive.controller in ("cruise", "ocp"), res.message
    assert sorted(res.passive.active_joints) == list(range(1, 7))
    # Inside the momentum bound: auto's condition lets every several-joint controller try.
    assert not any(a["message"].startswith("not tried") for a in res.attempts)
    P = table_columns(res.tables())["adjust_passive.csv"]
    t = P["t_s"]
    Q = np.radians(np.column_stack([P[f"J{i}_deg"] for i in range(1, 8)]))
    V = np.radians(np.column_stack([P[f"J{i}_rate_deg_s"] for i in range(1, 8)]))
    T = res.passive.passive_settle_time
    i = int(np.searchsorted(t, T - 1e-9)) - 1
    after = t >= T - 1e-9
    assert np.abs(Q[after, 0] - target).max() < np.radians(0.1)
    assert np.abs(np.degrees(V[after, 0])).max() < 0.01
    assert np.abs(V[i, 1:]).max() > 1e-3  # braked in motion
    pT = (dh_mass_matrix(joints, Q[i]) @ V[i])[0]
    p0 = (M @ dq)[0]
    assert mu * (Q[i, 0] - q[0]) == pytest.approx(p0 - pT, rel=5e-3)
    dt = np.diff(t)
    for j in range(1, 7):
        lo, hi = np.radians(joints[j]["limits_deg"])
        assert Q[:, j].min() >= lo and Q[:, j].max() <= hi
        w = np.diff(Q[:, j]) / dt
        assert np.abs(w).max() <= v[j] * (1 + 1e-6)
        acc = np.diff(w) / (0.5 * (dt[1:] + dt[:-1]))
        assert np.abs(acc).max() <= np.radians(joints[j]["max_acceleration_deg_s2"]) * (1 + 1e-3)


def test_an_infeasible_atlas_row_of_j1_gives_the_band(j1_at_mission_start, tmp_path):
    """The atlas row (column reachable_band_deg: the union, flat, in degrees) says which angles the
    healthy joints could lock J1 at, whatever stage made the row infeasible."""
    from freeswing.atlas.mission import write_mission

    joints, q, dq, R = j1_at_mission_start
    m = write_mission(tmp_path / "m.csv", [0.0], [np.degrees(q).tolist()], [np.degrees(dq).tolist()])
    df = fs.atlas(str(fs.data_path("missions", "paper_task.yaml")), mission=m, joints=["J1"], samples=300, seeds=1,
                  scheduler="inline", progress=False)
    row = df.iloc[0]
    _, _, _, rest = _physics(joints, q, dq)
    band = np.reshape(row["reachable_band_deg"], (-1, 2))
    union = np.degrees([iv for ivs in R.adjustment.reachable_bands.values() for iv in ivs])
    assert band.min() == pytest.approx(union.min(), abs=1e-9) and band.max() == pytest.approx(union.max(), abs=1e-9)
    assert any(a - 1e-6 <= np.degrees(rest) <= b + 1e-6 for a, b in band)
    if row["status"] == "infeasible":
        assert row["message"]
    else:  # done: locked inside the band
        assert any(a - 0.05 <= row["locked_at_deg"] <= b + 0.05 for a, b in band)


def test_auto_skips_several_joints_outside_the_momentum_bound(j1_at_mission_start):
    """auto's necessary condition (docs/dynamics.md, "When auto tries several joints"): a cyclic
    J1 braked at rest lies within rest +- sum_j v_j Mbar_1j / mu, whatever moves it. A target
    beyond is not given to cruise or ocp; the bound the message quotes holds on 2000 random
    configurations of the numpy model (|M_1j(q)| <= Mbar_1j), and it is far from empty."""
    import re

    joints, q, dq, _ = j1_at_mission_start
    M, mu, v, rest = _physics(joints, q, dq)
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    target = np.radians(170.0)
    res = fs.adjust(robot, "J1", q, target, fs.AdjustmentOptions(band_samples=0), dq=dq)
    assert res.status == 3
    several = [a for a in res.attempts if a["controller"] in ("cruise", "ocp")]
    assert [a["controller"] for a in several] == ["cruise", "ocp"][:len(several)] and several
    for a in several:
        assert a["message"].startswith("not tried: J1 is cyclic"), a["message"]
    m = re.search(r"within ([-\d.e+]+) \+- ([\d.e+]+) deg", several[-1]["message"])
    r, bound = np.radians(float(m.group(1))), np.radians(float(m.group(2)))
    assert r == pytest.approx(rest, abs=2e-5) and abs(target - rest) > bound  # printed to 5 digits
    rng = np.random.default_rng(7)
    seen = max(np.sum(np.abs(dh_mass_matrix(joints, rng.uniform(-np.pi, np.pi, 7))[0, 1:]) * v[1:]) / mu
               for _ in range(2000))
    assert np.sum(np.abs(M[0, 1:]) * v[1:]) / mu <= seen <= bound


def test_the_condition_leaves_non_cyclic_joints_to_ocp():
    """The condition is for cyclic joints only: xArm7 J4 at 76.4 deg (the low-friction case ocp
    treats where no single joint does, tests/python/dynamics/test_ocp.py) is not cyclic with its
    proximal neighbour J3 moving, so auto never withholds it from ocp (and the J1 case above,
    inside the bound, is given to it). By the numpy-free check here: Pinocchio's mass matrix of
    the whole arm changes with q4 (it does not with q1, the cyclic J1 in orbit)."""
    from test_cyclic_treat import pin_mass_matrix
    from third_party_arms import erd_robot

    robot = erd_robot("xarm7")
    q = np.radians([0, 20, 0, 76.4, 0, 40, 0])
    assert not fs._core.passive_is_cyclic(fs.reconfigure(robot, "J4", q, active="J3"))
    M = pin_mass_matrix("xarm7", robot)
    q4, q1 = q.copy(), q.copy()
    q4[3] += 0.3
    q1[0] += 0.3
    assert np.abs(M(q4) - M(q)).max() > 1e-3 and np.abs(M(q1) - M(q)).max() < 1e-9
