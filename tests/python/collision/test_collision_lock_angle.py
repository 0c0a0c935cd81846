"""Lock-angle candidates with obstacles: a member of set A that collides is marked and never enters
set B (so it is never the chosen configuration), with counts. Checked against a numpy distance
(capsule axis to a sphere's centre) on every member of set A."""
import json
import re

import numpy as np
import pytest

import freeswing as fs
from freeswing.collision import collision_world

Q_FAIL = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
CAPSULES = (3, 4, 7)  # ssrms_bupt.yaml: radius 0.2 m, between DH frame origins i-1 and i
R_LINK, R_TANK = 0.2, 0.6
STUDY = dict(step=np.radians(2), range=np.radians((80, 110)), samples=1000, seeds=1)


def axis_distance(robot, q, p):
    F = robot.joint_frames(q)
    d = []
    for i in CAPSULES:
        a, b = F[i - 1][:3, 3], F[i][:3, 3]
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
        d.append(np.linalg.norm(a + t * (b - a) - p))
    return min(d)


def set_a(L) -> dict:
    """Set A as arrays: q (N, n), collides, in_b."""
    A = L.set_a
    return {"q": np.array([c.q for c in A]), "collides": np.array([c.collides for c in A], bool),
            "in_b": np.array([c.in_b for c in A], bool)}


@pytest.fixture(scope="module")
def free_study(bupt):
    return fs.lock_angle_study(bupt, "J2", q=Q_FAIL, **STUDY)


def test_colliding_members_of_set_a_leave_set_b(bupt, free_study):
    A = set_a(free_study)
    assert free_study.ok and free_study.set_a_colliding == 0 and not A["collides"].any()
    # A tank on the elbow (frame 3's origin) of the member of B whose elbow is farthest from the
    # arm at failure.
    elbows = np.array([bupt.joint_frames(q)[3][:3, 3] for q in A["q"]])
    clear = np.array([axis_distance(bupt, Q_FAIL, e) if b else -1 for e, b in zip(elbows, A["in_b"])])
    elbow = elbows[int(np.argmax(clear))]
    assert clear.max() > R_TANK + R_LINK
    world = collision_world(bupt, [{"name": "tank", "sphere": {"center": elbow.tolist(), "radius": R_TANK}}],
                            self_collision=False)
    L = fs.lock_angle_study(bupt, "J2", q=Q_FAIL, collision=world, **STUDY)
    expect = np.array([axis_distance(bupt, q, elbow) < R_TANK + R_LINK for q in A["q"]])
    np.testing.assert_array_equal(set_a(L)["q"], A["q"])  # the same set A, marked
    np.testing.assert_array_equal(set_a(L)["collides"], expect)
    assert 0 < expect.sum() < len(expect)
    assert L.set_a_colliding == expect.sum()
    assert L.set_b_colliding == (expect & A["in_b"]).sum() > 0
    np.testing.assert_array_equal(set_a(L)["in_b"], A["in_b"] & ~expect)
    assert L.set_b_count == free_study.set_b_count - L.set_b_colliding
    # the chosen configuration is free (numpy)
    assert L.ok and axis_distance(bupt, np.asarray(L.best_configuration), elbow) >= R_TANK + R_LINK
    js = json.loads(L.to_json())
    assert js["set_a_colliding"] == L.set_a_colliding and js["set_b_colliding"] == L.set_b_colliding


def test_every_member_colliding_empties_set_b_with_a_message(bupt):
    # A tank around the end-effector position: every member of A keeps that pose, so all collide
    # (the arm at failure too - the study itself does not check the failure configuration).
    tip = bupt.joint_frames(Q_FAIL)[7][:3, 3]
    world = collision_world(bupt, [{"name": "tank", "sphere": {"center": tip.tolist(), "radius": 0.3}}])
    L = fs.lock_angle_study(bupt, "J2", q=Q_FAIL, collision=world, **STUDY)
    assert not L.ok and L.set_b_count == 0 and L.set_a_colliding == L.set_a_count > 0
    assert "collide" in L.message and "set B is empty" in L.message
    # What decided is said: the relative rule's bounds (each index within 25 % of set A's best,
    # computed here from set A), not the absolute thresholds it never used.
    assert "w > 100" not in L.message and "relative rule (each index within 25 % of set A's best" in L.message
    I = np.array([[c.indices.manipulability, c.indices.condition_number, c.indices.min_singular_value]
                  for c in L.set_a])
    m = re.search(r"w >= ([0-9.e+-]+), kappa <= ([0-9.e+-]+), s >= ([0-9.e+-]+)\) keeps (\d+) of the (\d+)", L.message)
    assert m, L.message
    np.testing.assert_allclose([float(m.group(i)) for i in (1, 2, 3)],
                               [0.75 * I[:, 0].max(), I[:, 1].min() / 0.75, 0.75 * I[:, 2].max()], rtol=1e-3)
    kept = ((I[:, 0] >= 0.75 * I[:, 0].max()) & (I[:, 1] <= I[:, 1].min() / 0.75) & (I[:, 2] >= 0.75 * I[:, 2].max())).sum()
    assert int(m.group(4)) == kept == L.set_b_colliding and int(m.group(5)) == L.set_a_count


def test_world_of_another_robot_is_refused(bupt, canadarm2):
    with pytest.raises(ValueError, match="collision: the world of another robot"):
        fs.lock_angle_study(bupt, "J2", q=Q_FAIL, collision=collision_world(canadarm2), **STUDY)
