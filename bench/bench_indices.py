"""Batched degraded indices: freeswing (C++, all cores) vs numpy (batched LAPACK SVD), same run.

    PYTHONPATH=python python bench/bench_indices.py [N]
"""
import sys
import time

import numpy as np

import freeswing as fs


def best_of(f, reps=3):
    t = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    N = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    r = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    Q = np.random.default_rng(0).uniform(r.lower, r.upper, (N, r.n))
    t_fs = best_of(lambda: fs.degraded_indices(r, Q, failed_joint=2))

    def numpy_way():
        J = np.delete(r.jacobian(Q), 1, axis=2)  # Jacobians from freeswing; SVD by numpy
        s = np.linalg.svd(J, compute_uv=False)
        return s.prod(1), s[:, 0] / s[:, -1], s[:, -1]

    t_np = best_of(numpy_way)
    t_jac = best_of(lambda: r.jacobian(Q))
    print(f"N = {N}, threads = {fs.num_threads()}")
    print(f"freeswing.degraded_indices  {t_fs * 1e3:8.1f} ms  ({t_fs / N * 1e9:6.0f} ns/sample)")
    print(f"numpy batched SVD           {t_np * 1e3:8.1f} ms  ({t_np / N * 1e9:6.0f} ns/sample, incl. {t_jac*1e3:.1f} ms Jacobians)")
    print(f"ratio numpy / freeswing     {t_np / t_fs:8.2f}x")


if __name__ == "__main__":
    main()
