"""Self-distance per configuration of real mesh arms: freeswing's (`CollisionWorld.distance`, the
smallest distance over the pairs its allowed-collision matrix leaves, convex hulls of the URDF's
collision meshes through FCL, bounding volumes first) against pip `coal` (Pinocchio's
`computeDistances`) over the same link pairs, in the same run, on the same configurations:
  - coal mesh: coal's exact mesh-mesh distance (BVH of the triangles), the issue's baseline;
  - coal hull: coal on the convex hulls of the same meshes (freeswing's geometry).
Both on one thread (OMP_NUM_THREADS=1 is set here, before freeswing loads). Prints the load
average, wall and CPU time per configuration, for freeswing's smallest distance (`distance`) and
for every pair's (`pair_distances`, what the motion check's certificates use), over all the
random configurations and over those coal finds free (a contact ends freeswing's search at once);
and how the distances agree (a hull is a superset of its mesh, so freeswing's distance is at most
coal's mesh distance; tests/python/collision/test_collision_mesh_distance.py checks them against
coal on the same geometry).

    PYTHONPATH=python python bench/bench_self_distance_coal.py [N] [arm ...]

Arms: tiago_pro (right arm, the issue's), tiago, pr2 (right arm), baxter (right arm), panda.
"""
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))
import freeswing as fs  # noqa: E402
from freeswing.collision import collision_world  # noqa: E402
from third_party_arms import MESH_ARMS as ARMS, erd_path  # noqa: E402


def coal_setup(rel, robot, w, hull):
    import coal
    import pinocchio as pin

    urdf = str(erd_path(rel))
    pkg = os.path.dirname(urdf.split("/robots/")[0])
    model = pin.buildModelFromUrdf(urdf)
    geom = pin.buildGeomFromUrdf(model, urdf, pin.COLLISION, [pkg, os.path.dirname(pkg)])
    if hull:
        for g in geom.geometryObjects:
            if isinstance(g.geometry, coal.BVHModelBase):
                g.geometry.buildConvexHull(True, "Qt")
                g.geometry = g.geometry.convex
    body = {}
    for b, bd in enumerate(w.bodies):
        for s in bd["shapes"]:
            body[s.get("link", bd["name"])] = b
    names = [bd["name"] for bd in w.bodies]
    pairs = {frozenset((names.index(a), names.index(b))) for a, b in w.self_pairs}
    link = [model.frames[g.parentFrame].name for g in geom.geometryObjects]
    allowed = {frozenset((a, b)) for a, b, _ in w.allowed_pairs}  # link pairs freeswing never checks
    n_pairs = 0
    for i in range(len(link)):
        for j in range(i + 1, len(link)):
            bi, bj = body.get(link[i]), body.get(link[j])
            if (bi is not None and bj is not None and bi != bj and frozenset((bi, bj)) in pairs
                    and frozenset((link[i], link[j])) not in allowed):
                geom.addCollisionPair(pin.CollisionPair(i, j))
                n_pairs += 1
    data, gdata = model.createData(), pin.GeometryData(geom)
    joints = [model.joints[model.getJointId(lb)] for lb in robot.joint_labels]

    def distance(q):
        qp = pin.neutral(model)
        for j, x in zip(joints, q):
            if j.nq == 2:  # continuous joint: (cos, sin)
                qp[j.idx_q], qp[j.idx_q + 1] = np.cos(x), np.sin(x)
            else:
                qp[j.idx_q] = x
        pin.computeDistances(model, data, geom, gdata, qp)
        return min(r.min_distance for r in gdata.distanceResults)

    return distance, n_pairs


def timed(f):
    t0, c0 = time.perf_counter(), time.process_time()
    out = f()
    return time.perf_counter() - t0, time.process_time() - c0, out


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    arms = sys.argv[2:] or list(ARMS)
    print(f"load average {os.getloadavg()[0]:.1f} ({os.cpu_count()} cores); {n} configurations per arm, one thread; "
          "CPU ms per configuration")
    print("  distance: freeswing's smallest distance (CollisionWorld.distance: pairs in the order of their lower "
          "bounds, each measured from the best so far)")
    print("  per pair: every pair measured (CollisionWorld.pair_distances, what the motion check's certificates use)")
    print("  coal: pinocchio.computeDistances, every pair, exact meshes (the baseline) or hulls")
    print("  ratio = coal mesh CPU / freeswing CPU (> 1: freeswing faster); 'free' = the configurations coal finds free")
    print(f"{'arm':<10} {'pairs':>15} {'distance':>9} {'per pair':>9} {'coal mesh':>10} {'coal hull':>10} "
          f"{'ratio':>7} {'ratio/pair':>10} {'free: n':>8} {'distance':>9} {'coal mesh':>10} {'ratio':>7}  agreement")
    for arm in arms:
        rel, base, tip = ARMS[arm]
        robot = fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)
        w = collision_world(robot)
        rng = np.random.default_rng(0)
        Q = rng.uniform(robot.lower, robot.upper, size=(n, robot.n))
        mesh, n_mesh = coal_setup(rel, robot, w, hull=False)
        hull, _ = coal_setup(rel, robot, w, hull=True)
        w.distance(Q[:2])  # warm: lazily built geometry
        # Batches: one query object for all (as the motion check keeps one), OMP_NUM_THREADS=1.
        tf, cf, d_fs = timed(lambda: w.distance(Q))
        tp, cp, d_pair = timed(lambda: w.pair_distances(Q))
        tm, cm, d_mesh = timed(lambda: np.array([mesh(q) for q in Q]))
        th, ch, d_hull = timed(lambda: np.array([hull(q) for q in Q]))
        pos = d_mesh > 1e-4
        below = np.all(d_fs[pos] <= d_mesh[pos] + 1e-6)
        same = np.allclose(d_fs, d_pair.min(axis=1), atol=1e-9) if d_pair.size else True
        # The free configurations alone (a contact ends freeswing's search at once).
        Qf = Q[pos]
        if len(Qf):
            _, cff, _ = timed(lambda: w.distance(Qf))
            _, cmf, _ = timed(lambda: [mesh(q) for q in Qf])
            free_cols = (f"{len(Qf):>8} {1e3 * cff / len(Qf):>9.3f} {1e3 * cmf / len(Qf):>10.3f} "
                         f"{cmf / max(cff, 1e-12):>6.1f}x")
        else:
            free_cols = f"{0:>8} {'-':>9} {'-':>10} {'-':>7}"
        print(f"{arm:<10} {len(w.self_pairs):>3} bodies {n_mesh:>3} geoms"[:26].ljust(26)
              + f" {1e3 * cf / n:>9.3f} {1e3 * cp / n:>9.3f} {1e3 * cm / n:>10.3f} {1e3 * ch / n:>10.3f} "
              f"{cm / max(cf, 1e-12):>6.1f}x {cm / max(cp, 1e-12):>9.1f}x " + free_cols
              + f"  freeswing <= coal mesh: {below}; distance = min(per pair): {same}")
        print(f"{'':<10} wall ms: distance {1e3 * tf / n:.3f}, per pair {1e3 * tp / n:.3f}, "
              f"coal mesh {1e3 * tm / n:.3f}, coal hull {1e3 * th / n:.3f}")


if __name__ == "__main__":
    main()
