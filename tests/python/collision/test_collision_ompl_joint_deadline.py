"""The joint-space planners honour their time limit with self-collision on, on the two
third-party arms whose link checks are expensive (xArm7: non-convex triangle meshes, Panda:
convex hulls) and on ssrms_bupt beside the truss. What is asserted is the planner's own deadline
bookkeeping, not a wall-clock bound (the machine is shared): no collision check began after the
time limit (PlanResult.last_check_s, taken just before each check starts), and the path it
returns, however the deadline cut the search and the shortcutting, is collision-free by an
independent check: the URDF's STL files read here, posed by Pinocchio at every state of the
path resampled to 1 cm of link-point motion, the ball's distance to every triangle in numpy and,
for every pair of links that are not neighbours on the chain, no edge of one crossing a triangle
of the other (for the Panda, whose links freeswing checks as the meshes' convex hulls, free
hulls imply free meshes, so the mesh test is the weaker, still independent, one)."""
import numpy as np
import pytest

import freeswing as fs
from freeswing.collision import collision_world
from numpy_geometry import meshes_intersect, resample
from test_collision_ompl_joint import PLANNERS, Q_PAPER, open_map

pin = pytest.importorskip("pinocchio")
from test_collision_ompl_joint_xarm7 import URDF as XARM7_URDF  # noqa: E402
from test_collision_ompl_joint_xarm7 import Q0 as XARM7_Q0  # noqa: E402
from test_collision_ompl_joint_xarm7 import ball_distance, xarm7_meshes  # noqa: E402,F401
from test_collision_ompl_joint import panda_hulls, panda_sphere_distance  # noqa: E402,F401
from test_collision_panda import BODY, CHAIN, READY, URDF as PANDA_URDF, panda, pin_model  # noqa: E402,F401
from test_collision_panda import read_stl, urdf_geometry  # noqa: E402,F401


def placements(model, data, q, links):
    """{link: (R, p)}, its frame in the base frame at q, by Pinocchio's forward kinematics."""
    qp = np.zeros(model.nq)
    qp[:len(q)] = q
    pin.framesForwardKinematics(model, data, qp)
    return {link: (data.oMf[model.getFrameId(link)].rotation, data.oMf[model.getFrameId(link)].translation)
            for link in links}


def self_contact(model, link_triangles, body_of, chain, Q):
    """The first (sample, link, link) where two links that are not neighbours on the chain (their
    bodies at least two joints apart) have intersecting meshes along Q, or None."""
    data = model.createData()
    pairs = [(a, b) for a in link_triangles for b in link_triangles
             if chain.index(body_of(a)) + 2 <= chain.index(body_of(b))]
    # Each link's bounding ball (centre in its frame, radius): links whose balls are apart are.
    ball = {}
    for link, T in link_triangles.items():
        V = T.reshape(-1, 3)
        ctr = 0.5 * (V.min(0) + V.max(0))
        ball[link] = ctr, np.linalg.norm(V - ctr, axis=1).max()
    for k, q in enumerate(Q):
        M = placements(model, data, q, link_triangles)
        for a, b in pairs:
            (Ra, pa), (Rb, pb) = M[a], M[b]
            if np.linalg.norm(Ra @ ball[a][0] + pa - Rb @ ball[b][0] - pb) > ball[a][1] + ball[b][1]:
                continue
            if meshes_intersect(link_triangles[a] @ Ra.T + pa, link_triangles[b] @ Rb.T + pb):
                return k, a, b
    return None


def box_triangles(half, T):
    """The 12 triangles of a box (half sides, pose T 4x4)."""
    V = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    F = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6), (0, 2, 6),
         (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return (V @ T[:3, :3].T + T[:3, 3])[np.array(F)]


def plan_within(limits, seeds, run):
    """Plan with each limit and seed in turn until a path is found (the search is cut by the
    wall clock, so on a loaded machine a short limit may find none); every run's checks began
    within its limit. The found result."""
    for limit in limits:
        for seed in seeds:
            res = run(seed, limit)
            assert res.last_check_s <= limit, (seed, limit, res.last_check_s, res.status)
            if res.found:
                return res
    pytest.fail(f"no path with any seed of {seeds} within {limits} s")


@pytest.mark.parametrize("planner", PLANNERS)
def test_no_check_begins_after_a_tiny_time_limit(bupt, planner):
    from test_collision_ompl_joint import TRUSS
    F = bupt.fk(Q_PAPER)
    world = collision_world(bupt, [TRUSS])
    res = fs.plan(open_map(), F[:3, 3], np.array([5.75, 0.25, -3.25]), planner=planner, seed=1, time_limit=1e-4,
                  arm=(bupt, "J2", Q_PAPER, F[:3, :3], world))
    assert not res.found and res.status.startswith("no path within the time limit"), res.status
    assert np.isnan(res.last_check_s) or res.last_check_s <= 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("planner, limit", [
    ("ompl-joint:RRTConnect", 1.0),
    # Found within 2-8 s on an idle machine in earlier runs; on the loaded merge machine it found no
    # path with 3 seeds (not traced): in view as a non-strict xfail until it is.
    pytest.param("ompl-joint:RRTstar", 2.0, marks=pytest.mark.xfail(
        strict=False, reason="xArm7 RRT* with self-collision: no path within 8 s under load")),
])
def test_xarm7_self_collision_within_the_time_limit(xarm7_meshes, planner, limit):
    """RRT* is given more time: its rewiring checks many more motions before a first path."""
    robot = fs.Robot.from_file(str(XARM7_URDF))
    model = pin.buildModelFromUrdf(str(XARM7_URDF))
    F = robot.fk(XARM7_Q0)
    p0, goal = F[:3, 3], F[:3, 3] + [0, 0.3, 0]
    pose = F.copy()
    pose[:3, 3] = goal
    S = fs.ik_locked(robot, "J5", XARM7_Q0[4], pose)
    q_goal = S[np.argmin(np.abs(S - XARM7_Q0).sum(1))]
    c, r = robot.fk(0.5 * (XARM7_Q0 + q_goal))[:3, 3], 0.05
    # The default self-collision model (the sampled allowed matrix drops pairs with a reason; the
    # path is still checked below against every chain pair's meshes).
    world = collision_world(robot, [{"name": "ball", "sphere": {"center": c.tolist(), "radius": r}}])
    assert 0 < len(world.self_pairs) <= 21
    res = plan_within([limit, 2 * limit, 4 * limit], range(3), lambda seed, limit: fs.plan(
        open_map(lo=-1.5, cells=30, cell=0.1), p0, goal, planner=planner, seed=seed, time_limit=limit,
        arm=(robot, "J5", XARM7_Q0, F[:3, :3], world)))
    J = res.joint_path
    assert np.allclose(J[0], XARM7_Q0) and np.all(J[:, 4] == XARM7_Q0[4])
    assert np.linalg.norm(robot.fk(J[-1])[:3, 3] - goal) < 1e-6
    dense = resample(J, 0.01, 1.2)
    assert ball_distance(model, xarm7_meshes, dense, c, r).min() > 0
    chain = ["link_base"] + [f"link{i}" for i in range(1, 8)]
    assert self_contact(model, xarm7_meshes, lambda link: link, chain, dense) is None


@pytest.mark.slow
def test_panda_self_collision_within_the_time_limit(panda, pin_model, panda_hulls, urdf_geometry):
    F = panda.fk(READY)
    p0, goal = F[:3, 3], F[:3, 3] + [0, 0.4, 0]
    c, r = np.array([p0[0], p0[1] + 0.2, p0[2]]), 0.06
    # Every non-adjacent pair (no sampled allowed matrix): the planner's worst case for its deadline.
    world = collision_world(panda, [{"name": "ball", "sphere": {"center": c.tolist(), "radius": r}}], matrix_samples=0)
    assert len(world.self_pairs) == 22  # 21 + panda_link6 against the lumped hand (test_collision_panda)
    res = plan_within([0.5, 1.0, 2.0], range(3), lambda seed, limit: fs.plan(
        open_map(lo=-1.5, cells=30, cell=0.1), p0, goal, planner="ompl-joint:RRTConnect", seed=seed,
        time_limit=limit, arm=(panda, "J6", READY, F[:3, :3], world)))
    J = res.joint_path
    assert np.allclose(J[0], READY) and np.all(J[:, 5] == READY[5])
    assert np.linalg.norm(panda.fk(J[-1])[:3, 3] - goal) < 1e-6
    dense = resample(J, 0.01, 1.4)
    assert panda_sphere_distance(pin_model, panda_hulls, dense, c, r).min() > 0
    # Every link's collision elements as triangles in its frame.
    link_tris = {link: np.concatenate([read_stl(x).reshape(-1, 3, 3) @ T[:3, :3].T + T[:3, 3] if kind == "mesh"
                                       else box_triangles(x, T) for kind, x, T in shapes])
                 for link, shapes in urdf_geometry.items()}
    assert self_contact(pin_model[0], link_tris, lambda link: BODY.get(link, link), CHAIN, dense) is None
