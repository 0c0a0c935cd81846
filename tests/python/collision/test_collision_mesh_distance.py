"""Real arms' mesh distances (docs/collision.md, "Speed"), against coal on the same geometry
(third_party_arms.CoalDistances: Pinocchio's geometry of the whole URDF, coal's exact distance
pair by pair, hulls where freeswing checks hulls) on random configurations within the limits:
every self pair's distance agrees, every pair coal finds in contact is in contact for freeswing,
and the smallest distance (measured in the order of its pairs' lower bounds, pairs pruned from
the best so far) is the smallest of them. Also: a Collada mesh is read as authored (z up), as
coal and MoveIt read it, checked against the positions written in the file."""
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import freeswing as fs
from freeswing.collision import collision_world
from third_party_arms import MESH_ARMS as ARMS, CoalDistances, erd_path

TOL = 1e-5  # m: GJK's and the traversals' tolerance is far below
FREE = 1e-3  # m: compared where both say the pair is at least this far apart


def agreement(arm, n, seed):
    rel, base, tip = ARMS[arm]
    robot = fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)
    w = collision_world(robot)
    coal = CoalDistances(rel, robot, w)
    Q = np.random.default_rng(seed).uniform(robot.lower, robot.upper, size=(n, robot.n))
    P = w.pair_distances(Q)
    C = np.array([coal.pairs(q) for q in Q])
    # Every pair coal finds in contact is in contact for freeswing, and no other.
    assert np.all(P[C <= 0] <= 0), f"{arm}: {(P[C <= 0] > 0).sum()} coal contacts missed"
    assert not np.any((P <= 0) & (C > FREE)), f"{arm}: a freeswing contact where coal finds the pair free"
    both = (P > FREE) & (C > FREE)
    err = np.abs(P - C)[both]
    assert both.sum() > 0 and err.max() <= TOL, f"{arm}: per-pair distances differ by {err.max():.3g} m"
    # The smallest distance: the smallest pair's, and coal's.
    D = w.distance(Q)
    np.testing.assert_allclose(D, P.min(axis=1), rtol=0, atol=1e-12)
    np.testing.assert_allclose(D, np.maximum(C.min(axis=1), 0), rtol=0, atol=TOL)
    colliding = C.min(axis=1) <= 0
    assert np.all(w.collides(Q)[colliding])
    return int(colliding.sum()), int(both.sum())


def test_baxter_torso_mesh_distances_match_coal():
    # Baxter's torso is a 9 159-triangle mesh that is not convex, checked against the arm's cylinders.
    colliding, compared = agreement("baxter", 40, 3)
    assert colliding > 0 and compared > 200  # both cases are met


@pytest.mark.slow
@pytest.mark.parametrize("arm", ["tiago", "pr2", "panda", "tiago_pro"])
def test_mesh_arm_distances_match_coal(arm):
    colliding, compared = agreement(arm, 12 if arm == "tiago_pro" else 60, 5)
    assert compared > 50


def collada_positions(path):
    """The vertex positions written in a Collada file whose scene nodes are identity matrices."""
    root = ET.parse(path).getroot()
    ns = {"c": root.tag.split("}")[0][1:]}
    for m in root.iter(f"{{{ns['c']}}}matrix"):
        assert np.allclose(np.array(m.text.split(), float), np.eye(4).ravel())  # as authored
    arrays = [a for a in root.iter(f"{{{ns['c']}}}float_array") if re.search("position", a.get("id", ""), re.I)]
    return np.concatenate([np.array(a.text.split(), float).reshape(-1, 3) for a in arrays])


def test_collada_z_up_mesh_is_read_as_authored():
    # Baxter's torso and pedestal are Z_UP Collada files; assimp would turn them to its Y_UP
    # convention (the torso lying on its side, the pedestal beside it).
    rel, base, tip = ARMS["baxter"]
    robot = fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)
    shapes = {s["link"]: s for s in collision_world(robot).bodies[0]["shapes"]}
    for link, rel_mesh in [("torso", "torso/base_link_collision.DAE"), ("pedestal", "base/pedestal_link_collision.DAE")]:
        path = erd_path("baxter_description/meshes/" + rel_mesh)
        assert "<up_axis>Z_UP</up_axis>" in path.read_text()
        V, F = shapes[link]["vertices"], collada_positions(path)
        np.testing.assert_allclose(V.min(axis=0), F.min(axis=0), atol=1e-9)
        np.testing.assert_allclose(V.max(axis=0), F.max(axis=0), atol=1e-9)
    assert shapes["pedestal"]["bounds"][5] < shapes["torso"]["bounds"][2] + 1e-3  # the pedestal is below
