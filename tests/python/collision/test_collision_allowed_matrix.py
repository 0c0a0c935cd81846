"""Real arms' collision model (docs/collision.md): meshes read only when a check needs
them, the allowed-collision matrix as MoveIt keeps it (an SRDF's <disable_collisions>, or one
sampled as its setup assistant does, cached), and the robot's fixed parts (links above the base,
other branches) checked against the chain. Checked against example-robot-data's own SRDFs
(parsed here with ElementTree) and against Pinocchio + coal on the exact meshes."""
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import freeswing as fs
from freeswing.collision import collision_world
from third_party_arms import CoalContacts, erd_path

PANDA = "panda_description/urdf/panda.urdf"
BAXTER = ("baxter_description/urdf/baxter.urdf", "right_arm_mount", "right_gripper")
PR2 = ("pr2_description/urdf/pr2.urdf", "torso_lift_link", "r_wrist_roll_link")
TIAGO = ("tiago_description/robots/tiago_no_hand.urdf", "torso_lift_link", "arm_7_link")


def load(chain):
    rel, base, tip = chain
    return fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)


# --- meshes only when needed ------------------------------------------------------------------

def test_urdf_without_its_meshes_needs_none_when_nothing_is_checked(tmp_path):
    urdf = tmp_path / "panda.urdf"
    shutil.copy(erd_path(PANDA), urdf)  # the URDF alone: its package:// meshes are not there
    robot = fs.Robot.from_file(str(urdf))
    w = collision_world(robot, self_collision=False)
    assert not w.active and w.self_pairs == []
    with pytest.raises(fs.InputError) as e:
        collision_world(robot)  # self-collision on: the meshes are needed
    m = str(e.value)
    assert "package://" in m and "not found" in m and "copy the package's mesh folder" in m
    assert "collision: {self: false}" in m


@pytest.mark.parametrize("kind", ["relative", "absolute"])
def test_missing_mesh_says_how_to_go_on(tmp_path, kind):
    import re

    bad = "meshes/none.stl" if kind == "relative" else str(tmp_path / "gone" / "none.stl")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(re.sub(r'filename="package://[^"]*"', f'filename="{bad}"', erd_path(PANDA).read_text()))
    robot = fs.Robot.from_file(str(urdf))
    with pytest.raises(fs.InputError) as e:
        collision_world(robot)
    m = str(e.value)
    assert str(urdf) in m and bad in m and "not found" in m
    assert ("relative to the URDF's folder" in m) if kind == "relative" else ("an absolute path" in m)


# --- the SRDF -----------------------------------------------------------------------------------

def srdf_pairs(path):
    root = ET.parse(path).getroot()
    return {frozenset((d.get("link1"), d.get("link2"))): d.get("reason") for d in root.iter("disable_collisions")}


def test_srdf_disabled_pairs_are_the_allowed_ones():
    robot = load(BAXTER)
    srdf = erd_path("baxter_description/srdf/baxter_manipulation.srdf")
    w = collision_world(robot, srdf=srdf)
    assert w.matrix_source == "srdf"
    want = srdf_pairs(srdf)
    got = {frozenset((a, b)): r for a, b, r in w.allowed_pairs}
    for pair, reason in got.items():
        assert reason == "adjacent" or reason == "srdf: " + want[pair], (pair, reason)
    # Every SRDF pair between two of the world's bodies is allowed (adjacent or from the SRDF).
    links = {lk for lk, _ in robot_links(w)}
    body = dict(robot_links(w))
    for pair in want:
        a, b = tuple(pair)
        if a in links and b in links and body[a] != body[b]:
            assert pair in got, pair
    # Baxter's right arm at zero: right_lower_shoulder against right_lower_elbow (hulls overlap)
    # is allowed by its SRDF, so the zero configuration is free.
    assert not w.collides(np.zeros(robot.n))


def robot_links(w):
    """(URDF link, body index) of every shape of the world (from its bodies' names and aliases)."""
    out = []
    for b, body in enumerate(w.bodies):
        for s in body["shapes"]:
            out.append((s.get("link", body["name"]), b))
    return out


# --- the sampled matrix -------------------------------------------------------------------------

def test_sampled_matrix_is_deterministic_cached_and_reasoned(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    robot = load(PR2)
    w1 = collision_world(robot, matrix_samples=500)
    assert w1.matrix_source == "sampled"
    files = list((tmp_path / "cache" / "freeswing" / "allowed_matrix").glob("*.tsv"))
    assert len(files) == 1 and not list(files[0].parent.glob("*.tmp*"))
    w2 = collision_world(robot, matrix_samples=500)
    assert w2.matrix_source == "cache" and w2.allowed_pairs == w1.allowed_pairs
    files[0].unlink()
    w3 = collision_world(robot, matrix_samples=500)
    assert w3.matrix_source == "sampled" and w3.allowed_pairs == w1.allowed_pairs  # same seed
    reasons = {r for _, _, r in w1.allowed_pairs}
    assert reasons <= {"adjacent", "default", "always", "never"} and "adjacent" in reasons
    # PR2 at q = 0: r_shoulder_pan_link against body r_upper_arm_roll_link (the shapes of its
    # lumped r_upper_arm_link; hulls overlap by ~1 cm) is allowed; the arm at zero is free.
    assert frozenset(("r_shoulder_pan_link", "r_upper_arm_link")) in {frozenset((a, b)) for a, b, r in w1.allowed_pairs}
    assert not w1.collides(np.zeros(robot.n))
    # Without the matrix (adjacent links only), the zero configuration collides, as the issue found.
    w0 = collision_world(robot, matrix_samples=0)
    assert w0.collides(np.zeros(robot.n)) and w0.matrix_source == ""
    # The user's pairs add to it.
    w4 = collision_world(robot, matrix_samples=500, allowed_pairs=[("r_elbow_flex_link", "r_wrist_flex_link")])
    assert len(w4.allowed_pairs) >= len(w1.allowed_pairs)
    assert {(a, b) for a, b, r in w1.allowed_pairs} <= {(a, b) for a, b, r in w4.allowed_pairs}


# --- the robot's fixed parts, against coal ------------------------------------------------------

def misses_against_coal(chain, n, seed):
    pytest.importorskip("pinocchio")
    robot = load(chain)
    w = collision_world(robot)
    coal = CoalContacts(chain[0], robot, w)
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, size=(n, robot.n))
    flagged = w.collides(Q)
    misses, colliding, with_base = [], 0, 0
    for q, f in zip(Q, flagged):
        pairs = coal.contacts(q)
        if pairs:
            colliding += 1
            with_base += any("base" in a or "base" in b or "torso" in a or "torso" in b for a, b in pairs)
            if not f:
                misses.append((np.degrees(q).round(1).tolist(), sorted(pairs)))
    return misses, colliding, with_base


def test_tiago_fixed_parts_are_checked_no_miss_against_coal():
    misses, colliding, with_base = misses_against_coal(TIAGO, 150, 0)
    assert colliding > 0 and with_base > 0  # the test sees the arm strike the base and torso
    assert misses == []


@pytest.mark.slow
def test_tiago_1000_configurations_no_miss_against_coal():
    misses, colliding, with_base = misses_against_coal(TIAGO, 1000, 1)
    assert colliding > 0 and with_base > 0
    assert misses == []


def test_issue_configuration_arm_inside_the_base_collides():
    """q_deg [13.5, -53.9, 31.9, 69.2, -97.4, -10.8, -5.0] puts arm_4_link inside base_link."""
    robot = load(TIAGO)
    w = collision_world(robot)
    q = np.radians([13.5, -53.9, 31.9, 69.2, -97.4, -10.8, -5.0])
    assert w.collides(q)
