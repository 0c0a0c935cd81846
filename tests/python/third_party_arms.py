"""Third-party arms for the tests: the unmodified URDFs of pip `example-robot-data` (a test
dependency, installed by tools/setup.sh)."""
from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

import numpy as np

import freeswing as fs


def erd_path(rel: str) -> Path:
    """A file of example-robot-data's robots folder, e.g. 'panda_description/urdf/panda.urdf'."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as e:  # a test dependency: say how to get it
        raise RuntimeError("pip package example-robot-data is missing (tools/setup.sh installs it)") from e
    p = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")) / rel
    if not p.exists():
        raise RuntimeError(f"example-robot-data has no {rel} (looked in {p})")
    return p


# name → (file, base_link, tip_link): the chains the tests use.
CHAINS = {
    "panda": ("panda_description/urdf/panda.urdf", None, None),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None, None),
}
# Mobile manipulators' arms (from the torso: the arm's own chain), loaded one by one (erd_robot).
ARM_CHAINS = {
    "tiago": ("tiago_description/robots/tiago.urdf", "torso_lift_link", "arm_tool_link"),
    "tiago_pro": ("tiago_pro_description/robots/tiago_pro.urdf", "torso_lift_link", "arm_right_tool_link"),
}
# The mesh arms whose collision model is checked against coal (tests/python/collision and
# bench/bench_self_distance_coal.py), each by its own chain.
MESH_ARMS = {
    "tiago_pro": ARM_CHAINS["tiago_pro"],
    "tiago": ARM_CHAINS["tiago"],
    "pr2": ("pr2_description/urdf/pr2.urdf", "torso_lift_link", "r_wrist_roll_link"),
    "baxter": ("baxter_description/urdf/baxter.urdf", "right_arm_mount", "right_gripper"),
    "panda": CHAINS["panda"],
}


@functools.lru_cache(maxsize=None)
def _load(name: str):
    rel, base, tip = {**CHAINS, **ARM_CHAINS}[name]
    return fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)


def erd_robots() -> dict:
    return {name: _load(name) for name in CHAINS}


def erd_robot(name: str):
    """One arm of CHAINS or ARM_CHAINS."""
    return _load(name)


def in_orbit(name: str):
    """(freeswing Robot, Pinocchio model without gravity) of a packaged arm of CHAINS."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(erd_path(CHAINS[name][0])))
    model.gravity.linear[:] = 0
    return erd_robots()[name], model


# The test-sized treatment of an arm of CHAINS: one goal 0.2 m from the end-effector at failure, a
# coarse sweep, few samples, a coarse map box around the task, fewer IK seeds and a 5 ms step.
GOAL_OFFSET = np.array([0.0, 0.2, 0.0])  # m, from the end-effector at failure
TEST_SIZED = ("lock_angle: {{step_deg: 10, samples: 20000, seeds: 1{lock}}}\n"
              "ik: {{multistart_seeds: 100}}\n"
              "adjustment: {{dt: 0.005}}\n"
              "map: {{samples: 20000, cell: 0.05, box: [{box}]}}\n")


def sized_scenario(arm: str, joint: str, q_deg, lock: str = "", sized: bool = True):
    """(scenario text, robot, goal) of `arm` (CHAINS) failing at `joint` from `q_deg`; `lock`:
    more lock_angle fields (", range_deg: [...]"); sized=False: the scenario's defaults."""
    rel, base, tip = CHAINS[arm]
    robot = erd_robots()[arm]
    p0 = robot.fk(np.radians(q_deg))[:3, 3]
    goal = p0 + GOAL_OFFSET
    links = "".join(f", {k}: {v}" for k, v in (("base_link", base), ("tip_link", tip)) if v)
    text = (f"robot: {{file: '{erd_path(rel)}'{links}}}\n"
            f"failed_joint: {joint}\n"
            f"q_at_failure_deg: {list(q_deg)}\n"
            f"planning: {{tasks: [{{name: reach, goal: [{', '.join(f'{x:.6f}' for x in goal)}]}}]}}\n")
    if sized:
        lo, hi = np.minimum(p0, goal) - 0.06, np.maximum(p0, goal) + 0.06
        text += TEST_SIZED.format(box=", ".join(f"{x:.4f}" for x in np.r_[lo, hi]), lock=lock)
    return text, robot, goal


def synthetic_7dof_urdf(limits_deg, truncate=None, name="srs7") -> str:
    """A 7-joint spherical-shoulder/elbow/spherical-wrist arm (the KUKA iiwa's layout: 0.36 m
    shoulder, 0.42 m upper arm, 0.40 m forearm, 0.126 m flange) with revolute limits ±limits_deg.
    truncate: write the limits in radians with this many decimals, rounded towards zero (as many
    vendor URDFs do), so they lie a hair inside the whole-degree values."""
    import math

    def rad(d):
        x = math.radians(d)
        if truncate is not None:
            x = math.floor(x * 10 ** truncate) / 10 ** truncate
        return repr(x)

    z = [0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081, 0.045]
    axes = ["0 0 1", "0 1 0", "0 0 1", "0 -1 0", "0 0 1", "0 1 0", "0 0 1"]
    links = "".join(
        f"<link name='l{i}'><inertial><origin xyz='0 0 0.05'/><mass value='{4 - 0.4 * i:.2f}'/>"
        "<inertia ixx='0.02' iyy='0.02' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
        for i in range(8))
    joints = "".join(
        f"<joint name='j{i + 1}' type='revolute'><parent link='l{i}'/><child link='l{i + 1}'/>"
        f"<origin xyz='0 0 {z[i]}'/><axis xyz='{axes[i]}'/>"
        f"<limit lower='-{rad(limits_deg[i])}' upper='{rad(limits_deg[i])}' effort='100' velocity='1.5'/>"
        "</joint>" for i in range(7))
    tool = ("<link name='flange'/><joint name='flange_joint' type='fixed'><parent link='l7'/>"
            f"<child link='flange'/><origin xyz='0 0 {z[7]}'/></joint>")
    return f"<robot name='{name}'>{links}{joints}{tool}</robot>"


def weak_urdf(tmp_path, rel, labels, efforts):
    """The URDF with the chain joints' effort limits replaced (everything else unchanged)."""
    tree = ET.parse(erd_path(rel))
    joints = {j.get("name"): j for j in tree.getroot().findall("joint")}  # not <transmission>s
    for label, e in zip(labels, efforts):
        joints[label].find("limit").set("effort", repr(e))
    p = tmp_path / "weak.urdf"
    tree.write(p)
    return p


def rnea_torques(model, robot, Q, t, moving):
    """Joint torques of the chain (whole tree, other joints locked at zero, no gravity) along the
    configurations Q at times t; velocities and accelerations by finite differences, zero for the
    joints not in `moving` (braked)."""
    import numpy as np
    import pinocchio as pin

    data = model.createData()
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]
    V = np.gradient(Q, t, axis=0)
    A = np.gradient(V, t, axis=0)
    still = [i for i in range(robot.n) if i not in moving]
    V[:, still] = A[:, still] = 0
    tau = np.empty_like(Q)
    for m in range(len(t)):
        qp, v, a = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
        qp[qidx], v[vidx], a[vidx] = Q[m], V[m], A[m]
        tau[m] = pin.rnea(model, data, qp, v, a)[vidx]
    return tau, V


class CoalContacts:
    """An independent contact check of a chain's configurations: Pinocchio's model and collision
    geometry of the whole URDF (the exact meshes, through coal), the robot's other joints at zero.
    contacts(q) gives the pairs of URDF links in contact that the freeswing world `world` checks:
    links of different bodies (a joint between them), the pair not in its allowed matrix."""

    def __init__(self, rel, robot, world):
        import os

        import pinocchio as pin

        robots_dir = str(erd_path(rel)).split("/robots/")[0]  # package://example-robot-data/robots/...
        pkg = os.path.dirname(robots_dir)
        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(erd_path(rel)))
        self.geom = pin.buildGeomFromUrdf(self.model, str(erd_path(rel)), pin.COLLISION, [pkg, os.path.dirname(pkg)])
        self.geom.addAllCollisionPairs()
        self.data, self.gdata = self.model.createData(), pin.GeometryData(self.geom)
        self.link = [self.model.frames[g.parentFrame].name for g in self.geom.geometryObjects]
        self.qidx = [self.model.joints[self.model.getJointId(lb)].idx_q for lb in robot.joint_labels]
        self.allowed = {frozenset((a, b)) for a, b, _ in world.allowed_pairs}
        self.body = {}
        for b, bd in enumerate(world.bodies):
            for s in bd["shapes"]:
                self.body[s.get("link", bd["name"])] = b

    def contacts(self, q):
        pin = self.pin
        qp = pin.neutral(self.model)
        qp[self.qidx] = q
        pin.computeCollisions(self.model, self.data, self.geom, self.gdata, qp, False)
        pairs = set()
        for k, cp in enumerate(self.geom.collisionPairs):
            if not self.gdata.collisionResults[k].isCollision():
                continue
            a, b = self.link[cp.first], self.link[cp.second]
            if a == b or a not in self.body or b not in self.body or self.body[a] == self.body[b]:
                continue  # one rigid body (no joint between them)
            if frozenset((a, b)) not in self.allowed:
                pairs.add((a, b))
        return pairs


class CoalDistances:
    """An independent distance of a chain's self pairs: coal (through Pinocchio's geometry of the
    whole URDF, other joints at zero) on the geometry freeswing's world `world` measures, pair by
    pair: a link mesh freeswing checks as its convex hull (world.bodies' `convex`) is coal's hull
    of it (`buildConvexHull`), except against a mesh that is not convex, where both are the
    triangles; every other mesh is coal's triangle mesh (its BVH); primitives are coal's.
    pairs(q) gives, per world.self_pairs entry, the smallest coal distance (m, clamped at 0) over
    its geometry pairs; collides(q) whether coal finds any of them in contact."""

    def __init__(self, rel, robot, world):
        import os

        import coal
        import numpy as np
        import pinocchio as pin

        robots_dir = str(erd_path(rel)).split("/robots/")[0]
        pkg = os.path.dirname(robots_dir)
        self.pin, self.coal, self.np = pin, coal, np
        self.model = pin.buildModelFromUrdf(str(erd_path(rel)))
        self.geom = pin.buildGeomFromUrdf(self.model, str(erd_path(rel)), pin.COLLISION, [pkg, os.path.dirname(pkg)])
        self.data, self.gdata = self.model.createData(), pin.GeometryData(self.geom)
        self.joints = [self.model.joints[self.model.getJointId(lb)] for lb in robot.joint_labels]
        body, convex = {}, {}
        for b, bd in enumerate(world.bodies):
            for s in bd["shapes"]:
                link = s.get("link", bd["name"])
                body[link] = b
                if s["kind"] == "mesh":
                    convex[(link, os.path.basename(s["file"]))] = s["convex"]
        names = [bd["name"] for bd in world.bodies]
        index = {frozenset((names.index(a), names.index(b))): p for p, (a, b) in enumerate(world.self_pairs)}
        allowed = {frozenset((a, b)) for a, b, _ in world.allowed_pairs}
        # Per geometry: (its triangles or primitive, its hull or None, whether it is a mesh that is not convex).
        self.shapes = []
        for g in self.geom.geometryObjects:
            link = self.model.frames[g.parentFrame].name
            mesh = isinstance(g.geometry, coal.BVHModelBase)
            hull = None
            if mesh and convex[(link, os.path.basename(g.meshPath))]:
                g.geometry.buildConvexHull(True, "Qt")
                hull = g.geometry.convex
            self.shapes.append((link, g.geometry, hull, mesh and hull is None))
        self.pairs_of = []  # (geometry i, geometry j, self pair index)
        for i in range(len(self.shapes)):
            for j in range(i + 1, len(self.shapes)):
                li, lj = self.shapes[i][0], self.shapes[j][0]
                bi, bj = body.get(li), body.get(lj)
                if bi is None or bj is None or bi == bj or frozenset((li, lj)) in allowed:
                    continue
                p = index.get(frozenset((bi, bj)))
                if p is not None:
                    self.pairs_of.append((i, j, p))
        self.n_pairs = len(world.self_pairs)

    def _place(self, q):
        pin, np = self.pin, self.np
        qp = pin.neutral(self.model)
        for j, x in zip(self.joints, q):
            if j.nq == 2:  # continuous: (cos, sin)
                qp[j.idx_q], qp[j.idx_q + 1] = np.cos(x), np.sin(x)
            else:
                qp[j.idx_q] = x
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, qp)

    def _geometry(self, i, j):
        _, gi, hi, _ = self.shapes[i]
        _, gj, hj, _ = self.shapes[j]
        tri_i, tri_j = self.shapes[i][3], self.shapes[j][3]  # meshes that are not convex
        return (hi if hi is not None and not tri_j else gi), (hj if hj is not None and not tri_i else gj)

    def _tf(self, k):
        M = self.gdata.oMg[k]
        return self.coal.Transform3s(M.rotation, M.translation)

    def pairs(self, q):
        coal, np = self.coal, self.np
        self._place(q)
        out = np.full(self.n_pairs, np.inf)
        for i, j, p in self.pairs_of:
            gi, gj = self._geometry(i, j)
            res = coal.DistanceResult()
            d = coal.distance(gi, self._tf(i), gj, self._tf(j), coal.DistanceRequest(), res)
            out[p] = min(out[p], max(d, 0.0))
        return out

    def collides(self, q):
        coal = self.coal
        self._place(q)
        for i, j, _ in self.pairs_of:
            gi, gj = self._geometry(i, j)
            res = coal.CollisionResult()
            if coal.collide(gi, self._tf(i), gj, self._tf(j), coal.CollisionRequest(), res):
                return True
        return False
