"""ompl-joint on a second third-party arm, example-robot-data's xArm7 (unmodified URDF: its
<collision> elements are the link meshes, non-convex, checked as triangle meshes). J5 braked,
a ball on the direct joint-space move to a goal 0.3 m along y. Checked independently of FCL: the STL files
read here, posed by Pinocchio's forward kinematics, and the ball's distance to every triangle in
numpy at every state of the joint path resampled to 1 cm of link-point motion; the path ends at
an IK solution whose forward kinematics is the goal pose; the straight joint-space line to the
nearest goal solution strikes the ball; the arm can fly the path (joint_path_trajectory within
the limits by finite differences, ending at the goal). Self-collision off: with the xArm7's
non-convex link meshes a certified motion's self distances take ~10x the ball's, too slow for
the default tier."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.collision import collision_world
from numpy_geometry import point_to_triangles, resample
from test_collision_ompl_joint import open_map
from test_collision_panda import read_stl
from third_party_arms import erd_path

pin = pytest.importorskip("pinocchio")

URDF = erd_path("xarm_description/urdf/xarm7.urdf")
Q0 = np.radians([0, 20, 0, 60, 0, 40, 0])


@pytest.fixture(scope="module")
def xarm7_meshes():
    """{urdf link: triangles (M, 3, 3) in the link frame} of the URDF's <collision> meshes."""
    share = URDF.parents[2]  # .../robots
    out = {}
    for link in ET.parse(URDF).getroot().iter("link"):
        for c in link.iter("collision"):
            g = c.find("geometry")[0]
            assert g.tag == "mesh" and c.find("origin").get("xyz") == "0 0 0" and c.find("origin").get("rpy") == "0 0 0"
            rel = g.get("filename").split("package://example-robot-data/robots/", 1)[1]
            out[link.get("name")] = read_stl(share / rel).reshape(-1, 3, 3)
    return out


def ball_distance(model, meshes, Q, c, r):
    """(N,) numpy distance from the ball (c, r) to the xArm7's link meshes along Q, exact where a
    link's bounding ball comes within 5 cm, that ball's (lower) distance elsewhere."""
    data = model.createData()
    best = np.full(len(Q), np.inf)
    local = {link: np.empty((len(Q), 3)) for link in meshes}
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        for link in meshes:
            M = data.oMf[model.getFrameId(link)]
            local[link][k] = M.rotation.T @ (c - M.translation)
    for link, T in meshes.items():
        V = T.reshape(-1, 3)
        ctr = V.mean(0)
        rad = np.linalg.norm(V - ctr, axis=1).max()
        lower = np.linalg.norm(local[link] - ctr, axis=1) - rad - r
        near = np.flatnonzero(lower < 0.05)
        d = np.maximum(lower, 0.05)
        for chunk in np.array_split(near, max(1, len(near) // 20)):
            if len(chunk):
                d[chunk] = point_to_triangles(local[link][chunk], T) - r
        best = np.minimum(best, d)
    return best


def test_joint_path_is_free_reaches_the_goal_and_is_flown_xarm7(xarm7_meshes):
    robot = fs.Robot.from_file(str(URDF))
    model = pin.buildModelFromUrdf(str(URDF))
    assert model.nq == 7
    F = robot.fk(Q0)
    p0 = F[:3, 3]
    goal = p0 + [0, 0.3, 0]
    # The ball where the hand passes midway on the straight joint-space line to the nearest goal
    # solution (so the direct move strikes it).
    pose = F.copy()
    pose[:3, 3] = goal
    S = fs.ik_locked(robot, "J5", Q0[4], pose)
    q_goal = S[np.argmin(np.abs(S - Q0).sum(1))]
    c, r = robot.fk(0.5 * (Q0 + q_goal))[:3, 3], 0.05
    world = collision_world(robot, [{"name": "ball", "sphere": {"center": c.tolist(), "radius": r}}],
                            self_collision=False)
    res = fs.plan(open_map(lo=-1.5, cells=30, cell=0.1), p0, goal, planner="ompl-joint:RRTConnect", seed=3,
                  # RRTConnect stops at its first path: a long limit costs nothing when it
                  # succeeds, and a loaded machine (0.5 s failed at load 15) does not fail it.
                  time_limit=10.0, arm=(robot, "J5", Q0, F[:3, :3], world))
    assert res.found, res.status
    J = res.joint_path
    assert np.allclose(J[0], Q0) and np.all(J[:, 4] == Q0[4])
    assert np.all((J >= robot.lower - 1e-12) & (J <= robot.upper + 1e-12))
    G = robot.fk(J[-1])
    assert np.linalg.norm(G[:3, 3] - goal) < 1e-6 and np.abs(G[:3, :3] - F[:3, :3]).max() < 1e-6
    reach = 1.2  # m: bounds the xArm7's chain (about 1 m from J1 to the flange)
    dense = resample(J, 0.01, reach)
    d = ball_distance(model, xarm7_meshes, dense, c, r)
    assert len(dense) > 50 and d.min() > 0, d.min()
    line = resample(np.array([Q0, q_goal]), 0.01, reach)
    assert ball_distance(model, xarm7_meshes, line, c, r).min() < 0
    # The arm flies this path within the limits (finite differences of the samples).
    T = fs.joint_path_trajectory(robot, "J5", J, goal, F[:3, :3], dt=0.02)
    assert T.ok, T.message
    L = _core.motion_limits(robot)
    h = np.diff(T.t)
    v = np.diff(T.q, axis=0) / h[:, None]
    assert (np.abs(v) / L.velocity).max() <= 1 + 1e-6
    a = 2 * (v[1:] - v[:-1]) / (h[1:] + h[:-1])[:, None]
    assert (np.abs(a) / L.acceleration).max() <= 1 + 1e-6
    assert np.linalg.norm(robot.fk(T.q[-1])[:3, 3] - goal) < 1e-6
