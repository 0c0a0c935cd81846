"""One row of the atlas: joint k fails at state t of the mission. Runs on a Dask worker.

The row is what ``freeswing lock-angle`` and ``freeswing adjust`` give for the same state,
joint, samples and seed: the lock-angle study at the state's end-effector pose, then both
adjustment stages to the study's angle and configuration (with the state's joint rates as the
velocities at failure), then, per task, the DWWIKP map at the angle the joint was braked at and a
path from the task's start to its goal. Every stage is the C++ one, called through the Python API.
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
    """The seed of the row (t_s, joint) of an atlas run with ``seed``: a 63-bit number that depends
    on those three alone (not on the cluster, its size or the order the rows run in). Pass it as
    ``--seed`` to ``freeswing lock-angle`` to reproduce the row."""
    t_bits = struct.unpack("<Q", struct.pack("<d", float(t_s) + 0.0))[0]  # exact, and -0.0 == 0.0
    state = np.random.SeedSequence([int(seed), t_bits, int(joint)]).generate_state(1, np.uint64)[0]
    return int(state >> np.uint64(1))


def robot_payload(path, base_link=None, tip_link=None) -> dict:
    """The robot file's text and, for a URDF tree, the chain's links, shipped to every worker
    (remote workers need not share our files). sha256 identifies the robot: the file's, or the
    file's with the links when they are given."""
    path = Path(path)
    text = path.read_text()
    key = text if base_link is None and tip_link is None else f"{text}\0{base_link or ''}\0{tip_link or ''}"
    return {"text": text, "suffix": path.suffix, "sha256": hashlib.sha256(key.encode()).hexdigest(),
            "name": path.name, "base_link": base_link, "tip_link": tip_link}


def load_robot(payload: dict):
    """The Robot of a payload, loaded once per worker process."""
    from .. import Robot

    sha = payload["sha256"]
    r = _ROBOTS.get(sha)
    if r is None:
        folder = Path(tempfile.gettempdir()) / f"freeswing-atlas-{os.getuid() if hasattr(os, 'getuid') else 0}"
        folder.mkdir(exist_ok=True)
        p = folder / f"{sha[:16]}{payload['suffix']}"
        if not p.exists():
            from ..io import atomic_write

            atomic_write(p, lambda tmp: Path(tmp).write_text(payload["text"]))
        r = _ROBOTS[sha] = Robot.from_file(str(p), base_link=payload.get("base_link"),
                                           tip_link=payload.get("tip_link"))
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


def empty_row(job: dict) -> dict:
    row = {"t_s": job["t_s"], "failed_joint": job["joint_name"], "joint": job["joint"],
           "seed": job["seed"], "status": "error", "message": "",
           "q_deg": list(job["q_deg"]), "rate_deg_s": None if job["rate_deg_s"] is None else list(job["rate_deg_s"]),
           "best_angle_deg": np.nan, "set_a_count": -1, "set_b_count": -1, "set_c_count": -1,
           "volume_m3": np.nan, "volume_std_m3": np.nan, "best_configuration_deg": None,
           "adjust_feasible": None, "locked_at_deg": np.nan, "settle_time_s": np.nan,
           "healthy_time_s": np.nan, "ee_excursion_m": np.nan}
    for t in job["options"]["tasks"]:
        row[f"task_{t['name']}_reachable"] = None
        row[f"task_{t['name']}_path_length_m"] = np.nan
    return row


def _fill(row: dict, robot, job: dict) -> None:
    from .. import InputError
    from ..dwwikp import build_map
    from ..failure_treatment import adjust
    from ..lock_angle import lock_angle_study
    from ..planning import plan

    o = job["options"]
    q = np.radians(np.asarray(job["q_deg"], float))
    dq = None if job["rate_deg_s"] is None else np.radians(np.asarray(job["rate_deg_s"], float))
    j = job["joint"]
    res = lock_angle_study(robot, j, q=q, step_deg=o["step_deg"], range_deg=o["range_deg"],
                           thresholds=o["thresholds"], samples=o["samples"], seeds=o["seeds"],
                           seed=job["seed"], cell=o["cell"])
    row.update(set_a_count=int(res.set_a_count), set_b_count=int(res.set_b_count),
               set_c_count=int(res.set_c_count))
    if not res.ok:
        row.update(status="infeasible", message=f"lock angle: {res.message}")
        return
    best = res.candidates[res.best]
    row.update(best_angle_deg=res.best_angle_deg, volume_m3=float(best.volume),
               volume_std_m3=float(best.volume_std),
               best_configuration_deg=res.best_configuration_deg)
    try:
        adj = adjust(robot, j, q, res.best_angle, o["controller"], omega_n=o["omega_n"], zeta=o["zeta"],
                     friction=o["friction"], final_q=res.best_configuration, gravity=o["gravity"],
                     dt=o["dt"], dq=dq, band_samples=0)
    except InputError as e:
        # The controller refuses this target (no neighbour can drive the joint there, or only by
        # leaving the active joint's limits): a finding about this failure, not a bad input.
        row.update(status="infeasible", adjust_feasible=False, message=f"adjustment: {e}")
        return
    if adj.status == 3 and len(adj.passive.series.t) == 0:
        # No controller reaches the target with any active joint: each one's refusal and closest angle.
        row.update(status="infeasible", adjust_feasible=False, message=adj.message)
        return
    settled, healthy_settled = adj.passive.settled, adj.healthy_done and adj.healthy.settled
    feasible = bool(settled and healthy_settled and adj.status == 0)
    num = lambda x: float(x) if np.isfinite(x) else np.nan  # noqa: E731 - a stage that did not finish
    row.update(adjust_feasible=feasible, locked_at_deg=np.degrees(num(adj.passive.passive_final)),
               settle_time_s=num(adj.passive.passive_settle_time),
               healthy_time_s=num(adj.healthy.settle_time) if adj.healthy_done else np.nan,
               ee_excursion_m=excursion(robot, q, adj))
    if not feasible:
        which = ("the passive joint" if not settled else
                 "the healthy joints" if not healthy_settled else adj.message)
        row.update(status="infeasible", message=f"adjustment: {which} did not settle")
        return
    row.update(status="done")
    if not o["tasks"]:
        return
    branch = o["map_mode"] == "fixed-attitude-branch"
    q_reached = np.asarray(adj.q_final, float)
    vmap = build_map(robot, j, adj.passive.passive_final, q, mode=o["map_mode"], box=o["map_box"],
                     cell=o["map_cell"], samples=o["map_samples"], seed=job["seed"], progress=False,
                     branch_start=q_reached if branch else None)
    p_reached = robot.fk(q_reached)[:3, 3]
    failed = []
    for t in o["tasks"]:
        start = p_reached if t["start"] is None else np.asarray(t["start"], float)
        try:
            p = plan(vmap, start, t["goal"], planner=o["planner"], r=o["r"], u_min=o["u_min"],
                     reduce=o["reduce"], seed=job["seed"])
            found, length, why = bool(p.found), float(p.length_m), "no path above u_min"
        except InputError as e:  # start or goal outside the map, unreachable or below u_min
            found, length, why = False, np.nan, str(e)
        row[f"task_{t['name']}_reachable"] = found
        row[f"task_{t['name']}_path_length_m"] = length if found else np.nan
        if not found:
            failed.append(f"task '{t['name']}': {why}")
    if failed:
        row.update(status="infeasible", message="; ".join(failed))


def compute_row(job: dict) -> dict:
    """The atlas row of one job (see ``run.make_jobs``). Never raises for a finding or a failing
    stage: the row then has status infeasible or error and the message."""
    from .. import set_num_threads

    t0, c0 = time.perf_counter(), time.process_time()
    row = empty_row(job)
    try:
        robot = load_robot(job["robot"])
        set_num_threads(_threads(job))  # per call: OpenMP's thread count is per calling thread
        _fill(row, robot, job)
    except Exception as e:  # noqa: BLE001 - any failure of a stage is this row's result
        row.update(status="error", message=f"{type(e).__name__}: {e}")
    row["worker"] = _worker_address()
    row["time_s"] = time.perf_counter() - t0
    row["cpu_time_s"] = time.process_time() - c0
    return row
