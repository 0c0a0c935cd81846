"""Running an atlas on Dask: one task per (state, failed joint), gathered by the client, written
in atomic Parquet partitions as they come, skipped on a rerun when already written.

Dask does the scheduling and the fault tolerance: a worker that dies mid-task has its tasks
rerun elsewhere (up to ``distributed.scheduler.allowed-failures`` times; then the row is
written with status error and the KilledWorker message).
"""
from __future__ import annotations

import math
import os
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np


def resolve_robot(spec) -> Path:
    """A robot file path, or the name of a packaged robot (``ssrms_bupt``)."""
    from ..data import data_dir

    p = Path(spec)
    if p.is_file():
        return p
    cand = data_dir() / "robots" / f"{spec}.yaml"  # as the scenario reader resolves a name
    if cand.is_file():
        return cand
    raise FileNotFoundError(f"robot: {spec}: no such file, and no packaged robot of that name")


def _joint_list(robot, joints) -> list:
    if joints is None:
        return list(range(1, robot.n + 1))
    out = []
    for j in joints:
        try:
            k = robot.joint_index(int(j) if isinstance(j, str) and j.isdigit() else j) + 1
        except Exception:
            raise ValueError(f"joints: {j!r} is not a joint of robot '{robot.name}' "
                             f"(J1 … J{robot.n} or 1 … {robot.n})") from None
        if k in out:
            raise ValueError(f"joints: J{k} is given twice")
        out.append(k)
    return sorted(out)


def make_jobs(robot, mission, joints, opts, done_keys=()) -> list:
    """The jobs of every (state, joint) not in ``done_keys`` ((t_s, "Jk") pairs), time-major."""
    from .row import task_seed

    done = set(done_keys)
    jobs = []
    for i, t in enumerate(mission.t_s):
        for j in joints:
            name = robot.joint_names[j - 1]
            if (float(t), name) in done:
                continue
            jobs.append({"t_s": float(t), "joint": j, "joint_name": name,
                         "seed": task_seed(opts.seed, t, j), "q_deg": mission.q_deg[i].tolist(),
                         "rate_deg_s": None if mission.rate_deg_s is None else mission.rate_deg_s[i].tolist()})
    return jobs


def _run_job(job: dict, common: dict) -> dict:
    from .row import compute_row

    return compute_row({**job, **common})


def _identity(x):
    return x


def _probe() -> dict:
    import freeswing

    return {"version": freeswing.__version__, "cpus": os.cpu_count() or 1}


HANDSHAKE_S = 5.0  # deadline to reach a --scheduler address and read its Dask handshake


def check_scheduler(address, deadline_s: float = HANDSHAKE_S) -> None:
    """ValueError unless a Dask scheduler answers at ``address`` within ``deadline_s``: the TCP
    connection, then (tcp://) the handshake a Dask listener sends first on every connection (an
    8-byte frame length and a small msgpack message). Dask's own client waits 30 s for a refused
    port, for ever on a silent server, and takes an HTTP server's reply for a 3 EiB frame."""
    import socket
    import struct

    addr = str(address)
    scheme, _, rest = addr.rpartition("://")
    scheme = scheme or "tcp"
    if scheme not in ("tcp", "tls", "ws", "wss"):
        return  # inproc://, ucx://: no socket to probe here
    hostport = rest.split("/", 1)[0]
    host, sep, port = hostport.rpartition(":")
    if not sep:
        host, port = hostport, "8786"
    host = host.strip("[]") or "127.0.0.1"
    try:
        port_n = int(port)
        if not 0 < port_n < 65536:
            raise ValueError
    except ValueError:
        raise ValueError(f"scheduler: {addr}: expected tcp://HOST:PORT") from None
    t_end = time.monotonic() + deadline_s
    try:
        sock = socket.create_connection((host, port_n), timeout=deadline_s)
    except ConnectionRefusedError:
        raise ValueError(f"scheduler: {addr}: connection refused (no Dask scheduler listens there)") from None
    except (socket.timeout, TimeoutError):
        raise ValueError(f"scheduler: {addr}: no answer to the connection within {deadline_s:g} s") from None
    except OSError as e:
        raise ValueError(f"scheduler: {addr}: cannot connect ({e.strerror or e})") from None
    with sock:
        if scheme != "tcp":
            return  # TLS / websockets: the handshake is Dask's, under its own deadline
        head = b""
        try:
            while len(head) < 8:
                sock.settimeout(max(0.01, t_end - time.monotonic()))
                chunk = sock.recv(8 - len(head))
                if not chunk:
                    raise ValueError(f"scheduler: {addr}: the server closed the connection without a Dask "
                                     "handshake (not a Dask scheduler)")
                head += chunk
        except (socket.timeout, TimeoutError):
            raise ValueError(f"scheduler: {addr}: no Dask handshake within {deadline_s:g} s (a server listens "
                             "there, but it is not a Dask scheduler)") from None
        except OSError as e:
            raise ValueError(f"scheduler: {addr}: the connection failed ({e.strerror or e})") from None
    (nbytes,) = struct.unpack("<Q", head)
    if not 0 < nbytes <= 1 << 20:
        raise ValueError(f"scheduler: {addr}: the server's first bytes {head!r} are not a Dask handshake "
                         "(not a Dask scheduler)")


@contextmanager
def _no_sigint():
    """SIGINT ignored while the local cluster's processes start: they inherit the ignored signal
    (Python then installs no KeyboardInterrupt handler), so a Ctrl-C to the process group reaches
    only this process, which closes the cluster, instead of printing a traceback per worker.
    The price: a Ctrl-C during the cluster's start (a few seconds) is ignored. (Blocking it
    instead does not reach the workers, which are spawned from Dask's threads.)"""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, handler)


def local_cluster(workers=None):
    """A Dask LocalCluster of ``workers`` processes (default: one per core), one task at a time
    each, whose workers import this very freeswing and use their share of the cores (OpenMP:
    cores / workers threads), without Dask's profiler."""
    import logging

    from distributed import LocalCluster

    import freeswing

    cpus = os.cpu_count() or 1
    n = int(workers) if workers else cpus
    if n < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    import dask

    here = str(Path(freeswing.__file__).resolve().parent.parent)
    env = {"PYTHONPATH": os.pathsep.join(x for x in (here, os.environ.get("PYTHONPATH")) if x),
           "OMP_NUM_THREADS": str(max(1, cpus // n))}
    # No statistical profiler in the workers: it samples every thread's stack every 10 ms, and
    # its CPU (measured: +17 % on rows of ~3 s) comes out of the rows' cores. The nannies keep
    # this configuration for the workers they restart.
    with dask.config.set({"distributed.worker.profile.enabled": False}), _no_sigint():
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                            silence_logs=logging.ERROR, env=env)


@contextmanager
def _client(scheduler, workers):
    """(client, threads_by_host): a LocalCluster of processes by default, or the cluster at
    ``scheduler`` (an address or a distributed.Client)."""
    from distributed import Client

    import freeswing

    cluster = None
    own = True
    if scheduler is None:
        cluster = local_cluster(workers)
        client = Client(cluster)
    elif isinstance(scheduler, Client):
        client, own = scheduler, False
    else:
        check_scheduler(scheduler)
        try:
            client = Client(str(scheduler), timeout=10)
        except Exception as e:  # noqa: BLE001 - whatever Dask raises for a bad peer is a bad address
            raise ValueError(f"scheduler: cannot connect to {scheduler} ({type(e).__name__}: {e})") from None
    try:
        if scheduler is not None:
            try:
                client.wait_for_workers(1, timeout=60)
            except TimeoutError:
                raise ValueError(f"scheduler: no worker joined {client.scheduler.address} within 60 s") from None
        try:
            probes = client.run(_probe)
        except Exception as e:  # noqa: BLE001 - a worker without freeswing fails to unpickle _probe
            raise ValueError(f"scheduler: a worker cannot run freeswing ({type(e).__name__}: {e})") from None
        for addr, p in probes.items():
            if p["version"] != freeswing.__version__:
                raise ValueError(f"scheduler: worker {addr} runs freeswing {p['version']}, "
                                 f"this client {freeswing.__version__}")
        info = _workers(client)
        per_host: dict = {}
        for addr, w in info.items():
            host = addr.rsplit(":", 1)[0]
            cpus = probes.get(addr, {}).get("cpus", 1)
            tot, c = per_host.get(host, (0, cpus))
            per_host[host] = (tot + int(w.get("nthreads", 1)), max(c, cpus))
        threads_by_host = {h: max(1, c // max(1, t)) for h, (t, c) in per_host.items()}
        yield client, threads_by_host
    finally:
        if own:
            import logging
            import sys

            # Interrupted (Ctrl-C): the scheduler's complaints about the client it can no longer
            # reach while everything shuts down are not the user's business; one line is.
            quiet = sys.exc_info()[0] is not None
            if quiet:
                logging.disable(logging.CRITICAL)
            try:
                client.close()
                if cluster is not None:
                    cluster.close()
            finally:
                if quiet:
                    logging.disable(logging.NOTSET)


def _workers(client) -> dict:
    """address → worker info of every worker (recent Dask lists only 5 unless asked)."""
    import inspect

    if "n_workers" in inspect.signature(client.scheduler_info).parameters:
        return client.scheduler_info(n_workers=-1)["workers"]
    return client.scheduler_info()["workers"]


class _Writer:
    """Takes the rows as they come: buffers them, writes a partition every ``flush_rows`` rows or
    ``flush_s`` seconds (and on close), and moves the progress bar."""

    def __init__(self, store, stats, bar, total, flush_rows, flush_s):
        self.store, self.stats, self.bar, self.total = store, stats, bar, total
        self.flush_rows, self.flush_s = max(1, int(flush_rows)), float(flush_s)
        self.buffer: list = []
        self.last = time.perf_counter()
        self._show()

    def _show(self) -> None:
        done = self.stats["skipped"] + self.stats["computed"]
        if not self.bar:
            return
        if hasattr(self.bar, "update"):  # freeswing.progress.Progress: rows done / total
            self.bar.update(done, self.total, stage="rows")
        else:
            self.bar("rows", done / self.total if self.total else 1.0)

    def take(self, row) -> None:
        self.buffer.append(row)
        self.stats["computed"] += 1
        if len(self.buffer) >= self.flush_rows or time.perf_counter() - self.last >= self.flush_s:
            self.flush()
        self._show()

    def flush(self) -> None:
        if self.buffer:
            self.store.write(self.buffer)
            self.stats["partitions"] += 1
        self.buffer, self.last = [], time.perf_counter()

    def close(self) -> None:
        self.flush()
        if self.bar and hasattr(self.bar, "close"):
            self.bar.close()


def _run_inline(jobs, common, writer, stats) -> None:
    from .row import compute_row

    stats["workers"] = 1
    t = time.perf_counter()
    for job in jobs:
        writer.take(compute_row({**job, **common}))
    stats["compute_s"] = time.perf_counter() - t


def _run_dask(jobs, common, writer, stats, scheduler, workers, run_id) -> None:
    from distributed import as_completed

    from .row import empty_row

    with _client(scheduler, workers) as (client, threads_by_host):
        stats["workers"] = len(_workers(client))
        t = time.perf_counter()
        common = {**common, "threads_by_host": threads_by_host}
        # The shared part travels once, as a task (recomputed if the worker holding it dies).
        cf = client.submit(_identity, common, key=f"atlas-common-{run_id}", pure=False)
        by_key, futures = {}, []
        for job in jobs:
            f = client.submit(_run_job, job, cf, key=f"atlas-row-{run_id}-{job['joint']}-{job['t_s']!r}",
                              pure=False)
            by_key[f.key] = job
            futures.append(f)
        try:
            for f in as_completed(futures):
                try:
                    row = f.result()
                except Exception as e:  # noqa: BLE001 - KilledWorker once allowed-failures is spent
                    row = empty_row({**by_key[f.key], **common})
                    row.update(status="error", message=f"{type(e).__name__}: {e}", worker="",
                               time_s=math.nan, cpu_time_s=math.nan)
                f.release()
                writer.take(row)
        finally:
            client.cancel(futures)
        stats["compute_s"] = time.perf_counter() - t


def atlas(config=None, *, robot=None, mission=None, joints=None, samples=None, seed=None,
          tasks=None, out=None, scheduler=None, workers=None, threads=None, progress=None,
          retry_errors=False, flush_rows=100, flush_s=30.0, report=None, figures="both", **options):
    """The fault-tolerance atlas of a mission: for every state of ``mission`` and every failed
    joint of ``joints`` (default all), the lock-angle study, the adjustment and the tasks.
    Returns a pandas DataFrame, one row per (t_s, failed_joint), time-major.

    config: an atlas YAML file (see freeswing.atlas.options; keyword arguments override it), or
        an AtlasOptions (then used as it is).
    robot: a .yaml/.urdf file or a packaged robot's name (a URDF tree's chain: the keyword
        options base_link, tip_link). mission: CSV (t_s, J1_deg … Jn_deg,
        optional J1_rate_deg_s …). samples, seed: as for ``freeswing lock-angle``; each row is
        seeded by (seed, t_s, joint) alone (its ``seed`` column).
    tasks: a tasks YAML file or a list of {name, goal, start}: per task, whether a path still
        exists and its length.
    out: the Parquet folder (resumable: rows already there are skipped); None = a temporary one.
    scheduler: None = a LocalCluster of ``workers`` processes (default: one per core), or the
        address of a Dask scheduler (tcp://host:8786), or a distributed.Client; "inline" = in
        this process without Dask (debugging).
    threads: freeswing threads per task (default: the host's cores / its concurrent tasks).
    progress: None = a bar on a terminal, False = silent, or callable(stage, fraction).
    retry_errors: recompute rows written with status error.
    flush_rows, flush_s: write a partition every so many rows or seconds.
    report: a folder for the heat maps and report.html (None = none); figures: html (the maps
        interactive in the page), png, both (default) or none (the page with the numbers only).
    Other keyword arguments: any field of AtlasOptions (step_deg, seeds, cell, thresholds,
    controller, map_mode, u_min, ...).
    """
    import copy
    import tempfile

    from .. import Robot
    from .mission import read_mission
    from .options import AtlasOptions, resolve_options
    from .row import robot_payload
    from .store import FORMAT, AtlasStore

    if isinstance(config, AtlasOptions):
        opts = copy.deepcopy(config)
    else:
        opts = resolve_options(config, tasks, robot=None if robot is None else str(robot),
                               mission=None if mission is None else str(mission), joints=joints,
                               samples=samples, seed=seed, out=None if out is None else str(out), **options)
    if isinstance(scheduler, (str, os.PathLike)) and str(scheduler) != "inline":
        check_scheduler(scheduler)  # before anything is written (OUT/_atlas.json)
    robot_path = resolve_robot(opts.robot)
    payload = robot_payload(robot_path, opts.base_link, opts.tip_link)
    rob = Robot.from_file(str(robot_path), base_link=opts.base_link, tip_link=opts.tip_link)
    ms = read_mission(opts.mission, rob)
    jl = _joint_list(rob, opts.joints)
    tmp = None
    if opts.out is None:
        tmp = tempfile.TemporaryDirectory(prefix="freeswing-atlas-")
        opts.out = str(Path(tmp.name) / "atlas.parquet")
    meta = {"format": FORMAT, "robot": rob.name, "robot_file": payload["name"],
            "robot_sha256": payload["sha256"], "row_options": opts.row_options()}
    store = AtlasStore(opts.out, meta)
    old = store.read()
    _check_states(old, ms, rob, opts.out)
    keep = old if not retry_errors else old[old["status"] != "error"]
    jobs = make_jobs(rob, ms, jl, opts, zip(keep["t_s"].astype(float), keep["failed_joint"]))
    _check_inputs(opts, rob, ms, jl, robot_path)
    total = len(ms) * len(jl)
    skipped = total - len(jobs)
    if progress is None:
        from ..progress import Progress

        bar = Progress("atlas")
    else:
        bar = progress or None
    common = {"robot": payload, "layers": opts.layers, "options": opts.row_options(), "threads": threads}
    stats = {"rows": total, "computed": 0, "skipped": skipped, "partitions": 0, "workers": 0}
    store.open()
    writer = _Writer(store, stats, bar, total, flush_rows, flush_s)
    t0 = time.perf_counter()
    try:
        if jobs and scheduler == "inline":
            _run_inline(jobs, common, writer, stats)
        elif jobs:
            _run_dask(jobs, common, writer, stats, scheduler, workers, store.run_id)
    finally:
        writer.close()
    stats["wall_s"] = time.perf_counter() - t0
    stats.setdefault("compute_s", stats["wall_s"])
    df = store.read()
    wanted = {(float(t), rob.joint_names[j - 1]) for t in ms.t_s for j in jl}
    df = df[[(float(t), n) in wanted for t, n in zip(df["t_s"], df["failed_joint"])]]
    df = df.sort_values(["t_s", "joint"], kind="stable").reset_index(drop=True)
    df.attrs["atlas"] = {**stats, "out": opts.out, "robot": rob.name,
                         "tasks": [t["name"] for t in opts.tasks], "joints": [rob.joint_names[j - 1] for j in jl]}
    if report:
        from .report import write_report

        write_report(df, report, df.attrs["atlas"], opts, figures)
    if tmp is not None:
        tmp.cleanup()
    return df


def _check_inputs(opts, robot, ms, joints, robot_path) -> None:
    """Bad input is refused here, before any row (InputError naming the file and the field): the
    treatment's own checks (the robot's shapes and meshes, the obstacles, the dynamics model, the
    map's size) for each joint at the mission's first state."""
    from .._core import check_atlas_state
    from ..data import data_dir

    q = np.radians(ms.q_deg[0])
    dq = np.zeros(robot.n) if ms.rate_deg_s is None else np.radians(ms.rate_deg_s[0])
    for j in joints:
        check_atlas_state(opts.layers, str(data_dir()), str(robot_path), robot.joint_names[j - 1], q, dq, opts.seed)


def _check_states(old, ms, robot, out) -> None:
    """Rows already written must be of the mission's states (same angles and rates)."""
    if not len(old):
        return
    idx = {float(t): i for i, t in enumerate(ms.t_s)}
    for t, name, q, rate in zip(old["t_s"], old["failed_joint"], old["q_deg"], old["rate_deg_s"]):
        i = idx.get(float(t))
        if i is None:
            continue
        same_q = np.array_equal(np.asarray(q, float), ms.q_deg[i])
        mine = None if ms.rate_deg_s is None else ms.rate_deg_s[i]
        same_rate = (rate is None and mine is None) or (
            rate is not None and mine is not None and np.array_equal(np.asarray(rate, float), mine))
        if not (same_q and same_rate):
            raise ValueError(f"out: {out} has a row at t_s = {t:g} s ({name}) for another state than "
                             f"the mission's {ms.path}; give another --out")
