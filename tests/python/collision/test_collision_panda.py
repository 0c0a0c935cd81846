"""A third-party arm with real collision geometry: example-robot-data's Panda from its unmodified
URDF (<collision> meshes per link, boxes on the fingers). Checked independently: the shapes and
self pairs against the URDF read here; distances against numpy (the STL files read here, posed
by Pinocchio's forward kinematics, each link mesh as the convex hull of its vertices from
scipy's qhull: freeswing checks a link mesh convex to 1 % as its hull); self contacts against a
linear-programming test of the two hulls' intersection; and an obstacle case treated end to end."""
import copy
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.collision import collision_world
from freeswing.data import data_dir
from third_party_arms import erd_path, erd_robots

pin = pytest.importorskip("pinocchio")
spatial = pytest.importorskip("scipy.spatial")
optimize = pytest.importorskip("scipy.optimize")

URDF = erd_path("panda_description/urdf/panda.urdf")
CHAIN = [f"panda_link{i}" for i in range(8)]
READY = np.array([0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4])
# The hand and fingers hang off panda_link7 through fixed joints (and closed fingers).
BODY = {"panda_link8": "panda_link7", "panda_hand": "panda_link7", "panda_leftfinger": "panda_link7",
        "panda_rightfinger": "panda_link7"}


@pytest.fixture(scope="module")
def panda():
    return erd_robots()["panda"]


def read_stl(path):
    data = Path(path).read_bytes()
    if data[:5] == b"solid" and b"facet" in data[:400]:
        v = [list(map(float, ln.split()[1:4])) for ln in data.decode().splitlines() if ln.strip().startswith("vertex")]
        return np.array(v)
    n = int(np.frombuffer(data[80:84], "<u4")[0])
    rec = np.frombuffer(data[84:84 + 50 * n], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    return rec["v"].reshape(-1, 3).astype(float)


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@pytest.fixture(scope="module")
def urdf_geometry():
    """{link: [("mesh", file, T) | ("box", half sizes, T)]} from the URDF's <collision> elements."""
    share = URDF.parents[2]  # .../share/example-robot-data/robots/panda_description/urdf
    out = {}
    for link in ET.parse(URDF).getroot().iter("link"):
        for c in link.iter("collision"):
            T = np.eye(4)
            o = c.find("origin")
            if o is not None:
                T[:3, :3] = rpy_matrix(*map(float, o.get("rpy", "0 0 0").split()))
                T[:3, 3] = list(map(float, o.get("xyz", "0 0 0").split()))
            g = c.find("geometry")[0]
            if g.tag == "mesh":
                rel = g.get("filename").split("package://example-robot-data/", 1)[1]
                out.setdefault(link.get("name"), []).append(("mesh", share.parent / rel, T))
            elif g.tag == "box":
                out.setdefault(link.get("name"), []).append(("box", np.array(list(map(float, g.get("size").split()))) / 2, T))
            else:
                raise AssertionError(g.tag)
    return out


@pytest.fixture(scope="module")
def pin_model():
    m = pin.buildModelFromUrdf(str(URDF))
    return m, m.createData()


def world_shapes(urdf_geometry, pin_model, q):
    """Every collision shape in the base frame at q (fingers closed): ("hull", ConvexHull) or
    ("box", half, T), by chain body."""
    m, d = pin_model
    qp = np.zeros(m.nq)
    qp[:7] = q
    pin.framesForwardKinematics(m, d, qp)
    out = {}
    for link, shapes in urdf_geometry.items():
        M = d.oMf[m.getFrameId(link)].homogeneous
        for kind, x, T in shapes:
            W = M @ T
            if kind == "mesh":
                V = read_stl(x) @ W[:3, :3].T + W[:3, 3]
                out.setdefault(BODY.get(link, link), []).append(("hull", spatial.ConvexHull(V)))
            else:
                out.setdefault(BODY.get(link, link), []).append(("box", x, W))
    return out


def point_triangles(p, A, B, C):
    """Distance from p to each triangle (A, B, C: (m, 3))."""
    n = np.cross(B - A, C - A)
    n /= np.linalg.norm(n, axis=1)[:, None]
    h = np.einsum("ij,ij->i", p - A, n)
    P = p - h[:, None] * n
    inside = np.ones(len(A), bool)
    for U, V in ((A, B), (B, C), (C, A)):
        inside &= np.einsum("ij,ij->i", np.cross(V - U, P - U), n) >= -1e-15
    d = np.where(inside, np.abs(h), np.inf)
    for U, V in ((A, B), (B, C), (C, A)):
        e = V - U
        t = np.clip(np.einsum("ij,ij->i", p - U, e) / np.einsum("ij,ij->i", e, e), 0, 1)
        d = np.minimum(d, np.linalg.norm(U + t[:, None] * e - p, axis=1))
    return d


def point_shape(p, shape):
    if shape[0] == "hull":
        H = shape[1]
        if np.all(H.equations[:, :3] @ p + H.equations[:, 3] <= 0):
            return 0.0  # inside the solid hull
        S = H.points[H.simplices]
        return float(point_triangles(p, S[:, 0], S[:, 1], S[:, 2]).min())
    _, half, W = shape
    loc = W[:3, :3].T @ (p - W[:3, 3])
    return float(np.linalg.norm(np.maximum(np.abs(loc) - half, 0)))


def hulls_intersect(P, Q):
    """Linear programming: is there x = Σλ_i P_i = Σμ_j Q_j with λ, μ in the simplices?"""
    nP, nQ = len(P), len(Q)
    A = np.zeros((5, nP + nQ))
    A[:3, :nP], A[:3, nP:] = P.T, -Q.T
    A[3, :nP] = 1
    A[4, nP:] = 1
    r = optimize.linprog(np.zeros(nP + nQ), A_eq=A, b_eq=[0, 0, 0, 1, 1], bounds=(0, None), method="highs")
    return r.status == 0


def test_shapes_and_self_pairs_come_from_the_urdf(panda, urdf_geometry):
    w = collision_world(panda, matrix_samples=0)  # adjacent links only: no sampled matrix
    names = [b["name"] for b in w.bodies]
    assert names == CHAIN
    for b in w.bodies[:7]:
        (shape,) = b["shapes"]
        (src,) = urdf_geometry[b["name"]]
        assert shape["kind"] == "mesh" and Path(shape["file"]).resolve() == Path(src[1]).resolve()
        assert shape["convex"]  # the Panda's collision meshes are hulls (to 1 mm)
    # link7 carries its own mesh and, lumped through fixed joints, the hand's mesh and the
    # fingers' boxes (the URDF's panda_hand, panda_leftfinger, panda_rightfinger).
    kinds = sorted(s["kind"] for s in w.bodies[7]["shapes"])
    expect = sorted(k for link in ("panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger")
                    for k, *_ in urdf_geometry[link])
    assert kinds == expect and kinds.count("box") == 8
    # Self pairs (MoveIt's rule): two bodies are checked when some link of one and some link of
    # the other are not joined by a joint of the URDF, a link without geometry (panda_link8)
    # joining its neighbours.
    joints = {(j.find("parent").get("link"), j.find("child").get("link"))
              for j in ET.parse(URDF).getroot().iter("joint")}
    nb = {}
    for a, b in joints:
        nb.setdefault(a, set()).add(b), nb.setdefault(b, set()).add(a)
    for g in [lk for lk in nb if lk not in urdf_geometry]:
        for u in nb[g]:
            nb[u] |= nb[g] - {u}
    links = [{s["link"] for s in b["shapes"]} for b in w.bodies]
    want = {frozenset((CHAIN[i], CHAIN[j])) for i in range(8) for j in range(i + 1, 8)
            if any(lb not in nb.get(la, ()) for la in links[i] for lb in links[j])}
    assert {frozenset(p) for p in w.self_pairs} == want and len(want) == 22  # 21 + link6/hand
    # With the sampled matrix (the default) a pair is dropped only for a reason it names.
    d = collision_world(panda)
    allowed = {frozenset((a, b)): r for a, b, r in d.allowed_pairs}
    assert d.matrix_source in ("sampled", "cache") and {frozenset(p) for p in d.self_pairs} <= want
    for p in want - {frozenset(p) for p in d.self_pairs}:
        i, j = sorted(CHAIN.index(x) for x in p)
        for la in links[i]:
            for lb in links[j]:
                assert allowed.get(frozenset((la, lb))) in ("adjacent", "default", "always", "never"), (la, lb)


def test_sphere_distances_match_numpy(panda, urdf_geometry, pin_model):
    rng = np.random.default_rng(7)
    compared = touching = 0
    for _ in range(4):
        q = rng.uniform(panda.lower, panda.upper)
        shapes = world_shapes(urdf_geometry, pin_model, q)
        F = panda.joint_frames(q)
        for _ in range(6):
            # A sphere near a random link
            c = F[rng.integers(1, 8)][:3, 3] + rng.normal(0, 0.12, 3)
            r = 0.03
            d_np = min(point_shape(c, s) for ss in shapes.values() for s in ss) - r
            w = collision_world(panda, [{"name": "ball", "sphere": {"center": c.tolist(), "radius": r}}],
                                self_collision=False)
            if d_np > 1e-4:
                assert w.distance(q) == pytest.approx(d_np, abs=2e-6)
                assert not w.collides(q)
                compared += 1
            elif d_np < -1e-4:
                assert w.collides(q) and w.distance(q) == 0
                touching += 1
    assert compared >= 12 and touching >= 1


def test_self_contacts_are_real_and_adjacent_links_are_not_checked(panda, urdf_geometry, pin_model):
    w = collision_world(panda, matrix_samples=0)  # every non-adjacent pair checked
    assert not w.collides(READY)
    near = w.nearest(READY)
    assert near.pair == "links panda_link5 and panda_link7" and 0 < near.distance < 0.05
    # Adjacent links overlap at their joints (their hulls intersect) and are never reported.
    shapes = world_shapes(urdf_geometry, pin_model, READY)
    hull = {k: v[0][1] for k, v in shapes.items()}
    assert hulls_intersect(hull["panda_link3"].points, hull["panda_link4"].points)
    # Random configurations: every self contact found is a real intersection of the named pair.
    rng = np.random.default_rng(3)
    Q = rng.uniform(panda.lower, panda.upper, size=(300, 7))
    hits = np.flatnonzero(w.collides(Q))
    assert 0 < len(hits) < len(Q)
    checked = 0
    for k in hits[:6]:
        c = w.contact(Q[k])
        a, b = c.link, c.other_link
        assert abs(CHAIN.index(a) - CHAIN.index(b)) > 1
        S = world_shapes(urdf_geometry, pin_model, Q[k])
        pts = lambda s: s[1].points[s[1].vertices] if s[0] == "hull" else (  # noqa: E731
            s[2][:3, 3] + (np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T * s[1]) @ s[2][:3, :3].T)
        assert any(hulls_intersect(pts(sa), pts(sb)) for sa in S[a] for sb in S[b]), c
        # Allowing that pair: it is no longer what is reported.
        w2 = collision_world(panda, allowed_pairs=[(a, b)], matrix_samples=0)
        c2 = w2.contact(Q[k])
        assert c2 is None or {c2.link, c2.other_link} != {a, b}
        checked += 1
    assert checked >= 3


# The default sweep (multiples of 10 deg) locks J6 at the arm's own 90 deg; there the first A*
# path on the fixed-attitude map is one the arm cannot fly (its trajectory brings link 5 against
# the post): the treatment plans again around the end-effector's cell at the contact, and flies
# the new path.
@pytest.mark.parametrize("sweep", ["range_deg: [-1, 209], ", ""], ids=["previous-grid", "default-grid"])
def test_panda_obstacle_case_end_to_end(panda, tmp_path, sweep):
    """The Panda, J6 failed, a post between the hand and a goal 0.4 m along y: the planned path
    goes around it and the trajectory is certified free (and re-checked here, densely), while the
    straight line from the arm to the goal strikes the post."""
    p0 = panda.fk(READY)[:3, 3]
    goal = p0 + [0, 0.4, 0]
    lo, hi = np.minimum(p0, goal) - [0.25, 0.1, 0.1], np.maximum(p0, goal) + [0.25, 0.1, 0.1]
    post = {"name": "post", "box": {"center": [float(p0[0]), 0.2, 0.5], "size": [0.03, 0.03, 0.4]}}
    text = (f"robot: '{URDF}'\nfailed_joint: J6\nq_at_failure_deg: {np.degrees(READY).round(6).tolist()}\n"
            f"planning: {{tasks: [{{name: around_post, goal: {goal.round(6).tolist()}}}]}}\n"
            # The sweep of the previous grid (-1, 9, ... deg): on the grid of multiples of 10 deg the
            # arm's own J6 angle, 90 deg, wins, and there the planned path's trajectory grazes the
            # post (link 5 at t = 0.49 s: a path the map admits that the arm cannot fly, exit 3).
            "lock_angle: {step_deg: 10, " + sweep + "samples: 20000, seeds: 1,\n"
            "             thresholds: {manipulability: 0.0, condition_number: 1000, min_singular_value: 0.0}}\n"
            "adjustment: {dt: 0.005}\n"
            f"map: {{mode: fixed-attitude, samples: 20000, cell: 0.05, box: {np.r_[lo, hi].round(4).tolist()}}}\n"
            f"obstacles: [{json.dumps(post)}]\n")
    path = tmp_path / "panda_post.yaml"
    path.write_text(text)
    res = _core.treat(str(path), str(data_dir()), None)
    s = json.loads(res.summary_json())
    assert s["status"] == "done", s["message"]
    (t,) = s["tasks"]
    assert t["ok"] and t["trajectory"]["collision"]["ok"] and s["map"]["collision_cells"] > 0
    world = fs.collision.scenario_world(path)
    qf = np.radians(s["adjustment"]["final_configuration_deg"])
    Tf = panda.fk(qf)
    wp = np.asarray(t["path"]["waypoints"])
    wp[0] = Tf[:3, 3]
    tr = fs.joint_trajectory(panda, "J6", qf, wp, Tf[:3, :3])
    assert tr.ok and np.linalg.norm(panda.fk(tr.q[-1])[:3, 3] - goal) < 1e-3
    # Dense re-sampling of the trajectory (10 points per segment): nothing collides.
    q = tr.q
    dense = (q[:-1, None, :] + np.linspace(0, 1, 10)[None, :, None] * (q[1:] - q[:-1])[:, None, :]).reshape(-1, 7)
    assert not world.collides(dense).any()
    assert t["path"]["length_m"] > 0.4 + 0.05  # a detour
    line = fs.joint_trajectory(panda, "J6", qf, np.array([Tf[:3, 3], goal]), Tf[:3, :3])
    hit = world.check_motion(list(line.t), line.q)
    assert line.ok and not hit.ok and hit.contact.obstacle == "post"
    if sweep:
        assert t["replanned_around"] == []
        return
    # The default grid: the path first found on the map as built (planned again here) is flown
    # into the post; the cell the treatment planned around is the end-effector's at that contact,
    # and the path it flies keeps out of that cell.
    (entry,) = t["replanned_around"]
    m = re.fullmatch(r"cell \[(\d+), (\d+), (\d+)\] \(end-effector at \[[^]]*\] m\): trajectory: collides at "
                     r"t = ([0-9.e+-]+) s: link (\w+) and obstacle 'post'", entry)
    assert m, entry
    cell, tc = np.array([int(m.group(i)) for i in (1, 2, 3)]), float(m.group(4))
    g = copy.copy(res.map.grid)  # a GridSpec of its own (the result holds a read-only view)
    first = _core.plan(t["path"]["planner"], g, res.map.ikpi, t["start"], t["goal"], r=t["r"], u_min=t["u_min"],
                       reduce=t["reduced"], corner_cutting=t["corner_cutting"])
    wp1 = np.asarray(first.waypoints)
    wp1[0] = Tf[:3, 3]
    tr1 = fs.joint_trajectory(panda, "J6", qf, wp1, Tf[:3, :3], options=res.tasks[0].trajectory.options)  # as the task's
    hit1 = world.check_motion(list(tr1.t), tr1.q)
    assert tr1.ok and not hit1.ok and hit1.time == pytest.approx(tc, rel=1e-5) and hit1.contact.link == m.group(5)
    lo_c = np.asarray(g.origin) + cell * g.cell
    assert np.all(panda.fk(hit1.q)[:3, 3] >= lo_c) and np.all(panda.fk(hit1.q)[:3, 3] <= lo_c + g.cell)
    pts = np.concatenate([a + np.linspace(0, 1, 200)[:, None] * (b - a) for a, b in zip(wp[:-1], wp[1:])])
    inside = np.all((pts > lo_c + 1e-6) & (pts < lo_c + g.cell - 1e-6), axis=1)
    assert not inside.any()
