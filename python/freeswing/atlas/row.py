"""One row of the atlas: joint k fails at state t of the mission. Runs on a Dask worker.

The row is the C++ treatment pipeline (``freeswing treat``'s) of the atlas's scenario at the
state, up to the map and every task's path (no trajectory; without tasks, up to the adjustment):
the lock-angle study at the state's end-effector pose, both adjustment stages (with the state's
joint rates as the velocities at failure), the DWWIKP map at the angle the joint was braked at
and a path per task. This module orchestrates nothing: it calls ``_core.treat_atlas_state`` and
copies the typed result into the row.
"""
from __future__ import annotations

import hashlib
import os
import struct
import tempfile
import time
from pathlib import Path

import numpy as np

_ROBOTS: dict = {}


def task_seed(seed: int, t_s: float, joint: int) -> int:
    """The seed of the row (t_s, joint) of an atlas run with ``seed``: a 49-bit number that depends
    on those three alone (not on the cluster, its size or the order the rows run in). Give it as a
    scenario's ``seed`` (at most 1e15) to reproduce the row with ``freeswing treat``."""
    t_bits = struct.unpack("<Q", struct.pack("<d", float(t_s) + 0.0))[0]  # exact, and -0.0 == 0.0
    state = np.random.SeedSequence([int(seed), t_bits, int(joint)]).generate_state(1, np.uint64)[0]
    return int(state >> np.uint64(15))


def robot_payload(path, base_link=None, tip_link=None) -> dict:
    """The robot file's text and, for a URDF tree, the chain's links, shipped to every worker
    (remote workers need not share our files). sha256 identifies the robot: the file's, or the
    file's with the links when they are given."""
    path = Path(path)
    text = path.read_text()
    key = text if base_link is None and tip_link is None else f"{text}\0{base_link or ''}\0{tip_link or ''}"
    return {"text": text, "suffix": path.suffix, "sha256": hashlib.sha256(key.encode()).hexdigest(),
            "name": path.name, "base_link": base_link, "tip_link": tip_link, "path": str(path.resolve())}


def load_robot(payload: dict):
    """(Robot, its file on this worker) of a payload, loaded once per worker process."""
    from .. import Robot

    sha = payload["sha256"]
    r = _ROBOTS.get(sha)
    original = Path(payload.get("path") or "")
    if r is None and original.is_file() and original.read_text() == payload["text"]:
        # The client's own file (a local worker): its meshes resolve beside it.
        r = _ROBOTS[sha] = (Robot.from_file(str(original), base_link=payload.get("base_link"),
                                            tip_link=payload.get("tip_link")), str(original))
    if r is None:  # a remote worker: a copy of the text (meshes referenced relatively are not there)
        folder = Path(tempfile.gettempdir()) / f"freeswing-atlas-{os.getuid() if hasattr(os, 'getuid') else 0}"
        folder.mkdir(exist_ok=True)
        p = folder / f"{sha[:16]}{payload['suffix']}"
        if not p.exists():
            from ..io import atomic_write

            atomic_write(p, lambda tmp: Path(tmp).write_text(payload["text"]))
        r = _ROBOTS[sha] = (Robot.from_file(str(p), base_link=payload.get("base_link"),
                                            tip_link=payload.get("tip_link")), str(p))
    return r


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def _threads(job: dict) -> int:
    """freeswing threads for this task: the share of this host's cores per concurrent task."""
    want = job.get("threads")
    if want:
        return int(want)
    try:
        from distributed import get_worker

        w = get_worker()
        host = w.address.rsplit(":", 1)[0]
        per_host = job.get("threads_by_host") or {}
        if host in per_host:
            return int(per_host[host])
        return max(1, (os.cpu_count() or 1) // max(1, w.state.nthreads))
    except (ImportError, ValueError):
        return 0  # in-process: all cores


def excursion(robot, q, adj) -> float:
    """Largest end-effector distance (m) from its position at failure over both adjustment stages
    (an AdjustmentResult), by FK of the recorded series: stage 1 moves the active and the passive
    joint with the others braked at q; stage 2 moves the healthy joints."""
    s1 = adj.passive.series
    k, a = robot.joint_index(adj.failed_joint), robot.joint_index(adj.active_joint)
    Q1 = np.tile(np.asarray(q, float), (len(s1.t), 1))
    Q1[:, a] = s1.qa
    Q1[:, k] = s1.qp
    P = robot.positions(np.vstack([Q1, np.asarray(adj.healthy.Q, float).reshape(-1, robot.n)]))
    return float(np.max(np.linalg.norm(P - robot.fk(q)[:3, 3], axis=1)))


def band_union_deg(bands: dict) -> list:
    """The union of the healthy joints' bands (``AdjustmentResult.reachable_bands``, rad) as
    flat [lo1, hi1, lo2, hi2, ...] in degrees, sorted and disjoint: the lock angles some healthy
    joint can bring the failed joint to rest at."""
    out: list = []
    for lo, hi in sorted(iv for ivs in bands.values() for iv in ivs):
        if out and lo <= out[-1][1]:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [float(np.degrees(x)) for iv in out for x in iv]


def empty_row(job: dict) -> dict:
    row = {"t_s": job["t_s"], "failed_joint": job["joint_name"], "joint": job["joint"],
           "seed": job["seed"], "status": "error", "message": "",
           "q_deg": list(job["q_deg"]), "rate_deg_s": None if job["rate_deg_s"] is None else list(job["rate_deg_s"]),
           "best_angle_deg": np.nan, "set_a_count": -1, "set_b_count": -1, "set_c_count": -1,
           "volume_m3": np.nan, "volume_std_m3": np.nan, "best_configuration_deg": None,
           "adjust_feasible": None, "locked_at_deg": np.nan, "settle_time_s": np.nan,
           "healthy_time_s": np.nan, "ee_excursion_m": np.nan, "reachable_band_deg": None}
    for t in job["options"]["planning"]["tasks"]:
        row[f"task_{t['name']}_reachable"] = None
        row[f"task_{t['name']}_path_length_m"] = np.nan
    return row


def _fill(row: dict, robot, robot_file: str, job: dict) -> None:
    from .._core import Outcome, Stage, StopAfter, treat_atlas_state
    from ..data import data_dir

    q = np.radians(np.asarray(job["q_deg"], float))
    dq = np.zeros(robot.n) if job["rate_deg_s"] is None else np.radians(np.asarray(job["rate_deg_s"], float))
    R = treat_atlas_state(job["layers"], str(data_dir()), robot_file, job["joint_name"], q, dq, job["seed"],
                          StopAfter.plan)
    lock, adj = R.lock, R.adjustment
    row.update(set_a_count=int(lock.set_a_count), set_b_count=int(lock.set_b_count),
               set_c_count=int(lock.set_c_count))
    row["reachable_band_deg"] = band_union_deg(adj.reachable_bands)
    row.update(status="done" if R.outcome == Outcome.done else "infeasible",
               message=f"lock angle: {R.message}" if R.stage == Stage.lock_angle else R.message)
    if lock.ok:  # the angle the joint is locked at (re-chosen by the adjustment when it had to be)
        best = lock.candidates[lock.best]
        row.update(best_angle_deg=lock.best_angle_deg, volume_m3=float(best.volume),
                   volume_std_m3=float(best.volume_std), best_configuration_deg=lock.best_configuration_deg)
    else:  # the study's choice, which the adjustment could not reach (NaN: the study found none)
        # (rounded to 10 digits as the sweep grid's own values are: docs/lock_angle.md)
        row["best_angle_deg"] = round(float(np.degrees(R.unrestricted_best_angle)), 10)
    if not any(name == "underactuated" for name, _ in R.stage_times):
        return
    ran = len(adj.passive.series.t) > 0  # the controller accepted the target (a refusal: status infeasible)
    settled = ran and adj.passive.settled
    healthy = settled and adj.healthy_done and adj.healthy.settled
    moved_ok = not R.collision.passive_pair and not R.collision.healthy_pair
    feasible = bool(healthy and adj.status == 0 and moved_ok)
    num = lambda x: float(x) if np.isfinite(x) else np.nan  # noqa: E731 - a stage that did not finish
    row["adjust_feasible"] = feasible
    if ran:
        row.update(locked_at_deg=np.degrees(num(adj.passive.passive_final)),
                   settle_time_s=num(adj.passive.passive_settle_time),
                   healthy_time_s=num(adj.healthy.settle_time) if adj.healthy_done else np.nan,
                   ee_excursion_m=excursion(robot, q, adj))
    for t in R.tasks:
        row[f"task_{t.name}_reachable"] = bool(t.ok)
        row[f"task_{t.name}_path_length_m"] = float(t.main.length_m) if t.ok else np.nan


def compute_row(job: dict) -> dict:
    """The atlas row of one job (see ``run.make_jobs``). Never raises for a finding or a failing
    stage: the row then has status infeasible or error and the message."""
    from .. import set_num_threads

    t0, c0 = time.perf_counter(), time.process_time()
    row = empty_row(job)
    try:
        robot, robot_file = load_robot(job["robot"])
        set_num_threads(_threads(job))  # per call: OpenMP's thread count is per calling thread
        _fill(row, robot, robot_file, job)
    except Exception as e:  # noqa: BLE001 - any failure of a stage is this row's result
        row.update(status="error", message=f"{type(e).__name__}: {e}")
    row["worker"] = _worker_address()
    row["time_s"] = time.perf_counter() - t0
    row["cpu_time_s"] = time.process_time() - c0
    return row
