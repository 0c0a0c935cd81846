"""The joint-space OMPL planners (ompl-joint:*) against independent geometry: the joint path is
resampled densely (no link point moves more than 1-2 cm between samples, by the chain-length
bound computed here) and every sample is checked with a numpy distance (capsule axes to the box
by golden-section search and to each other by the clamped segment-to-segment closed form on
ssrms_bupt; a sphere against the Panda's link hulls from scipy's qhull, posed by Pinocchio); the
path ends at an IK solution whose forward kinematics is the goal pose; the straight joint-space
line to that solution strikes the obstacle (numpy again), so the planner really went around."""
import numpy as np
import pytest

import freeswing as fs
from freeswing.collision import collision_world
from freeswing.voxelmap import VoxelMap
from numpy_geometry import bupt_distance, chain_length, point_to_triangles, resample

Q_PAPER = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
TRUSS = {"name": "truss", "box": {"center": [5.68, 1.25, -1.70], "size": [0.6, 0.6, 6.0]}}
PLANNERS = ["ompl-joint:RRTConnect", "ompl-joint:RRTstar"]


def open_map(lo=-20.0, cells=40, cell=1.0):
    """Every cell reachable: the joint-space planners need the map only for their endpoints."""
    return VoxelMap(origin=[lo] * 3, cell=cell, layers={"ikpi": np.ones((cells,) * 3, np.float32)})


@pytest.fixture(scope="module")
def truss_case(bupt):
    """J2 braked at the paper's configuration (76°), the truss of paper_j2_truss beside the arm,
    a goal past it with the attitude at failure."""
    F = bupt.fk(Q_PAPER)
    world = collision_world(bupt, [TRUSS])
    return world, F, np.array([5.75, 0.25, -3.25])


@pytest.mark.parametrize("planner", PLANNERS)
def test_joint_path_is_free_and_reaches_the_goal_ssrms(bupt, truss_case, planner):
    world, F, goal = truss_case
    res = fs.plan(open_map(), F[:3, 3], goal, planner=planner, seed=1, time_limit=0.3,
                  arm=(bupt, "J2", Q_PAPER, F[:3, :3], world))
    assert res.found, res.status
    assert res.last_check_s <= 0.3  # no collision check began after the time limit
    J = res.joint_path
    assert J.shape[1] == 7 and np.allclose(J[0], Q_PAPER, atol=1e-12)
    assert np.all(J[:, 1] == Q_PAPER[1])  # the braked joint never moves
    assert np.all((J >= bupt.lower - 1e-12) & (J <= bupt.upper + 1e-12))
    # The goal is an IK solution of the locked arm: its forward kinematics is the goal pose.
    G = bupt.fk(J[-1])
    assert np.linalg.norm(G[:3, 3] - goal) < 1e-6 and np.abs(G[:3, :3] - F[:3, :3]).max() < 1e-6
    # Dense resampling (2 cm of link-point motion), every sample free by numpy.
    reach = chain_length(bupt, Q_PAPER)
    dense = resample(J, 0.02, reach)
    d, d_self = bupt_distance(bupt, dense, TRUSS["box"])
    assert len(dense) > 500 and d.min() > 0 and d_self.min() > 0, (d.min(), d_self.min())
    # The straight joint-space line to the same goal configuration strikes the truss (or the arm
    # itself): the planner had something to avoid.
    line = resample(np.array([J[0], J[-1]]), 0.02, reach)
    ld, ld_self = bupt_distance(bupt, line, TRUSS["box"])
    assert min(ld.min(), ld_self.min()) < 0
    # The end-effector's waypoints follow the joint path (FK at its samples).
    wp = res.waypoints
    assert np.allclose(wp[0], F[:3, 3]) and np.allclose(wp[-1], goal, atol=1e-6)


def test_start_that_collides_is_refused(bupt):
    F = bupt.fk(Q_PAPER)
    tip = F[:3, 3]
    ball = {"name": "ball", "sphere": {"center": tip.tolist(), "radius": 0.3}}
    world = collision_world(bupt, [ball])
    res = fs.plan(open_map(), tip, tip + [0.0, -2.0, -2.0], planner="ompl-joint:RRTConnect", time_limit=0.2,
                  arm=(bupt, "J2", Q_PAPER, F[:3, :3], world))
    assert not res.found and res.status == "no path: the start configuration collides"


def test_goal_inside_an_obstacle_has_no_free_solution(bupt, truss_case):
    world, F, _ = truss_case
    inside = np.array([5.68, 1.25, -3.0])  # in the truss
    res = fs.plan(open_map(), F[:3, 3], inside, planner="ompl-joint:RRTConnect", time_limit=0.2,
                  arm=(bupt, "J2", Q_PAPER, F[:3, :3], world))
    assert not res.found
    assert res.status == "no path: no collision-free IK solution of the locked arm at the goal"


# --- a third-party arm: example-robot-data's Panda, its URDF collision meshes -------------------

pin = pytest.importorskip("pinocchio")
spatial = pytest.importorskip("scipy.spatial")
from test_collision_panda import READY, URDF, panda, pin_model, read_stl, urdf_geometry  # noqa: E402,F401

BODY = {"panda_link8": "panda_link7", "panda_hand": "panda_link7", "panda_leftfinger": "panda_link7",
        "panda_rightfinger": "panda_link7"}


def points_to_hull(P, H):
    """(N,) distance from points P (N, 3) to the solid convex hull H (0 inside), vectorized:
    the nearest of its triangles' interiors and edges."""
    inside = np.all(P @ H.equations[:, :3].T + H.equations[:, 3] <= 0, axis=1)
    S = H.points[H.simplices]
    return np.where(inside, 0.0, point_to_triangles(P, S))


@pytest.fixture(scope="module")
def panda_hulls(urdf_geometry):
    """{urdf link: [(ConvexHull in the link's frame)]} of the mesh collision elements, and the
    finger boxes as hulls of their corners."""
    out = {}
    for link, shapes in urdf_geometry.items():
        for kind, x, T in shapes:
            if kind == "mesh":
                V = read_stl(x) @ T[:3, :3].T + T[:3, 3]
            else:
                corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * x
                V = corners @ T[:3, :3].T + T[:3, 3]
            out.setdefault(link, []).append(spatial.ConvexHull(V))
    return out


def panda_sphere_distance(pin_model, hulls, Q, c, r):
    """(N,) numpy distance from a sphere (centre c, radius r) to every Panda collision hull,
    the centre carried into each link's frame by Pinocchio's forward kinematics."""
    m, d = pin_model
    best = np.full(len(Q), np.inf)
    local = {link: np.empty((len(Q), 3)) for link in hulls}
    for k, q in enumerate(Q):
        qp = np.zeros(m.nq)
        qp[:7] = q
        pin.framesForwardKinematics(m, d, qp)
        for link in hulls:
            M = d.oMf[m.getFrameId(link)]
            local[link][k] = M.rotation.T @ (c - M.translation)
    for link, hs in hulls.items():
        for H in hs:
            # Exact distances only where the hull's bounding ball comes within 5 cm of the
            # sphere; elsewhere that ball's distance, a lower bound above 5 cm.
            ctr = H.points[H.vertices].mean(0)
            rad = np.linalg.norm(H.points[H.vertices] - ctr, axis=1).max()
            lower = np.linalg.norm(local[link] - ctr, axis=1) - rad - r
            near = lower < 0.05
            d = np.maximum(lower, 0.05)
            d[near] = points_to_hull(local[link][near], H) - r
            best = np.minimum(best, d)
    return best


def test_joint_path_is_free_and_reaches_the_goal_panda(panda, pin_model, panda_hulls):
    """The Panda, J6 braked at the ready pose, a ball between the hand and a goal 0.4 m along y.
    Self-collision off: the numpy check here covers the ball, not the 21 hull-hull self pairs
    (with them on, the planner's certified motion check costs 0.5-3 ms: bench_motion_check)."""
    F = panda.fk(READY)
    p0 = F[:3, 3]
    goal = p0 + [0, 0.4, 0]
    c, r = np.array([p0[0], p0[1] + 0.2, p0[2]]), 0.06
    world = collision_world(panda, [{"name": "ball", "sphere": {"center": c.tolist(), "radius": r}}],
                            self_collision=False)
    vm = open_map(lo=-1.5, cells=30, cell=0.1)
    res = fs.plan(vm, p0, goal, planner="ompl-joint:RRTConnect", seed=2, time_limit=1.0,
                  arm=(panda, "J6", READY, F[:3, :3], world))
    assert res.found, res.status
    J = res.joint_path
    assert np.allclose(J[0], READY) and np.all(J[:, 5] == READY[5])
    G = panda.fk(J[-1])
    assert np.linalg.norm(G[:3, 3] - goal) < 1e-6 and np.abs(G[:3, :3] - F[:3, :3]).max() < 1e-6
    reach = 1.4  # m: bounds the Panda's chain with its hand (about 1.2 m from J1 to the fingertips)
    dense = resample(J, 0.01, reach)
    d = panda_sphere_distance(pin_model, panda_hulls, dense, c, r)
    assert d.min() > 0, d.min()
    # The straight line to the same goal configuration strikes the ball.
    line = resample(np.array([J[0], J[-1]]), 0.01, reach)
    assert panda_sphere_distance(pin_model, panda_hulls, line, c, r).min() < 0


def test_same_seed_same_path_whatever_ran_before(bupt, truss_case):
    """A seed fixes a run's samples: RRT-Connect (it stops at its first path, well inside the
    limit) returns the same joint path for seed 3 before and after runs with other seeds in the
    same process, and another seed gives another path."""
    world, F, goal = truss_case

    def path(seed):
        res = fs.plan(open_map(), F[:3, 3], goal, planner="ompl-joint:RRTConnect", seed=seed, time_limit=5.0,
                      arm=(bupt, "J2", Q_PAPER, F[:3, :3], world))
        assert res.found, res.status
        return res.joint_path

    first = path(3)
    other = path(11)
    path(5)
    again = path(3)
    assert np.array_equal(first, again)
    assert other.shape != first.shape or not np.array_equal(other, first)
