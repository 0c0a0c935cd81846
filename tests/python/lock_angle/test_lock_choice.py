"""The lock-angle choice (docs/lock_angle.md "The choice"): the Pareto set of the tied
configurations, the default rule (least joint motion among those tied in volume that pass the
relative set-B rule), exact grid angles and the reachable bands. Checked against independent
computations: joint motion the short way and the synchronised move's time in numpy, dominance
by brute force, set A by per-angle IK calls and the relative rule applied in numpy."""
import json

import numpy as np
import pytest

import freeswing as fs
from freeswing.lock_angle import lock_angle_study
from third_party_arms import erd_robot

PAPER_Q_DEG = [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61]


@pytest.fixture(scope="module")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


def short_way(frm, to, lo, hi):
    """to - from per joint, the short way among the equivalents of `to` within the limits."""
    out = np.empty(len(to))
    for i, (f, t, a, b) in enumerate(zip(frm, to, lo, hi)):
        c = [t + 2 * np.pi * j for j in range(-3, 4) if a - 1e-9 <= t + 2 * np.pi * j <= b + 1e-9]
        out[i] = (min(c, key=lambda x: abs(x - f)) if c else t) - f
    return out


def rate_limits(robot):
    v = np.where(robot.max_velocity > 0, robot.max_velocity, np.radians(4.0))  # docs/defaults.md
    a = np.where(robot.max_acceleration_given, robot.max_acceleration, v / 2.0)
    return v, a


def synced_time(d, v, a):
    """Rest-to-rest time of the straight joint move d, every joint within its speed and
    acceleration limits, all starting and stopping together (one trapezoid in s: 0 -> 1)."""
    nz = np.abs(d) > 0
    if not nz.any():
        return 0.0
    sv, sa = np.min(v[nz] / np.abs(d[nz])), np.min(a[nz] / np.abs(d[nz]))
    return 2 * np.sqrt(1 / sa) if sv * sv / sa >= 1 else 1 / sv + sv / sa


def non_dominated(members):
    """Brute force: indices of the members no other member dominates on (volume up, IKPI up,
    motion down, time down)."""
    X = np.array([[-m["volume_m3"], -m["ikpi"], m["motion_deg"], m["time_s"]] for m in members])
    keep = []
    for i in range(len(X)):
        dom = np.all(X <= X[i], axis=1) & np.any(X < X[i], axis=1)
        if not dom.any():
            keep.append(i)
    return keep


def relative_box(W, K, S, m):
    """Each index within m of the best over set A."""
    return (W >= (1 - m) * W.max()) & (K <= K.min() / (1 - m)) & (S >= (1 - m) * S.max())


def check_choice(robot, k, q, j):
    """The JSON's choice against independent computations."""
    ch, members = j["choice"], j["tied_configurations"]
    lo, hi = robot.lower, robot.upper
    v, a = rate_limits(robot)
    healthy = [i for i in range(robot.n) if i != k]
    for m in members:
        Q = np.radians(m["configuration_deg"])
        frm = q.copy()
        frm[k] = np.radians(m["angle_deg"])
        d = short_way(frm, Q, lo, hi)
        assert m["motion_deg"] == pytest.approx(np.degrees(np.linalg.norm(d)), abs=1e-9)
        assert m["time_s"] == pytest.approx(synced_time(d[healthy], v[healthy], a[healthy]), rel=1e-9, abs=1e-12)
    # The Pareto set is exactly the non-dominated competitors.
    front = [members[i] for i in non_dominated(members)]
    key = lambda m: tuple(np.round(m["configuration_deg"], 9))  # noqa: E731
    assert sorted(map(key, front)) == sorted(map(key, ch["pareto"]))
    assert all(m["pareto"] == (key(m) in set(map(key, front))) for m in members)
    # The winner is the member the rule names among them: least motion, then IKPI (nearest).
    best = min(front, key=lambda m: (round(m["motion_deg"], 7), -m["ikpi"]))
    assert ch["winner"]["motion_deg"] == pytest.approx(best["motion_deg"], abs=1e-6)
    assert ch["winner"]["pareto"]
    best_ikpi = max(front, key=lambda m: (m["ikpi"], -m["motion_deg"]))
    assert ch["other_rule"]["ikpi"] == pytest.approx(best_ikpi["ikpi"], abs=1e-12)
    return ch["winner"]


def test_pareto_set_and_winner_on_the_paper_arm(bupt):
    q = np.radians(PAPER_Q_DEG)
    r = lock_angle_study(bupt, "J2", q=q, samples=20000, seeds=2, step=np.radians(2.0))
    j = json.loads(r.to_json())
    assert len(j["choice"]["pareto"]) >= 1
    check_choice(bupt, 1, q, j)
    # The relative rule: each index within the margin of set A's best (numpy over set A).
    A = r.set_a
    W = np.array([c.indices.manipulability for c in A])
    K = np.array([c.indices.condition_number for c in A])
    S = np.array([c.indices.min_singular_value for c in A])
    th = j["thresholds"]
    box = relative_box(W, K, S, th["margin"])
    got = np.array([c.in_b for c in A])
    assert th["rule"] == "relative" and np.all(got[box])
    # The rest of set B is the configuration at failure's branch, within the looser floor.
    added = got & ~box
    assert added.sum() == th["branch_added"]
    assert np.all(relative_box(W, K, S, th["branch_margin"])[added])


def test_paper_configuration_competes_and_wins():
    """docs/lock_angle.md's example: from the paper's optimal configuration (J2 at 92°) the
    default keeps the arm on its own branch, not a far twin 180° away. 50 000 samples x 3 seeds
    (the default 400 000, whose tie band is 86-97° and -95...-83°, is in the slow tier: with
    50 000 the band is noise-wide, 70-110°)."""
    bupt = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    q = np.radians(PAPER_Q_DEG)
    r = lock_angle_study(bupt, "J2", q=q, samples=50000, seeds=3)
    j = json.loads(r.to_json())
    w = j["choice"]["winner"]
    assert 60 <= w["angle_deg"] <= 120 and w["motion_deg"] <= 15.0, w
    assert w["angle_deg"] in {c["angle_deg"] for c in j["candidates"] if c["tied"]}
    # ... and the paper's rule (IKPI first) is still there when asked for.
    ri = lock_angle_study(bupt, "J2", q=q, samples=50000, seeds=3, choose="ikpi")
    ji = json.loads(ri.to_json())
    tied = [m for m in ji["tied_configurations"]]
    assert ji["choice"]["winner"]["ikpi"] == pytest.approx(max(m["ikpi"] for m in tied), abs=1e-12)


@pytest.mark.slow
def test_cli_paper_case_at_the_default_size(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, "-m", "freeswing.cli", "lock-angle", "--robot",
                        str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2", "--q-deg",
                        *map(str, PAPER_Q_DEG), "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    w = json.loads(out.read_text())["choice"]["winner"]
    assert 80 <= w["angle_deg"] <= 100 and w["motion_deg"] <= 15.0, w


# The minimal scenarios' arms: TIAGo's and TIAGo Pro's (right) arm from the torso, J2 failed.
ARMS = {"tiago": [60, -20, -80, 90, 20, 30, 0], "tiago_pro": [-60, -30, 20, -70, 40, 30, 0]}


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_default_needs_no_more_motion_than_the_arms_own_angle(arm):
    """Brute force over set A (per-angle IK, indices and the relative rule in numpy): the default
    choice is the least motion over the members that pass the rule at the tied angles, and, when
    the arm's own angle ties, no more than the arm's own configuration there."""
    robot = erd_robot(arm)
    q = np.radians(ARMS[arm])
    k = 1
    r = lock_angle_study(robot, "J2", q=q, samples=20000, seeds=2, step=np.radians(2.0), ik_multistart_seeds=100)
    j = json.loads(r.to_json())
    win = check_choice(robot, k, q, j)
    pose = robot.fk(q)
    angles = np.asarray(r.angles)
    sols = []
    for ai, t in enumerate(angles):
        for s in fs.ik_locked(robot, "J2", t, pose, multistart_seeds=100):
            sols.append((ai, np.asarray(s, float)))
    Q = np.array([s for _, s in sols])
    d = fs.degraded_indices(robot, Q, failed_joint="J2")
    W, K, S = np.asarray(d.manipulability), np.asarray(d.condition_number), np.asarray(d.min_singular_value)
    assert len(sols) == r.set_a_count
    th = j["thresholds"]
    lo, hi = robot.lower, robot.upper
    AI = np.array([ai for ai, _ in sols])
    motion = np.empty(len(sols))
    for i, (ai, s) in enumerate(sols):
        frm = q.copy()
        frm[k] = angles[ai]
        motion[i] = np.degrees(np.linalg.norm(short_way(frm, s, lo, hi)))
    # The rule: the relative box, plus the branch (the member nearest the configuration at failure
    # at the angle nearest its own and at every angle of C) within the looser floor.
    passes = relative_box(W, K, S, th["margin"])
    floor = relative_box(W, K, S, th["branch_margin"])
    for ai in set(AI[passes]) | {int(np.argmin(np.abs(angles - q[k])))}:
        at = np.flatnonzero(AI == ai)
        near = at[np.argmin(motion[at])]
        passes[near] |= floor[near]
    assert passes.sum() == r.set_b_count
    tied = {c["angle_deg"] for c in j["candidates"] if c["tied"]}
    motions = [motion[i] for i in range(len(sols)) if passes[i] and r.angles_deg[AI[i]] in tied]
    assert motions, "no member of set A passes the rule at a tied angle"
    assert win["motion_deg"] == pytest.approx(min(motions), abs=1e-6)
    own = float(np.degrees(q[k]))
    own_c = [c for c in j["candidates"] if c["angle_deg"] == own]
    if own_c and own_c[0]["tied"]:
        assert win["motion_deg"] <= 1e-6  # the arm's own configuration, or one as near
    else:  # outside the tie band: say so, the test still checked the brute-force minimum
        print(f"{arm}: the arm's own angle {own} deg is not tied in volume")


def test_angles_are_the_grids_own_values(bupt):
    q = np.radians(PAPER_Q_DEG)
    r = lock_angle_study(bupt, "J2", q=q, samples=3000, seeds=1, step=np.radians(3.0))
    j = json.loads(r.to_json())
    for c in j["candidates"]:
        assert c["angle_deg"] == round(c["angle_deg"] / 3) * 3 and float(c["angle_deg"]).is_integer()
    assert j["best_angle_deg"] in {c["angle_deg"] for c in j["candidates"]}
    assert r.best_angle_deg == j["best_angle_deg"]
    # A step that is not integral over a given range: round(lo + k x step, 10).
    r = lock_angle_study(bupt, "J2", q=q, samples=2000, seeds=1, step=np.radians(0.7), range=np.radians((60.5, 70)))
    j = json.loads(r.to_json())
    got = [c["angle_deg"] for c in j["candidates"]]
    assert got and all(a == round(60.5 + round((a - 60.5) / 0.7) * 0.7, 10) for a in got)
    assert r.angles_deg[0] == 60.5 and r.angles_deg[-1] == round(60.5 + 13 * 0.7, 10)
    assert np.degrees(r.angles).min() >= 60 - 1e-9 and np.degrees(r.angles).max() <= 70 + 1e-9


def test_reachable_bands_mark_and_steer_the_choice(bupt):
    q = np.radians(PAPER_Q_DEG)
    kw = dict(samples=20000, seeds=2, step=np.radians(2.0))
    free = json.loads(lock_angle_study(bupt, "J2", q=q, **kw).to_json())
    tied = sorted(c["angle_deg"] for c in free["candidates"] if c["tied"])
    chosen = free["choice"]["winner"]["angle_deg"]
    assert len(tied) >= 2
    # A band that holds every tied angle but the chosen one: the choice moves to a reachable one.
    others = [a for a in tied if a != chosen]
    bands = [(np.radians(a - 0.5), np.radians(a + 0.5)) for a in others]
    r = lock_angle_study(bupt, "J2", q=q, reachable_bands=bands, **kw)
    j = json.loads(r.to_json())
    for c in j["candidates"]:
        assert c["reachable"] == any(lo - 1e-9 <= np.radians(c["angle_deg"]) <= hi + 1e-9 for lo, hi in bands)
    assert j["choice"]["winner"]["angle_deg"] in others and j["choice"]["winner"]["reachable"]
    assert not j["choice"]["chose_unreachable"] and j["choice"]["reachable_bands_given"]
    assert all(m["reachable"] for m in j["choice"]["pareto"])
    # The same volumes: the bands change the choice only.
    assert [c["volume_m3"] for c in j["candidates"]] == [c["volume_m3"] for c in free["candidates"]]
    # No tied angle reachable: the best is still chosen, and flagged.
    far = [(np.radians(-179.0), np.radians(-178.0))]
    j = json.loads(lock_angle_study(bupt, "J2", q=q, reachable_bands=far, **kw).to_json())
    assert j["choice"]["chose_unreachable"] and j["best_angle_deg"] == chosen
    with pytest.raises(fs.InputError, match="reachable_bands"):
        lock_angle_study(bupt, "J2", q=q, reachable_bands=[(1.0, 0.0)], **kw)
