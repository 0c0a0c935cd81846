"""Collision check of the 7 capsules of ssrms_bupt against 20 primitives (boxes, spheres,
capsules): freeswing (bounding spheres and boxes before FCL's narrowphase, one thread; see
bench_collision_broadphase.cpp for the broadphase choices) vs a vectorized numpy distance
computation of the same check, measured in the same run. Prints the load average, and wall
and CPU time (process_time; one thread, so CPU time is the work, whatever else runs): the target
is <= 5 us per configuration.

    PYTHONPATH=python python bench/bench_collision.py [N]

The numpy baseline computes every capsule-to-primitive distance exactly: point-to-segment for
spheres, clamped segment-to-segment for capsules, and a golden-section search along the segment
for boxes (the point-to-box distance is convex along a segment). It is checked against FCL.
"""
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import freeswing as fs
from freeswing.collision import collision_world

R_LINK = 0.2


def best_of(f, reps=3):
    """(best wall time, best CPU time of this process, result): both figures, since on a shared
    machine the wall time also measures the other processes (one thread here: CPU = work)."""
    t, c = [], []
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        out = f()
        t.append(time.perf_counter() - t0)
        c.append(time.process_time() - c0)
    return min(t), min(c), out


def station(rng):
    """20 primitives around the arm's workspace: 8 boxes (truss segments, radiators), 6 spheres
    (tanks), 6 capsules (struts), 4–12 m from the base."""
    obs, boxes, spheres, caps = [], [], [], []
    def place():
        d = rng.normal(size=3)
        return d / np.linalg.norm(d) * rng.uniform(4, 12)
    for k in range(8):
        c, s, rpy = place(), rng.uniform(0.5, 3, 3), rng.uniform(-180, 180, 3)
        obs.append({"name": f"box{k}", "box": {"center": c.tolist(), "size": s.tolist(), "rpy_deg": rpy.tolist()}})
        boxes.append((Rotation.from_euler("xyz", rpy, degrees=True).as_matrix(), c, s / 2))
    for k in range(6):
        c, r = place(), rng.uniform(0.3, 1.5)
        obs.append({"name": f"tank{k}", "sphere": {"center": c.tolist(), "radius": r}})
        spheres.append((c, r))
    for k in range(6):
        a = place()
        b = a + rng.normal(size=3) * 2
        r = rng.uniform(0.1, 0.4)
        obs.append({"name": f"strut{k}", "capsule": {"from": a.tolist(), "to": b.tolist(), "radius": r}})
        caps.append((a, b, r))
    return obs, boxes, spheres, caps


def seven_capsule_arm():
    """ssrms_bupt with a capsule of radius R_LINK on every link (the packaged file carries them on
    L3, L4 and L7 only): the 7 capsules the numpy baseline computes."""
    import tempfile

    import yaml

    src = fs.data_path("robots", "ssrms_bupt.yaml")
    doc = yaml.safe_load(src.read_text())
    for j in doc["joints"]:
        j["collision"] = {"radius": R_LINK}
    path = Path(tempfile.mkdtemp()) / "ssrms_bupt_7_capsules.yaml"
    path.write_text(yaml.safe_dump(doc))
    return fs.Robot.from_file(str(path))


def capsule_axes(robot, Q):
    """(N, 7, 3) × 2: the capsules' end points, joint frame origins (not timed: the numpy
    baseline gets its forward kinematics for free, FCL's time includes placing the links)."""
    o = np.stack([robot.joint_frames(q)[:, :3, 3] for q in Q])
    return o[:, :-1], o[:, 1:]


def numpy_min_distance(A, B, boxes, spheres, caps):
    """(N,) smallest capsule-to-primitive distance per configuration, all in numpy."""
    D = B - A
    best = np.full(len(A), np.inf)
    for c, r in spheres:                          # point to segment
        t = np.clip(np.einsum("nki,nki->nk", c - A, D) / np.einsum("nki,nki->nk", D, D), 0, 1)
        d = np.linalg.norm(A + t[..., None] * D - c, axis=-1) - r - R_LINK
        best = np.minimum(best, d.min(1))
    for a, b, r in caps:                          # clamped segment to segment (Ericson 5.1.9)
        d2 = b - a
        rr = A - a
        aa = np.einsum("nki,nki->nk", D, D)
        e = d2 @ d2
        f = rr @ d2
        c = np.einsum("nki,nki->nk", D, rr)
        bb = D @ d2
        den = aa * e - bb * bb
        s = np.where(den > 1e-15, np.clip((bb * f - c * e) / np.where(den > 1e-15, den, 1), 0, 1), 0)
        t = (bb * s + f) / e
        s = np.where(t < 0, np.clip(-c / aa, 0, 1), np.where(t > 1, np.clip((bb - c) / aa, 0, 1), s))
        t = np.clip(t, 0, 1)
        d = np.linalg.norm(A + s[..., None] * D - (a + t[..., None] * d2), axis=-1) - r - R_LINK
        best = np.minimum(best, d.min(1))
    g = (np.sqrt(5) - 1) / 2
    for R, c, h in boxes:                         # golden section along the segment
        a_l, d_l = (A - c) @ R, D @ R              # in the box frame
        def dist(t):
            p = a_l + t[..., None] * d_l
            return np.linalg.norm(p - np.clip(p, -h, h), axis=-1)
        lo, hi = np.zeros(A.shape[:2]), np.ones(A.shape[:2])
        for _ in range(40):
            m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
            left = dist(m1) < dist(m2)
            hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
        d = np.minimum(np.minimum(dist(0.5 * (lo + hi)), dist(np.zeros_like(lo))), dist(np.ones_like(lo))) - R_LINK
        best = np.minimum(best, d.min(1))
    return best


def main():
    N = int(sys.argv[1]) if len(sys.argv) > 1 else 20_000
    rng = np.random.default_rng(0)
    robot = seven_capsule_arm()
    obs, boxes, spheres, caps = station(rng)
    w = collision_world(robot, obs, self_collision=False)
    Q = rng.uniform(robot.lower, robot.upper, (N, robot.n))
    fs.set_num_threads(1)
    t_fcl, c_fcl, hit = best_of(lambda: w.collides(Q))
    t_dist, c_dist, d_fcl = best_of(lambda: w.distance(Q[: N // 10]))
    fs.set_num_threads(0)
    A, B = capsule_axes(robot, Q)
    t_np, c_np, d_np = best_of(lambda: numpy_min_distance(A, B, boxes, spheres, caps))
    agree = np.mean(hit == (d_np <= 0))
    dd = np.abs(d_fcl - np.maximum(d_np[: N // 10], 0)).max()
    load = open("/proc/loadavg").read().split()[:3]
    print(f"N = {N} configurations, 7 capsules vs 20 primitives (8 boxes, 6 spheres, 6 capsules); "
          f"load average {' '.join(load)}")
    print(f"colliding configurations: {hit.mean() * 100:.1f}%  (numpy agrees on {agree * 100:.2f}%; "
          f"distance max |FCL - numpy| {dd:.1e} m)")
    print("                                                  wall        CPU (process_time)")
    print(f"freeswing collides (FCL + broadphase, 1 thread)  {t_fcl / N * 1e6:7.2f}     {c_fcl / N * 1e6:7.2f} us/config")
    print(f"freeswing distance (FCL, 1 thread)               {t_dist / (N // 10) * 1e6:7.2f}     {c_dist / (N // 10) * 1e6:7.2f} us/config")
    print(f"numpy distance baseline (vectorized, FK excluded) {t_np / N * 1e6:6.2f}     {c_np / N * 1e6:7.2f} us/config")
    print(f"ratio numpy / freeswing collides                 {t_np / t_fcl:7.1f}x    {c_np / c_fcl:7.1f}x")


if __name__ == "__main__":
    main()
