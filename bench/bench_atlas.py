"""The atlas on Dask: scaling from 1 to 2 worker processes, the scheduling overhead per task, and
the whole atlas of the packaged mission (data/missions/paper_task.yaml: 20 states x 7 joints, the
paper's goal as a task).

    PYTHONPATH=python python bench/bench_atlas.py [--states 6] [--repeat 2] [--skip-whole]

Scaling: the first --states states of the mission x 7 joints with the file's options (the
lock-angle study at 50 000 samples, 1 deg, 3 seeds; the adjustment; the task), on a fresh local
cluster of 1 worker and of 2 workers (and the plain loop in this process: scheduler="inline",
no Dask), each worker one task at a time with 1 freeswing thread (and,
for reference, 1 worker with 2 threads: one task using both cores). Per run: the wall time from
the first submission to the last row (cluster start-up excluded), the CPU time of every row
(process time of the task) and the load average. Figures:
  speed-up      = wall(1 worker) / wall(2 workers)
  Dask overhead = wall(1 worker) / wall(plain loop) - 1
  efficiency E  = sum(row CPU) / (workers x wall): the share of the workers' time spent computing
                  rows (1 on an idle machine with no overhead; other processes' load lowers it)
  overhead/task = (workers x wall - sum(row wall)) / rows, and as a share of the mean row wall
                  time: scheduling, transfers, the client, and the idle tail at the end
  contention    = sum(row wall) / sum(row CPU): 1 when nothing else competes for the cores
Short rows (J5 swept every 30 deg: set B empty, ~10 ms each) give Dask's per-task cost alone.
"""
import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import freeswing as fs
from freeswing.atlas.mission import read_mission, write_mission
from freeswing.atlas.options import resolve_options
from freeswing.atlas.run import local_cluster

CONFIG = fs.data_path("missions", "paper_task.yaml")


def load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def run(mission, workers, threads, joints=None, **opts) -> dict:
    """workers = 0: the plain loop (scheduler="inline": the same rows and Parquet writes in this
    process, no Dask), the baseline of Dask's overhead."""
    from distributed import Client

    if workers == 0:
        l0 = load()
        df = fs.atlas(CONFIG, mission=mission, joints=joints, scheduler="inline", threads=threads,
                      progress=False, **opts)
        l1 = load()
    else:
        cluster = local_cluster(workers)
        client = Client(cluster)
        try:
            client.run(lambda: __import__("freeswing").lock_angle_study)  # workers warm
            l0 = load()
            df = fs.atlas(CONFIG, mission=mission, joints=joints, scheduler=client, threads=threads,
                          progress=False, **opts)
            l1 = load()
        finally:
            client.close()
            cluster.close()
    st = df.attrs["atlas"]
    wall = st["wall_s"]
    workers = max(1, workers)
    n = len(df)
    return {"workers": workers, "threads": threads, "rows": n, "wall": wall,
            "cpu": float(df["cpu_time_s"].sum()), "row_wall": float(df["time_s"].sum()),
            "eff": float(df["cpu_time_s"].sum()) / (workers * wall),
            "overhead": (workers * wall - float(df["time_s"].sum())) / n,
            "mean_row": float(df["time_s"].mean()), "load": f"{l0} -> {l1}", "df": df}


def show(r, label=None) -> None:
    print(f"  {label or str(r['workers']) + ' worker(s)'} x {r['threads']} thread(s): {r['rows']} rows in {r['wall']:7.2f} s; "
          f"row CPU {r['cpu']:7.2f} s, E = {r['eff']:.3f}, overhead/task {1e3 * r['overhead']:7.1f} ms "
          f"({100 * r['overhead'] / r['mean_row']:.1f} % of a row's {r['mean_row']:.3f} s), "
          f"contention {r['row_wall'] / r['cpu']:.2f}; load {r['load']}")


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--states", type=int, default=6)
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--skip-whole", action="store_true")
    a = p.parse_args()
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    opts = resolve_options(CONFIG)
    ms = read_mission(opts.mission, robot)
    tmp = Path(tempfile.mkdtemp(prefix="bench-atlas-"))
    sub = write_mission(tmp / "sub.csv", ms.t_s[: a.states], ms.q_deg[: a.states], ms.rate_deg_s[: a.states])
    print(f"cores {os.cpu_count()}, load {load()}; scaling workload: {a.states} states x 7 joints of "
          f"{CONFIG.name} (samples {opts.samples}, step {opts.step_deg} deg, seeds {opts.seeds}, "
          f"task {[t['name'] for t in opts.tasks]})")
    best = {}
    for rep in range(a.repeat):
        print(f"repeat {rep + 1}")
        for w, th in ((0, 1), (1, 1), (2, 1), (1, 2)):
            r = run(sub, w, th)
            show(r, "plain loop (no Dask)" if w == 0 else None)
            k = (w, th)
            if k not in best or r["wall"] < best[k]["wall"]:
                best[k] = r
    cols = [c for c in best[(1, 1)]["df"].columns if c not in ("worker", "time_s", "cpu_time_s")]
    same = all(best[k]["df"][cols].equals(best[(1, 1)]["df"][cols]) for k in best)
    s = best[(1, 1)]["wall"] / best[(2, 1)]["wall"]
    print(f"best of {a.repeat}: speed-up 2 workers vs 1 (1 thread each) = {s:.2f}x (target >= 1.8); "
          f"vs 1 worker with 2 threads = {best[(1, 2)]['wall'] / best[(2, 1)]['wall']:.2f}x; "
          f"E = {best[(1, 1)]['eff']:.3f} (1 worker), {best[(2, 1)]['eff']:.3f} (2 workers); "
          f"overhead {100 * best[(2, 1)]['overhead'] / best[(2, 1)]['mean_row']:.1f} % of a row "
          f"(target <= 5 %); tables identical: {same}")
    print(f"Dask, 1 worker x 1 thread, against the plain loop in this process: "
          f"{100 * (best[(1, 1)]['wall'] / best[(0, 1)]['wall'] - 1):+.1f} % wall (target <= 5 %); "
          f"per row {1e3 * (best[(1, 1)]['wall'] - best[(0, 1)]['wall']) / best[(1, 1)]['rows']:+.1f} ms "
          f"of {best[(0, 1)]['mean_row']:.3f} s")

    # Dask's own per-task cost: rows that end at once (J5: set B empty; a 30-degree sweep).
    many = write_mission(tmp / "many.csv", np.arange(200) * 0.1, np.repeat(ms.q_deg[:1], 200, 0),
                         np.repeat(ms.rate_deg_s[:1], 200, 0))
    r = run(many, 2, 1, joints=["J5"], samples=200, step_deg=30, seeds=1, tasks=[])
    print("short rows (J5 with a 30-degree sweep: set B empty):")
    show(r)

    if not a.skip_whole:
        print(f"whole atlas of {CONFIG.name}: {len(ms)} states x 7 joints, 2 workers:")
        r = run(opts.mission, 2, 1)
        show(r)
        df = r["df"]
        print("  status: " + ", ".join(f"{k} {v}" for k, v in df["status"].value_counts().items()))
        print("  mean row time by joint [s]: " + ", ".join(
            f"{j} {v:.2f}" for j, v in df.groupby("failed_joint")["time_s"].mean().items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
