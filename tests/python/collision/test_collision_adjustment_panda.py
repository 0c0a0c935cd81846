"""The healthy-joint stage judged within the attempts on a third-party arm (example-robot-data's
Panda, J6 failing, in orbit, the test-sized scenario of test_urdf_arms_treat): a small probe
sphere is put on the way back (the healthy-joint stage) of the motion the treatment chooses
without it, clear of that motion's passive stage and of its final configuration. With the probe,
that motion is refused, the decision naming the stage, the time and the pair, and the motion
chosen instead keeps off the probe along both written stages. Every distance is checked
independently of freeswing's collision world: Pinocchio's forward kinematics of the URDF, each
link's collision mesh as the convex hull of its STL vertices (scipy's qhull; freeswing checks the
Panda's meshes as their hulls), numpy point-to-hull distances."""
import json
import re

import numpy as np
import pinocchio as pin
import pytest
from scipy import spatial

from freeswing import _core
from freeswing.data import data_dir
from freeswing.report.data import table_columns
from test_collision_panda import URDF, point_shape, read_stl, urdf_geometry  # noqa: F401 (a fixture)
from third_party_arms import erd_robots, sized_scenario

Q_FAIL = [0, -45, 0, -135, 0, 90, 45]  # test_urdf_arms_treat's Panda configuration
R_PROBE = 0.01  # m


class ProbeDistance:
    """Distance (m) from a point to the Panda's collision geometry at q: the hulls and boxes built
    once in each link's frame, the point taken into it by Pinocchio's frame placements."""

    def __init__(self, geometry):
        self.model = pin.buildModelFromUrdf(str(URDF))
        self.data = self.model.createData()
        self.shapes = []  # (frame id, ("hull", hull) | ("box", half, T), centre, bounding radius), link frame
        for link, shapes in geometry.items():
            fid = self.model.getFrameId(link)
            for kind, x, T in shapes:
                if kind == "mesh":
                    V = read_stl(x) @ T[:3, :3].T + T[:3, 3]
                    H = spatial.ConvexHull(V)
                    c = V.mean(axis=0)
                    self.shapes.append((fid, ("hull", H), c, np.linalg.norm(V - c, axis=1).max()))
                else:
                    self.shapes.append((fid, ("box", x, T), T[:3, 3], np.linalg.norm(x)))

    def __call__(self, q, p, above=np.inf):
        """The distance, or any value above `above` once it is known to exceed it (a lower bound
        from each shape's bounding sphere skips the exact distance)."""
        qp = pin.neutral(self.model)
        qp[:7] = q
        pin.framesForwardKinematics(self.model, self.data, qp)
        best = np.inf
        for fid, shape, c, rad in self.shapes:
            M = self.data.oMf[fid]
            loc = M.rotation.T @ (p - M.translation)
            if np.linalg.norm(loc - c) - rad > min(best, above):
                continue
            best = min(best, point_shape(loc, shape))
        return best


def scenario(tmp_path, name, obstacles):
    text, _, _ = sized_scenario("panda", "J6", Q_FAIL)
    path = tmp_path / name
    path.write_text(text + f"obstacles: {obstacles}\ncollision: {{self: false}}\n")
    return path


def run_adjustment(path):
    res = _core.treat(str(path), str(data_dir()), stop_after=_core.StopAfter.adjustment)
    s = json.loads(res.summary_json())
    cols = table_columns(res.tables())
    stages = []
    for f in ("adjust_passive.csv", "adjust_healthy.csv"):
        c = cols[f]
        stages.append((c["t_s"], np.radians(np.column_stack([c[f"J{i}_deg"] for i in range(1, 8)]))))
    return s, stages


@pytest.mark.slow  # two treatments to the adjustment (~2 s of CPU) and the numpy distances of every written sample
def test_panda_healthy_stage_contact_refuses_the_first_motion_and_the_chosen_one_is_clear(tmp_path, urdf_geometry):
    robot = erd_robots()["panda"]
    dist = ProbeDistance(urdf_geometry)
    s0, ((tp, Qp), (th, Qh)) = run_adjustment(scenario(tmp_path, "free.yaml", "[]"))
    assert s0["status"] == "done", s0["message"]
    first = re.match(r"(\S+) with (J\d)", s0["adjustment"]["decision"]).groups()  # ('pd-shooting', 'J5')
    lock = s0["lock_angle"]["best_angle_deg"]
    # The probe: a joint-frame origin of the arm (inside its link's hull) on the way back, the
    # one farthest from the passive stage's configurations and the final configuration.
    avoid = list(Qp[::max(1, len(Qp) // 40)]) + [Qp[-1], Qh[-1]]
    best = (-1.0, None, None)
    for m in range(0, len(Qh), 5):
        F = robot.joint_frames(Qh[m])
        for i in range(2, 8):
            c = F[i][:3, 3]
            d = np.inf
            for q in avoid:  # the nearest of them, given up once nearer than the best so far
                d = min(d, dist(q, c, above=d))
                if d <= best[0]:
                    break
            if d > best[0]:
                best = (d, c, th[m])
    clear, center, t_probe = best
    assert clear > R_PROBE + 0.05, clear
    probe = f"[{{name: probe, sphere: {{center: [{', '.join(f'{x:.6f}' for x in center)}], radius: {R_PROBE}}}}}]"
    s, ((tp2, Qp2), (th2, Qh2)) = run_adjustment(scenario(tmp_path, "probe.yaml", probe))
    assert s["exit_code"] == 0, s["message"]
    d = s["adjustment"]["decision"]
    m = re.search(rf"{first[0]}/{first[1]}(?: at ([0-9.-]+) deg)? \(the healthy-joint stage collides at "
                  r"t = ([0-9.e+-]+) s: link (panda_link\d) and obstacle 'probe'\)", d)
    assert m, d
    assert m.group(1) is None or float(m.group(1)) == lock
    tc = float(m.group(2))
    assert tc <= t_probe + 1e-9
    # The refused motion is the free run's: on its written way back, clear of the probe until
    # shortly before the time given, within reach of it there (numpy).
    qc = np.array([np.interp(tc, th, Qh[:, j]) for j in range(7)])
    assert dist(qc, center) <= R_PROBE + 0.01
    for q in Qh[th < tc - 0.1]:
        assert dist(q, center, above=R_PROBE) > R_PROBE
    # The chosen motion is another one, clear of the probe at every written sample of both
    # stages (numpy), as the treatment's certified checks of both stages say.
    assert not d.startswith(f"{first[0]} with {first[1]}:")
    for key, Q in (("passive_stage", Qp2), ("healthy_stage", Qh2)):
        assert s["collision"][key]["ok"] is True
        assert min(dist(q, center, above=R_PROBE) for q in Q) > R_PROBE, key
