"""FCL collision checking against independent numpy geometry: segment-to-box and
segment-to-segment distances, contacts that name their pair, certified motion checks."""
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import freeswing as fs
from freeswing.collision import collision_world, robot_shapes
from numpy_geometry import R_BOOM, seg_box, seg_seg


@pytest.fixture(scope="module")
def capsules(tmp_path_factory):
    """ssrms_bupt with a 0.2 m capsule on every link (the packaged file has them on the booms
    and the end link only)."""
    import re

    text = fs.data_path("robots", "ssrms_bupt.yaml").read_text()
    text = text.replace(", collision: {radius: 0.2}", "")
    text = re.sub(r"(inertia: \[[^\]]*\])\}", r"\1, collision: {radius: 0.2}}", text)
    p = tmp_path_factory.mktemp("robots") / "bupt_capsules.yaml"
    p.write_text(text)
    return fs.Robot.from_file(str(p))


def capsule_segments(robot, q):
    """(n, 2, 3): each link's capsule axis, between consecutive joint frame origins (numpy, from
    the robot's joint frames, not from the collision code)."""
    F = robot.joint_frames(q)  # (n + 1, 4, 4)
    o = F[:, :3, 3]
    return np.stack([o[:-1], o[1:]], axis=1)


def seg_box_distance(a, b, lo, hi, R=np.eye(3), c=None):
    """Distance from segment a–b to the box [lo, hi] (in the box frame R, c): the point-to-box
    distance is convex along the segment; minimize it on a fine grid and refine."""
    if c is not None:
        a, b = R.T @ (a - c), R.T @ (b - c)

    def d(t):
        p = a + np.clip(t, 0, 1) * (b - a)
        return np.linalg.norm(p - np.clip(p, lo, hi))

    ts = np.linspace(0, 1, 2001)
    P = a + ts[:, None] * (b - a)
    D = np.linalg.norm(P - np.clip(P, lo, hi), axis=1)
    k = int(np.argmin(D))
    r = minimize_scalar(d, bounds=(ts[max(k - 1, 0)], ts[min(k + 1, 2000)]), method="bounded",
                        options={"xatol": 1e-12})
    return min(D[k], r.fun)


def seg_seg_distance(p1, q1, p2, q2):
    """Closest distance between segments p1–q1 and p2–q2 (numpy_geometry.seg_seg on one pair)."""
    return float(seg_seg(*(np.asarray(x, float)[None] for x in (p1, q1, p2, q2)))[0])


def test_dh_links_are_capsules_between_frame_origins(bupt, capsules):
    # The packaged arm: the booms and the end link.
    assert [i for i, b in enumerate(robot_shapes(bupt)) if b["shapes"]] == [3, 4, 7]
    bupt = capsules
    q = np.radians([10, 80, 30, 100, -70, -80, -170])
    shapes = robot_shapes(bupt)
    assert [b["name"] for b in shapes] == [f"L{i}" for i in range(8)]
    assert shapes[0]["shapes"] == []
    segs = capsule_segments(bupt, q)
    F = bupt.joint_frames(q)
    for i in range(1, 8):
        (s,) = shapes[i]["shapes"]
        assert s["kind"] == "capsule" and s["radius"] == R_BOOM
        # The body frame is joint frame i-1 turned by q_i about its z.
        c, si = np.cos(q[i - 1]), np.sin(q[i - 1])
        M = F[i - 1] @ np.array([[c, -si, 0, 0], [si, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        T = M @ s["pose"]
        half = 0.5 * s["length"] * T[:3, 2]
        ends = sorted([tuple(np.round(T[:3, 3] - half, 9)), tuple(np.round(T[:3, 3] + half, 9))])
        assert np.allclose(ends, sorted(map(tuple, np.round(segs[i - 1], 9))), atol=1e-9)


def test_distance_to_boxes_matches_numpy(capsules):
    bupt = capsules
    rng = np.random.default_rng(3)
    obstacles, boxes = [], []
    for k in range(4):
        c = rng.uniform(-6, 6, 3)
        size = rng.uniform(0.5, 3, 3)
        rpy = rng.uniform(-180, 180, 3)
        obstacles.append({"name": f"b{k}", "box": {"center": c.tolist(), "size": size.tolist(),
                                                  "rpy_deg": rpy.tolist()}})
        from scipy.spatial.transform import Rotation
        boxes.append((Rotation.from_euler("xyz", rpy, degrees=True).as_matrix(), c, size))
    w = collision_world(bupt, obstacles, self_collision=False)
    Q = rng.uniform(-np.pi, np.pi, (100, 7))
    d_fcl = w.distance(Q)
    hits = w.collides(Q)
    checked = 0
    for q, d, hit in zip(Q, d_fcl, hits):
        ref = min(seg_box_distance(a, b, -s / 2, s / 2, R, c) for a, b in capsule_segments(bupt, q)
                  for R, c, s in boxes) - R_BOOM
        assert hit == (ref <= 0), (ref, d)
        if ref > 1e-6:
            assert d == pytest.approx(ref, abs=1e-6)
            checked += 1
        else:
            assert d == 0
    assert checked > 20 and hits.sum() > 3  # both cases exercised


def test_distance_to_capsules_matches_segment_to_segment(capsules):
    bupt = capsules
    rng = np.random.default_rng(4)
    struts = [(rng.uniform(-8, 8, 3), rng.uniform(-8, 8, 3), rng.uniform(0.1, 0.5)) for _ in range(5)]
    obstacles = [{"name": f"s{k}", "capsule": {"from": a.tolist(), "to": b.tolist(), "radius": r}}
                 for k, (a, b, r) in enumerate(struts)]
    w = collision_world(bupt, obstacles, self_collision=False)
    Q = rng.uniform(-np.pi, np.pi, (100, 7))
    for q, d in zip(Q, w.distance(Q)):
        ref = min(seg_seg_distance(p, e, a, b) - R_BOOM - r for p, e in capsule_segments(bupt, q)
                  for a, b, r in struts)
        assert d == pytest.approx(max(ref, 0.0), abs=1e-6)


def test_self_collision_pairs_and_contact(capsules):
    bupt = capsules
    w = collision_world(bupt)
    pairs = w.self_pairs
    assert ("L1", "L2") not in pairs and ("L1", "L3") in pairs and len(pairs) == 15
    # The packaged arm checks the end link against both booms (L5, L6 carry no shape but are
    # not zero-length, so L4 and L7 are not adjacent).
    assert collision_world(fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))).self_pairs == [
        ("L3", "L7"), ("L4", "L7")]
    rng = np.random.default_rng(5)
    Q = rng.uniform(-np.pi, np.pi, (400, 7))
    hits = w.collides(Q)
    assert 0 < hits.sum() < len(Q)
    names = [f"L{i}" for i in range(8)]
    for q in Q[hits][:20]:
        c = w.contact(q)
        a, b = c.link, c.other_link
        assert c.obstacle is None and (a, b) in pairs
        segs = capsule_segments(bupt, q)
        i, j = names.index(a) - 1, names.index(b) - 1
        assert seg_seg_distance(*segs[i], *segs[j]) <= 2 * R_BOOM + 1e-9
    # Allowing every pair leaves nothing to check.
    none = collision_world(bupt, allowed_pairs=pairs)
    assert not none.active and not none.collides(Q).any()


@pytest.mark.parametrize("count", [12, 90])  # a linear scan up to 64 obstacles, the AABB tree beyond
def test_collides_and_its_contact_match_numpy_with_many_obstacles(capsules, count):
    """Boxes, spheres and struts around the arm: collides() (bounding spheres and boxes before
    FCL's narrowphase) agrees with the numpy distances on every configuration, and the contact
    it names is a real one; with a clearance, near misses count."""
    from scipy.spatial.transform import Rotation

    bupt = capsules
    rng = np.random.default_rng(11 + count)
    Q = rng.uniform(-np.pi, np.pi, (100, 7))
    S = np.stack([capsule_segments(bupt, q) for q in Q])  # (100, 7, 2, 3)
    A, B = S[:, :, 0].reshape(-1, 3), S[:, :, 1].reshape(-1, 3)
    B = np.where((np.linalg.norm(B - A, axis=1) > 0)[:, None], B, A + [1e-12, 0, 0])  # point links
    obstacles, D = [], []
    for k in range(count):
        c = rng.normal(size=3)
        c = c / np.linalg.norm(c) * rng.uniform(2, 9)
        if k % 3 == 0:
            size, rpy = rng.uniform(0.3, 2, 3), rng.uniform(-180, 180, 3)
            R = Rotation.from_euler("xyz", rpy, degrees=True).as_matrix()
            obstacles.append({"name": f"o{k}", "box": {"center": c.tolist(), "size": size.tolist(), "rpy_deg": rpy.tolist()}})
            D.append(seg_box(A, B, R, c, size / 2, iters=60))
        elif k % 3 == 1:
            r = rng.uniform(0.2, 1.0)
            obstacles.append({"name": f"o{k}", "sphere": {"center": c.tolist(), "radius": r}})
            t = np.clip(np.einsum("ni,ni->n", c - A, B - A) / np.einsum("ni,ni->n", B - A, B - A), 0, 1)
            D.append(np.linalg.norm(A + t[:, None] * (B - A) - c, axis=1) - r)
        else:
            e, r = c + rng.normal(size=3), rng.uniform(0.1, 0.3)
            obstacles.append({"name": f"o{k}", "capsule": {"from": c.tolist(), "to": e.tolist(), "radius": r}})
            D.append(seg_seg(A, B, np.broadcast_to(c, A.shape), np.broadcast_to(e, A.shape)) - r)
    D = np.stack(D, axis=1).reshape(len(Q), 7, count) - R_BOOM  # (configs, links, obstacles)
    for clearance in (0.0, 0.3):
        w = collision_world(bupt, obstacles, self_collision=False, clearance=clearance)
        hits = w.collides(Q)
        for q, hit, Dq in zip(Q, hits, D):
            assert hit == (Dq.min() < clearance - 1e-9 or Dq.min() <= 0), (Dq.min(), clearance)
            if hit:
                c = w.contact(q)
                i, j = int(c.link[1:]) - 1, int(c.obstacle[1:])
                assert Dq[i, j] <= clearance + 1e-6
        assert 3 <= hits.sum() <= 97  # both answers exercised


def test_clearance_counts_near_misses(bupt):
    q = np.radians([10, 80, 30, 100, -70, -80, -170])
    ob = [{"name": "b", "box": {"center": [0, 0, 0], "size": [1, 1, 1]}}]
    far = collision_world(bupt, [{"name": "b", "box": {"center": [30, 0, 0], "size": [1, 1, 1]}}], self_collision=False)
    d = far.distance(q)
    assert not far.collides(q)
    near = collision_world(bupt, [{"name": "b", "box": {"center": [30, 0, 0], "size": [1, 1, 1]}}],
                           self_collision=False, clearance=d + 0.01)
    assert near.collides(q) and near.contact(q).obstacle == "b"
    assert collision_world(bupt, ob, self_collision=False).obstacles[0]["kind"] == "box"


def test_motion_check_finds_a_contact_between_samples(capsules):
    bupt = capsules
    """Two configurations on either side of a thin plate: both free, the motion between them
    passes through it; samples alone would miss it, the certified check does not."""
    q0 = np.radians([0, 90, 30, 60, 0, 0, 0])  # the tip 8 m from J1's axis
    w0 = collision_world(bupt)  # self-collision only
    # A small cube halfway along the tip's arc when J1 turns by 40 deg.
    q1 = q0.copy()
    q1[0] = np.radians(40)
    mid = bupt.joint_frames(0.5 * (q0 + q1))[-1][:3, 3]
    wall = {"name": "wall", "box": {"center": mid.tolist(), "size": [0.05, 0.05, 0.05]}}
    w = collision_world(bupt, [wall], self_collision=False)
    assert not w.collides(q0) and not w.collides(q1)
    r = w.check_motion([0.0, 1.0], np.array([q0, q1]))
    assert not r.ok and 0 < r.time < 1 and r.contact.obstacle == "wall"
    # Nothing in the way: certified free, with the smallest distance reported.
    r = w0.check_motion([0.0, 1.0], np.array([q0, q1]))
    assert r.ok and r.checked >= 2
    # Sampled at the two ends only, the cube is missed: the certified check refined the segment.
    assert w.check_motion([0.0, 1.0], np.array([q0, q1])).checked > 2


def test_bad_obstacles_name_the_field(bupt):
    with pytest.raises(fs.InputError, match=r"obstacles\[0\]\.box\.size"):
        collision_world(bupt, [{"name": "b", "box": {"center": [0, 0, 0], "size": [1, -1, 1]}}])
    with pytest.raises(fs.InputError, match=r"obstacles\[1\].*exactly one shape"):
        collision_world(bupt, [{"name": "a", "sphere": {"center": [0, 0, 0], "radius": 1}},
                               {"name": "b"}])
    with pytest.raises(fs.InputError, match=r"mesh file .*nothing.stl"):
        collision_world(bupt, [{"name": "m", "mesh": {"file": "/nothing.stl"}}])
    with pytest.raises(fs.InputError, match="unknown link 'L9'"):
        collision_world(bupt, allowed_pairs=[("L1", "L9")])
