"""The adjustment motions with obstacles: the arm has to make the passive-stage and healthy-joint
motions, so a contact along the passive stage refuses that motion (the next one is tried) and
one along the healthy stage makes the treatment infeasible (exit 3), the message naming the
stage, the time and the pair; the contact is checked against the written series with a numpy
distance (segment to point), and the motion before it is free. Test-sized: the small truss
scenario of test_collision_treat, with a probe sphere placed on the arm's way."""
import json
import re

import numpy as np
import pytest

from freeswing.report.data import table_columns
from test_collision_treat import run, small, write  # noqa: F401 (small: a fixture)

# ssrms_bupt.yaml: capsules of radius 0.2 m on L3, L4 and L7, between DH frame origins i-1 and i.
CAPSULES = (3, 4, 7)
R_LINK = 0.2
R_PROBE = 0.3
R_SMALL = 0.05  # the healthy-stage probe: the planned healthy motion stays near the passive one
Q_FAIL = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])


def seg_point(a, b, p):
    u = b - a
    t = np.clip(np.dot(p - a, u) / np.dot(u, u), 0.0, 1.0)
    return float(np.linalg.norm(a + t * u - p))


def link_distances(robot, q, p):
    """Distance (m) from point p to each capsule's axis, by link number."""
    F = robot.joint_frames(q)
    return {i: seg_point(F[i - 1][:3, 3], F[i][:3, 3], p) for i in CAPSULES}


def passive_qs(a):
    """a: adjust_passive.csv's columns (TreatmentResult.tables(), by report.data.table_columns)."""
    Q = np.tile(Q_FAIL, (len(a["t_s"]), 1))
    Q[:, 0], Q[:, 1] = np.radians(a["active_deg"]), np.radians(a["passive_deg"])  # J1 drives J2
    return a["t_s"], Q


def healthy_qs(a):
    return a["t_s"], np.radians(np.column_stack([a[f"J{i}_deg"] for i in range(1, 8)]))


def probe(p, r=R_PROBE):
    return f"  - {{name: probe, sphere: {{center: [{p[0]:.6f}, {p[1]:.6f}, {p[2]:.6f}], radius: {r}}}}}"


@pytest.fixture(scope="module")
def free_run(tmp_path_factory):
    """The small scenario without obstacles or self-collision: where the two stages take the arm."""
    p = write(tmp_path_factory.mktemp("free"), obstacles="  []\ncollision: {self: false}")
    s, res = run(p)
    assert s["status"] == "done", s["message"]
    return table_columns(res.tables())


def check_refusal(s, stage):
    assert s["exit_code"] == 3 and s["status"] == "infeasible"
    m = re.fullmatch(rf"adjustment: {stage} collides at t = ([0-9.e+-]+) s: link (L\d) and obstacle 'probe'",
                     s["message"])
    assert m, s["message"]
    tc, link = float(m.group(1)), int(m.group(2)[1:])
    key = "passive_stage" if "passive" in stage else "healthy_stage"
    rep = s["collision"][key]
    assert rep["ok"] is False and rep["pair"] == f"link L{link} and obstacle 'probe'"
    assert rep["time_s"] == pytest.approx(tc, rel=1e-5) and rep["closest_time_s"] == pytest.approx(tc, rel=1e-5)
    return tc, link


def whole_arm_qs(a):
    """The whole arm along a written adjust_passive.csv (its J<k>_deg columns)."""
    return a["t_s"], np.radians(np.column_stack([a[f"J{i}_deg"] for i in range(1, 8)]))


@pytest.mark.slow  # 2.6 s of CPU with its free run; the adjustment-level refusal is in the default tier (C++)
def test_passive_stage_contact_refuses_that_motion(tmp_path, bupt, free_run):
    """A probe on the way of the paper's motion (J1 drives J2 to the study's angle): that motion
    is refused at the time and pair of the contact, and the treatment goes on to a motion that
    is clear (a collision refuses an attempt, not the treatment)."""
    t, Q = passive_qs(free_run["adjust_passive.csv"])
    # The probe sits where the tip passes halfway through the passive stage.
    mid = len(t) // 2
    center = bupt.joint_frames(Q[mid])[7][:3, 3]
    assert min(link_distances(bupt, Q_FAIL, center).values()) > R_PROBE + R_LINK + 0.05
    s, res = run(write(tmp_path, obstacles=probe(center) + "\ncollision: {self: false}"))
    assert s["exit_code"] == 0, s["message"]
    d = s["adjustment"]["decision"]
    m = re.search(r"pd-shooting/J1 at ([0-9.e+-]+) deg \(the passive-stage motion collides at t = ([0-9.e+-]+) s: "
                  r"link (L\d) and obstacle 'probe'\)", d)
    assert m, d
    angle, tc, link = float(m.group(1)), float(m.group(2)), int(m.group(3)[1:])
    assert s["adjustment"]["active_joint"] != "J1" or s["lock_angle"]["best_angle_deg"] != angle
    # The refused motion is the free run's (J1 to the same angle): independently, on its written
    # series, free before tc and in contact at tc (linear interpolation between the 12 ms samples:
    # well within 1 cm here).
    free = free_run["adjust_passive.csv"]
    assert angle == pytest.approx(free["passive_deg"][-1], abs=0.1)  # the target; the brake catches within 0.1°
    before = t < tc
    assert before.any() and not before.all()
    for q in Q[before]:
        assert min(link_distances(bupt, q, center).values()) >= R_PROBE + R_LINK - 1e-6
    qc = np.array([np.interp(tc, t, Q[:, j]) for j in range(7)])
    assert link_distances(bupt, qc, center)[link] <= R_PROBE + R_LINK + 0.01
    assert 0 < tc < t[mid] + 1e-9  # no later than the sample the probe was put on
    # The motion chosen instead clears the probe all along its written series (numpy), as the
    # summary's certified check says.
    rep = s["collision"]["passive_stage"]
    assert rep["ok"] is True and rep["pair"] == ""
    t2, Q2 = whole_arm_qs(table_columns(res.tables())["adjust_passive.csv"])
    d2 = np.array([min(link_distances(bupt, q, center).values()) for q in Q2]) - R_PROBE - R_LINK
    assert d2.min() > 0
    assert rep["min_distance_m"] <= d2.min() * 1.05 + 1e-3  # measured to 5 % (+ 1 mm), between the samples too
    # The lock-angle study saw the probe too: its colliding members of set A, counted in the
    # summary, are those a numpy distance puts in it.
    A = {"q": np.array([c.q for c in res.lock.set_a]), "collides": np.array([c.collides for c in res.lock.set_a]),
         "in_b": np.array([c.in_b for c in res.lock.set_a])}
    expect = np.array([min(link_distances(bupt, q, center).values()) < R_PROBE + R_LINK for q in A["q"]])
    np.testing.assert_array_equal(A["collides"], expect)
    assert s["lock_angle"]["set_a_colliding"] == expect.sum()
    assert 0 <= s["lock_angle"]["set_b_colliding"] <= expect.sum() and not (A["in_b"] & expect).any()


# J1 alone drives J2, rest to rest: the attempts are pd-shooting and pfl with J1 (test-sized).
J1_SETTLED = "adjustment: {controller: pd-shooting, dt: 0.004, active: J1, brake: settled}"


def scenario(tmp_path, name, obstacles, range_deg=(86, 98), step=2):
    """The small scenario, J1 alone rest to rest, the study swept over range_deg by step."""
    p = write(tmp_path, name=name, obstacles=obstacles)
    text = p.read_text().replace("adjustment: {controller: pd-shooting, dt: 0.004}", J1_SETTLED)
    text = text.replace("range_deg: [86, 98]", f"range_deg: [{range_deg[0]}, {range_deg[1]}]")
    p.write_text(text.replace("step_deg: 2,", f"step_deg: {step},"))
    return p


def capsule_points(robot, Q, t):
    """Points along each capsule axis at every sample, and the time of each."""
    pts, when = [], []
    for m, q in enumerate(Q):
        F = robot.joint_frames(q)
        for i in CAPSULES:
            for f in np.linspace(0, 1, 11):
                pts.append(F[i - 1][:3, 3] + f * (F[i][:3, 3] - F[i - 1][:3, 3]))
                when.append(t[m])
    return np.array(pts), np.array(when)


def clearance_from(robot, points, Qs):
    """Per point: its distance to the nearest capsule axis over the configurations Qs (numpy)."""
    segs = [(F[i - 1][:3, 3], F[i][:3, 3]) for q in Qs for F in [robot.joint_frames(q)] for i in CAPSULES]
    A, B = (np.array(x) for x in zip(*segs))
    u = B - A
    w = np.clip(np.einsum("ksd,sd->ks", points[:, None, :] - A[None], u) / np.einsum("sd,sd->s", u, u), 0, 1)
    return np.linalg.norm(A[None] + w[..., None] * u[None] - points[:, None, :], axis=2).min(axis=1)


def run_adjustment(path):
    """The treatment of `path` up to the adjustment (no map or tasks): (summary, result)."""
    from freeswing import _core
    from freeswing.data import data_dir

    res = _core.treat(str(path), str(data_dir()), stop_after=_core.StopAfter.adjustment)
    return json.loads(res.summary_json()), res


def free_stages(tmp_path, angle):
    """Where J1 driving J2 to `angle` (the study restricted to it, no obstacles) takes the arm:
    (passive t, Q), (healthy t, Q) from the written series."""
    s, res = run_adjustment(scenario(tmp_path, f"free_{angle}.yaml", "  []\ncollision: {self: false}", (angle, angle + 1)))
    assert s["status"] == "done" and s["lock_angle"]["best_angle_deg"] == angle, s["message"]
    cols = table_columns(res.tables())
    return passive_qs(cols["adjust_passive.csv"]), healthy_qs(cols["adjust_healthy.csv"])


def probe_on_healthy_way(robot, healthy, avoid, r=R_SMALL, margin=0.02):
    """A probe centre on a capsule axis along the healthy-stage samples, farthest from every
    configuration in `avoid` (numpy: at least r + margin off their capsules), and the time the
    arm is there."""
    tips, when = capsule_points(robot, healthy[1], healthy[0])
    clear = clearance_from(robot, tips, avoid)
    k = int(np.argmax(clear))
    assert clear[k] > r + R_LINK + margin, clear[k]
    return tips[k], when[k], clear[k]


@pytest.mark.slow  # 1.6 s of CPU: every attempt's healthy stage is simulated
def test_healthy_stage_contact_refuses_the_attempt_and_is_infeasible_when_every_one_collides(tmp_path, bupt):
    """The study restricted to 94 deg: J1's motion there reaches, its way back strikes a probe
    put on that way, and no other motion or angle is left: infeasible, the healthy-stage contact
    named in the message and in the summary's collision report, and the series written is that
    motion (free before the contact, in it at the time given: numpy)."""
    (tp, Qp), (t, Q) = free_stages(tmp_path, 94)
    center, when, clear = probe_on_healthy_way(bupt, (t, Q), list(Qp[::10]) + [Q[-1]])
    s, res = run_adjustment(scenario(tmp_path, "p.yaml", probe(center, R_SMALL) + "\ncollision: {self: false}", (94, 95)))
    assert s["exit_code"] == 3 and s["status"] == "infeasible"
    m = re.search(r"\[pd-shooting, active J1[^]]*\] the healthy-joint stage collides at t = ([0-9.e+-]+) s: "
                  r"link (L\d) and obstacle 'probe'", s["message"])
    assert m, s["message"]
    tc, link = float(m.group(1)), int(m.group(2)[1:])
    rep = s["collision"]["healthy_stage"]
    assert rep["ok"] is False and rep["pair"] == f"link L{link} and obstacle 'probe'"
    assert rep["time_s"] == pytest.approx(tc, rel=1e-5)
    assert s["collision"]["passive_stage"]["ok"] is True
    t2, Q2 = healthy_qs(table_columns(res.tables())["adjust_healthy.csv"])
    for q in Q2[t2 < tc]:
        assert min(link_distances(bupt, q, center).values()) >= R_SMALL + R_LINK - 1e-6
    qc = np.array([np.interp(tc, t2, Q2[:, j]) for j in range(7)])
    assert link_distances(bupt, qc, center)[link] <= R_SMALL + R_LINK + 0.02
    assert tc <= when + 1e-9


@pytest.mark.slow  # about 10-60 s of CPU: the attempts after the refused one
def test_a_healthy_stage_contact_refuses_the_first_choice_and_a_later_one_is_clear(tmp_path, bupt):
    """A probe on the way back from the first choice's motion (pd-shooting with J1 to the study's
    angle, from the free run): that motion is refused for its healthy-stage contact, which the
    free run's written series confirm (numpy), and the treatment goes on to a motion (another
    controller, or another angle of set C) whose written series of both stages keep off the probe
    (numpy), as the treatment's own checks say."""
    s0, r0 = run_adjustment(scenario(tmp_path, "free.yaml", "  []\ncollision: {self: false}", (94, 100), 6))
    assert s0["status"] == "done" and "pd-shooting with J1" in s0["adjustment"]["decision"], s0["message"]
    first = s0["lock_angle"]["best_angle_deg"]
    cols0 = table_columns(r0.tables())
    (tp, Qp), (ta, Qa) = passive_qs(cols0["adjust_passive.csv"]), healthy_qs(cols0["adjust_healthy.csv"])
    # That way passes within about 0.22 m of the passive stage's capsule axes: a 5 mm probe.
    r = 0.005
    center, when, clear = probe_on_healthy_way(bupt, (ta, Qa), list(Qp[::10]) + [Qa[-1]], r, 0.005)
    s, res = run_adjustment(scenario(tmp_path, "p.yaml", probe(center, r) + "\ncollision: {self: false}", (94, 100), 6))
    assert s["exit_code"] == 0, s["message"]
    d = s["adjustment"]["decision"]
    m = re.search(r"pd-shooting/J1(?: at ([0-9.]+) deg)? \(the healthy-joint stage collides at t = ([0-9.e+-]+) s: "
                  r"link (L\d) and obstacle 'probe'\)", d)
    assert m, d
    assert m.group(1) is None or float(m.group(1)) == first
    tc, link = float(m.group(2)), int(m.group(3)[1:])
    # The refused motion's contact, independently on the free run's series of that motion.
    qc = np.array([np.interp(tc, ta, Qa[:, j]) for j in range(7)])
    assert link_distances(bupt, qc, center)[link] <= r + R_LINK + 0.02
    for q in Qa[ta < tc - 0.2]:
        assert min(link_distances(bupt, q, center).values()) >= r + R_LINK - 1e-6
    # The motion chosen keeps off the probe along both written series (numpy), and the
    # treatment's own checks of both stages say so.
    cols = table_columns(res.tables())
    for key, (t2, Q2) in (("passive_stage", whole_arm_qs(cols["adjust_passive.csv"])),
                          ("healthy_stage", healthy_qs(cols["adjust_healthy.csv"]))):
        assert s["collision"][key]["ok"] is True
        dmin = min(min(link_distances(bupt, q, center).values()) for q in Q2)
        assert dmin > r + R_LINK, (key, dmin)


def test_closest_approach_of_both_stages_is_reported(small, bupt):
    """The small truss run: each stage's closest approach is a distance at a time with its pair,
    and that distance is what FCL's distance gives at the written series' configuration there."""
    from freeswing.collision import scenario_world

    path, s, res = small
    world = scenario_world(path)
    for key, csv, qs_of in (("passive_stage", "adjust_passive.csv", passive_qs),
                            ("healthy_stage", "adjust_healthy.csv", healthy_qs)):
        rep = s["collision"][key]
        if rep["ok"] is False:  # a contact: its closest approach is the contact
            assert rep["closest_pair"] == rep["pair"] and rep["closest_time_s"] == rep["time_s"]
            continue
        assert rep["min_distance_m"] > 0 and rep["closest_pair"]
        t, Q = qs_of(table_columns(res.tables())[csv])
        d = world.distance(Q)
        # The closest approach, measured to 5 % + 1 mm over the samples (docs/collision.md), at
        # a configuration it names: FCL's distance of the written series is within that.
        assert rep["min_distance_m"] <= d.min() * 1.05 + 1e-3 + 1e-9


def capsule_shell_stl(path, a, b, radius, n=24, rings=6):
    """A closed triangle mesh of the capsule surface of `radius` around segment a-b (ASCII STL).
    Returns the facets' nearest approach to the axis (the polygon's apothem)."""
    length = np.linalg.norm(b - a)
    u = (b - a) / length
    v = np.cross(u, [0, 0, 1.0])
    v /= np.linalg.norm(v)
    w = np.cross(u, v)
    prof = [(-radius * np.cos(t), radius * np.sin(t)) for t in np.linspace(0, np.pi / 2, rings + 1)]
    prof += [(length + radius * np.sin(t), radius * np.cos(t)) for t in np.linspace(0, np.pi / 2, rings + 1)]
    phis = np.linspace(0, 2 * np.pi, n, endpoint=False)
    R = [[a + x * u + r * (np.cos(p) * v + np.sin(p) * w) for p in phis] for x, r in prof]
    tris = []
    for i in range(len(R) - 1):
        for j in range(n):
            p00, p01, p10, p11 = R[i][j], R[i][(j + 1) % n], R[i + 1][j], R[i + 1][(j + 1) % n]
            tris += [(p00, p10, p11), (p00, p11, p01)]
    tris = [t for t in tris if np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0])) > 1e-12]  # the poles
    with open(path, "w") as f:
        f.write("solid shell\n")
        for t in tris:
            f.write("facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {p[0]:.9f} {p[1]:.9f} {p[2]:.9f}\n" for p in t)
                    + "endloop\nendfacet\n")
        f.write("endsolid shell\n")
    return radius * np.cos(np.pi / n)


@pytest.mark.slow
def test_every_passive_motion_colliding_is_infeasible_naming_each(tmp_path, bupt):
    """The small truss scenario with the last link L7 shut in a closed shell (a mesh obstacle, a
    surface) 25 mm off its capsule at failure: every passive-stage motion moves L7, so every
    motion that reaches the lock angle collides, whatever the controller or active joint. The
    treatment ends infeasible (exit 3), its message naming each such motion's time and pair; the
    motion kept and written is one of them, and its contact at the reported time is checked with
    numpy (L7's capsule against the shell's facets), free before it."""
    F = bupt.joint_frames(Q_FAIL)
    a, b = F[6][:3, 3], F[7][:3, 3]  # L7's capsule axis at failure
    outer = R_LINK + 0.025
    inner = capsule_shell_stl(tmp_path / "shell.stl", a, b, outer)
    # L7 fixed to the end-effector: the lock-angle study's configurations (the pose at failure) keep it inside.
    s, res = run(write(tmp_path, obstacles="  - {name: shell, mesh: {file: shell.stl}}\ncollision: {self: false}"))
    assert s["exit_code"] == 3 and s["status"] == "infeasible", s["message"]
    msg = s["message"]
    assert msg.startswith("adjustment: no controller brings J2 to rest"), msg
    hits = re.findall(r"\[([a-z-]+), active (J\d), closest [0-9.e+-]+ deg\] the passive-stage motion collides at "
                      r"t = ([0-9.e+-]+) s: link (L\d) and obstacle 'shell'", msg)
    earlier = re.findall(r"([a-z-]+)/(J\d) at [0-9.e+-]+ deg \(the passive-stage motion collides at t = ([0-9.e+-]+) s: "
                         r"link (L\d) and obstacle 'shell'\)", msg)
    # Several controllers and active joints reach, and every one of them collides: no attempt of
    # the final round reached and was clear (an attempt's message is a refusal or a collision).
    assert len({c for c, *_ in hits + earlier}) >= 2 and len({j for _, j, *_ in hits + earlier}) >= 2, msg
    for at in s["adjustment"]["attempts"]:
        assert at["message"], at
    # The kept motion is one that collides: its certified contact is the summary's.
    rep = s["collision"]["passive_stage"]
    assert rep["ok"] is False and rep["pair"] == "link L7 and obstacle 'shell'"
    tc = rep["time_s"]
    assert any(float(t) == pytest.approx(tc, rel=1e-5) for *_, t, _ in hits + earlier)
    t, Q = whole_arm_qs(table_columns(res.tables())["adjust_passive.csv"])
    np.testing.assert_allclose(Q[0], Q_FAIL, atol=1e-9)

    def reach(q):  # how far L7's capsule reaches from the shell's axis (numpy, 401 points on its axis)
        G = bupt.joint_frames(q)
        pts = G[6][:3, 3] + np.linspace(0, 1, 401)[:, None] * (G[7][:3, 3] - G[6][:3, 3])
        u = b - a
        f = np.clip((pts - a) @ u / (u @ u), 0, 1)
        return np.linalg.norm(a + f[:, None] * u - pts, axis=1).max() + R_LINK

    assert reach(Q_FAIL) == pytest.approx(R_LINK, abs=1e-9)  # free at failure: 25 mm inside
    for q in Q[t < tc - 1e-9]:
        assert reach(q) <= outer + 1e-9  # inside the shell's vertices before the contact
    qc = np.array([np.interp(tc, t, Q[:, j]) for j in range(7)])
    assert inner - 2e-3 <= reach(qc) <= outer + 2e-3  # on the shell at the reported time
    # and the arm does leave it later: a real contact, not a graze
    assert max(reach(q) for q in Q) > outer + 0.01
