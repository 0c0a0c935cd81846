"""The static PNG figures of a run (the paper's Figs. 3–10 and the trajectories) as jobs that
render in a process pool while the main process builds the interactive page.

A job is plain data (a module-level figure function, which travels to a worker by reference, and
picklable arguments); each worker imports matplotlib once and writes its files through the same
atomic writer as everything else.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import sys
import warnings
from typing import Any, Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Job:
    section: str          # report section (see interactive.Interactive.section)
    files: list           # [(caption, file name relative to the folder)]
    func: Callable        # a figure function below, called as func(folder, **kwargs)
    kwargs: dict = field(default_factory=dict)
    cost: float = 1.0     # rough relative cost: the pool starts the dearest first


def run_job(folder: str, job: Job) -> list:
    from ..plots.mpl import fast_rc

    with fast_rc():
        job.func(folder, **job.kwargs)
    return job.files


# -- the figure functions (called in the workers) ---------------------------------------------
# A job carries the run as summary.json's text (plain, picklable); each worker reads it back
# into a TreatmentResult once (the C++ reader, fs.read_summary) and draws from its fields.
_read_back: dict = {}


def run_of(summary: str):
    """The TreatmentResult of summary.json's text (read once per process)."""
    if _read_back.get("text") is not summary:
        from .. import _core

        _read_back.update(text=summary, result=_core.parse_summary(summary).result)
    return _read_back["result"]


def lock_angle_png(folder, summary: str, name: str) -> None:
    from ..lock_angle import plot_lock_angle

    r = run_of(summary)
    plot_lock_angle(r.lock, os.path.join(folder, name), r.robot_name)


def lock_pareto_png(folder, summary: str, name: str) -> None:
    from ..plots.lock_angle import plot_lock_pareto

    r = run_of(summary)
    plot_lock_pareto(r.lock, os.path.join(folder, name), r.robot_name)


def adjustment_png(folder, summary: str, series: dict, robot: tuple, name: str) -> None:
    from .. import _core
    from ..plots.dynamics import plot_adjustment

    plot_adjustment(os.path.join(folder, name), run_of(summary).adjustment, series["stage1"], series["stage2"],
                    _core.Robot.from_file(*robot), series["passive_excursion"])


def workspace_png(folder, points, title: str, name: str, obstacles=None) -> None:
    from ..plots.dwwikp import plot_workspace_points

    plot_workspace_points(points, title, os.path.join(folder, name), obstacles=obstacles)


def sections_png(folder, vmap, point, name: str, obstacles=None) -> None:
    from ..plots.dwwikp import plot_sections

    plot_sections(vmap, os.path.join(folder, name), point=point, obstacles=obstacles)


def planning_png(folder, vmap, subdir: str, start, goal, results: dict, r: float, u_min: float,
                 obstacles=None) -> None:
    from ..plots.planning import paper_figures

    paper_figures(os.path.join(folder, subdir), vmap, start, goal, results, r, u_min, obstacles=obstacles)


def trajectory_png(folder, tr: dict, summary: str, task: int, name: str) -> None:
    from ..plots.trajectory import plot_trajectory

    plot_trajectory(tr, run_of(summary).tasks[task].trajectory, os.path.join(folder, name))


# -- the jobs of a run -------------------------------------------------------------------------
def _adjust_series(d) -> dict | None:
    from .page import has_adjustment

    p1, p2 = d.series.get("adjust_passive.csv"), d.series.get("adjust_healthy.csv")
    if not has_adjustment(d.result) or p1 is None or p2 is None:
        return None
    n = d.robot.n
    return {"stage1": {"t": p1["t_s"], "qa": np.radians(p1["active_deg"]), "qp": np.radians(p1["passive_deg"])},
            "stage2": {"t": p2["t_s"], "Q": np.radians(np.column_stack([p2[f"J{i + 1}_deg"] for i in range(n)])),
                       "excursion": p2.get("ee_excursion_m")},
            "passive_excursion": p1.get("ee_excursion_m")}


def static_jobs(d) -> list:
    from ..io import as_read_back

    r = d.result
    L = r.lock
    summary = r.summary_json()  # what the workers read the run from
    jobs = []
    if len(L.candidates):
        jobs.append(Job("lock", [("Fig. 3 — degraded-workspace volume against the locked angle (spread over seeds)",
                                  "fig3_lock_angle.png")], lock_angle_png,
                        {"summary": summary, "name": "fig3_lock_angle.png"}, 1))
    if L.ok:
        jobs.append(Job("lock", [("The choice's trade-off: the configurations at the tied angles by joint motion "
                                  "against IKPI and volume, the Pareto set filled, the chosen one starred",
                                  "lock_pareto.png")], lock_pareto_png,
                        {"summary": summary, "name": "lock_pareto.png"}, 1))
    series = _adjust_series(d)
    if series is not None:
        jobs.append(Job("adjust", [("Figs. 4–5 — underactuated adjustment (active and passive joint), the "
                                    "healthy-joint stage, and the end-effector's distance from its pose at "
                                    "failure over both", "fig4_5_adjustment.png")], adjustment_png,
                        {"summary": summary, "series": series, "robot": d.robot_spec, "name": "fig4_5_adjustment.png"}, 1))
    vmap = d.vmap
    if vmap is not None:
        from ..voxelmap import VoxelMap

        keep = ("ikpi", "manipulability", "condition_number", "min_singular_value")
        small = VoxelMap(origin=vmap.origin, cell=vmap.cell,
                         layers={k: vmap.layers[k] for k in keep if k in vmap.layers}, meta=dict(vmap.meta))
        from ..plots.dwwikp import workspace_samples

        P, title = workspace_samples(d.robot, r.failed_joint, float(np.radians(L.grid_deg(r.lock_angle))))
        jobs.append(Job("map", [("Fig. 6 — degraded workspace: end-effector point cloud and envelope",
                                 "fig6_workspace.png")], workspace_png,
                        {"points": P, "title": title, "name": "fig6_workspace.png", "obstacles": d.obstacles}, 3))
        point = as_read_back(np.asarray(r.pose_at_failure)[:3, 3])
        jobs.append(Job("map", [("Fig. 7 — map sections through the pose at failure, coloured by each index and "
                                 "by IKPI", "fig7_sections.png")], sections_png,
                        {"vmap": small, "point": point, "name": "fig7_sections.png", "obstacles": d.obstacles}, 4))
        for t in r.tasks:
            if not t.main.found:
                continue
            sub = f"task_{t.name}"
            results = {k: w for k, (w, _) in d.task_paths(t).items() if k != "straight line"}
            files = [(f"Task {t.name}: {stem.replace('_', ' ')}", f"{sub}/{stem}.png")
                     for stem in ("fig8_straight_line", "fig9_paths", "fig10_ikpi_profile")]
            jobs.append(Job(f"task:{t.name}", files, planning_png,
                            {"vmap": small, "subdir": sub, "start": as_read_back(t.start), "goal": as_read_back(t.goal),
                             "results": results, "r": as_read_back(r.planning_r), "u_min": as_read_back(r.u_min),
                             "obstacles": d.obstacles}, 3))
    for i, t in enumerate(r.tasks):
        tr = d.trajectory(t.name)
        if tr is not None and len(tr["t_s"]) > 1 and t.trajectory.ok:
            name = f"task_{t.name}/trajectory.png"
            jobs.append(Job(f"task:{t.name}", [(f"Task {t.name}: joint trajectory of the locked arm", name)],
                            trajectory_png, {"tr": tr, "summary": summary, "task": i, "name": name}, 1))
    return jobs


# -- the pool ----------------------------------------------------------------------------------
def default_workers(n_jobs: int) -> int:
    env = os.environ.get("FREESWING_FIGURE_WORKERS")
    if env is not None:
        try:
            return max(0, int(env))
        except ValueError:
            raise ValueError(f"FREESWING_FIGURE_WORKERS: expected a number of processes, got {env!r}") from None
    return min(n_jobs, os.cpu_count() or 1, 4)


def _warm_matplotlib(with_scipy: bool = True) -> None:
    """Import what the figures use (matplotlib with its 3-D axes, the figure modules and, with
    ``with_scipy``, scipy.spatial for the one job that needs it) and draw one small figure with the
    kinds of artists they draw, so that forked workers start with the modules, rc parameters,
    font and mathtext caches loaded (about half a second of CPU, otherwise paid by each worker)."""
    import io

    import mpl_toolkits.mplot3d  # noqa: F401

    if with_scipy:
        import scipy.spatial  # noqa: F401

    from .. import lock_angle  # noqa: F401
    from ..plots import collision, dwwikp, dynamics, lock_angle as _la, planning, trajectory  # noqa: F401
    from ..plots.mpl import figure

    fig = figure(figsize=(2, 1))
    ax = fig.add_subplot(121)
    im = ax.imshow([[1.0, 10.0]], norm="log")
    ax.set_title("warm-up $x$", fontsize=10)
    ax.plot([0, 1], [0, 1], label="a")
    ax.legend(fontsize=7)
    fig.colorbar(im, ax=ax)
    ax3 = fig.add_subplot(122, projection="3d")
    ax3.scatter([0, 1], [0, 1], [0, 1], c=[0, 1], s=1, depthshade=False)
    fig.savefig(io.BytesIO(), format="png", dpi=20)


_warming: dict[str, Any] = {"thread": None, "done": False, "cpu_s": 0.0}


def warm_up_in_background() -> None:
    """Start the warm-up of the PNG figures (see _warm_matplotlib) in a thread of this process,
    so that it overlaps work that releases the GIL (the C++ pipeline of a treatment). The pool
    joins it before it forks its workers."""
    import threading

    if _warming["done"] or _warming["thread"] is not None:
        return

    def warm():
        import time

        t0 = time.thread_time()
        try:
            _warm_matplotlib()
        except Exception:  # noqa: BLE001 - the pool warms again in the foreground (and reports)
            return
        finally:
            _warming["cpu_s"] += time.thread_time() - t0  # the figures' share of the pipeline's CPU time
        _warming["done"] = True

    thread = threading.Thread(target=warm, name="freeswing-figures-warm-up", daemon=True)
    _warming["thread"] = thread
    thread.start()


def _settle_warm_up(fork: bool) -> None:
    """Wait for the background warm-up (matplotlib is not thread-safe: nothing draws beside
    it); before a fork, warm up here if it did not run."""
    t = _warming["thread"]
    if t is not None:
        t.join()
        _warming["thread"] = None
    if fork and not _warming["done"]:
        # in the foreground: scipy is left to the worker that needs it (in parallel)
        _warm_matplotlib(with_scipy=False)
        _warming["done"] = True


def _context():
    """fork on Linux: the workers inherit the warmed matplotlib and never re-run the caller's
    __main__ (no `if __name__ == "__main__"` needed in scripts). It is safe here because the
    jobs run no OpenMP code (the one job that needs the C++ samplers gets its samples from the
    parent). Elsewhere spawn."""
    if sys.platform.startswith("linux") and "fork" in mp.get_all_start_methods():
        return mp.get_context("fork")
    return mp.get_context("spawn")


class _Claims:
    """Which jobs are taken, shared by the calling process and the workers: the workers claim
    from the front of the list (the dearest), the calling process from the back, under one
    lock, at the moment each starts a job (nothing is reserved ahead, so they meet in the
    middle whatever each job costs)."""

    def __init__(self, ctx, n: int):
        self.bounds = ctx.Array("l", [0, n])  # [next from the front, end of the unclaimed]

    def front(self) -> int | None:
        with self.bounds.get_lock():
            lo, hi = self.bounds[0], self.bounds[1]
            if lo >= hi:
                return None
            self.bounds[0] = lo + 1
            return lo

    def back(self) -> int | None:
        with self.bounds.get_lock():
            lo, hi = self.bounds[0], self.bounds[1]
            if lo >= hi:
                return None
            self.bounds[1] = hi - 1
            return hi - 1


_worker_claims: dict[str, Any] = {}


def _init_worker(claims: "_Claims", folder: str, jobs: list) -> None:
    _worker_claims.update(claims=claims, folder=folder, jobs=jobs)


def _run_claimed() -> tuple | None:
    """In a worker: the next unclaimed job from the front, (index, files), or None."""
    i = _worker_claims["claims"].front()
    if i is None:
        return None
    return i, run_job(_worker_claims["folder"], _worker_claims["jobs"][i])


class StaticRender:
    """Starts the jobs and collects their files with ``wait``. With ``workers`` = N > 1 the
    calling process is one of the N renderers: N - 1 forked processes take the jobs from the
    dearest down while ``wait`` draws from the cheapest up in this process, until they meet (a
    forked worker pays for its copies of the parent's pages and for cold caches: on a 2-core
    machine one fork, not two). If the pool breaks (a worker killed, no processes allowed) the
    jobs left run in this process, with a note on stderr."""

    def __init__(self, folder, jobs: list, workers: int | None = None):
        self.given = list(jobs)  # page order
        self.folder, self.jobs = str(folder), sorted(jobs, key=lambda j: -j.cost)
        self.workers = default_workers(len(jobs)) if workers is None else workers
        self._pool, self._futures, self._claims = None, [], None
        pooled = self.workers > 1 and len(self.jobs) > 1
        if not pooled:
            _settle_warm_up(fork=False)
        else:
            import gc

            ctx = _context()
            fork = ctx.get_start_method() == "fork"
            _settle_warm_up(fork=fork)
            with warnings.catch_warnings():
                # Python >= 3.12 warns when forking with threads alive (here OpenMP's idle
                # workers); the children never enter OpenMP (see _context).
                warnings.filterwarnings("ignore", message=r".*use of fork\(\) may lead to deadlocks",
                                        category=DeprecationWarning)
                if fork:
                    gc.freeze()  # the children's collector leaves the parent's objects (and pages) alone
                try:
                    self._claims = _Claims(ctx, len(self.jobs))
                    self._pool = ProcessPoolExecutor(min(self.workers, len(self.jobs)) - 1, mp_context=ctx,
                                                     initializer=_init_worker,
                                                     initargs=(self._claims, self.folder, self.jobs))
                    self._futures = [self._pool.submit(_run_claimed) for _ in self.jobs]
                except (OSError, RuntimeError) as e:  # no processes here: render in this one
                    print(f"freeswing: figures drawn in one process ({e})", file=sys.stderr)
                    self.close()
                finally:
                    if fork:
                        gc.unfreeze()

    def close(self):
        """Stop the pool (jobs not started are dropped)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool, self._futures, self._claims = None, [], None

    def wait(self, progress=None) -> dict:
        """section → [(caption, file)] of every figure written, in job order per section."""
        done = {}

        def finished(j, files):
            done[id(j)] = files
            if progress:
                progress.advance(stage="figures (png)", note=j.files[0][1])

        if progress:
            progress.update(0, total=len(self.jobs), stage="figures (png)")
        try:
            if self._pool is not None and self._claims is not None:
                while (i := self._claims.back()) is not None:
                    finished(self.jobs[i], run_job(self.folder, self.jobs[i]))
                try:
                    for f in as_completed(self._futures):
                        if (r := f.result()) is not None:
                            finished(self.jobs[r[0]], r[1])
                except BrokenProcessPool as e:
                    print(f"freeswing: the figure processes stopped ({e}); drawing the rest here", file=sys.stderr)
            for j in self.jobs:
                if id(j) not in done:
                    finished(j, run_job(self.folder, j))
        finally:
            self.close()
        out: dict = {}
        for j in self.given:
            out.setdefault(j.section, []).extend(done[id(j)])
        return out
