"""The paper scenario's lock-angle study end to end (target: ≤ 2 s on 2 cores):
ssrms_bupt, J2, the paper's configuration as q, 361 angles, 50 000 samples per candidate of set C.
Baseline in the same run: the same volumes the straightforward way (per candidate: sample,
batched FK, numpy rasterization), timed on a subset of the candidates and scaled to all.

    PYTHONPATH=python python bench/bench_lock_angle.py [seeds]
"""
import sys
import time

import numpy as np

import freeswing as fs
from freeswing import _core
from freeswing.lock_angle import PAPER_THRESHOLDS, lock_angle_study

PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    r = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    lock_angle_study(r, "J2", q=PAPER_Q, samples=1000, seeds=1, thresholds=PAPER_THRESHOLDS, cell=0.5)  # warm-up
    best = None
    for _ in range(3):
        t0 = time.perf_counter()
        res = lock_angle_study(r, "J2", q=PAPER_Q, samples=50000, seeds=seeds, thresholds=PAPER_THRESHOLDS, cell=0.5)
        t = time.perf_counter() - t0
        best = t if best is None else min(best, t)
    C = res.set_c_count
    g = res.grid
    sub = res.candidates[:: max(1, C // 8)]
    t0 = time.perf_counter()
    for c in sub:
        Q = _core.sample_configurations(r, "J2", c.angle, 50000, seed=1)
        P = r.positions(Q)
        idx = np.floor((P - np.asarray(g.origin)) / g.cell).astype(np.int64)
        len(np.unique(np.ravel_multi_index(idx.T, tuple(g.shape))))
    t_base = (time.perf_counter() - t0) / len(sub) * C * seeds
    print(f"threads {fs.num_threads()}, seeds {seeds}: sets A/B/C = {res.set_a_count}/"
          f"{res.set_b_count}/{C}")
    print(f"lock-angle study end to end   {best:7.3f} s  (IK {res.time_ik:.3f} s, volumes {res.time_volume:.3f} s)")
    print(f"baseline (FK + numpy raster)  {t_base:7.3f} s  for the volumes alone")
    print(f"ratio baseline / study        {t_base / best:7.1f}x")


if __name__ == "__main__":
    main()
