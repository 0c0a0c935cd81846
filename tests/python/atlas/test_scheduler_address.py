"""A wrong --scheduler address: an HTTP server on the port gave "internal
error: MemoryError: Unable to allocate 3.07 EiB" (its reply read as a Dask frame length), a
silent server hung for over 120 s, a refused port took 30 s, and each left OUT/_atlas.json
behind. The address is now checked (TCP connect, then the handshake a Dask listener sends first)
within a few seconds, before anything is written: exit 2 and one clear line, in <= 10 s. And a
Ctrl-C to the process group of a local-cluster run: exit 130, one line, no traceback from any
process (the worker processes start with SIGINT ignored; the client closes them)."""
import http.server
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

import freeswing as fs

pytest.importorskip("distributed")

DEADLINE_S = 10
MISSION = fs.data_path("missions", "paper_task.csv")


def atlas_cli(tmp_path, address, timeout=DEADLINE_S + 5):
    out = tmp_path / "a.parquet"
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "atlas", "--robot", "ssrms_bupt", "--mission",
                        str(MISSION), "--joints", "J2", "--out", str(out), "--no-report", "--scheduler", address],
                       capture_output=True, text=True, timeout=timeout)
    return r, time.perf_counter() - t0, out


def _free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class _Quiet(http.server.BaseHTTPRequestHandler):
    def log_message(self, *a):
        pass


def _http_server():
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Quiet)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    return srv, srv.server_address[1]


@pytest.mark.slow  # waits out the 5 s handshake deadline once, ~11 s wall
def test_http_server_silent_server_and_refused_port(tmp_path):
    srv, http_port = _http_server()
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(8)  # accepts connections (the kernel's backlog), never says a word
    cases = {"http": (f"tcp://127.0.0.1:{http_port}", "not a Dask scheduler"),
             "silent": (f"tcp://127.0.0.1:{silent.getsockname()[1]}", "no Dask handshake within"),
             "refused": (f"tcp://127.0.0.1:{_free_port()}", "connection refused")}
    try:
        for name, (address, words) in cases.items():
            r, wall, out = atlas_cli(tmp_path / name, address)
            assert r.returncode == 2, (name, r.returncode, r.stderr)
            lines = r.stderr.strip().splitlines()
            assert len(lines) == 1 and words in lines[0] and address in lines[0], (name, r.stderr)
            assert "Traceback" not in r.stderr and "internal error" not in r.stderr
            assert wall <= DEADLINE_S, (name, wall)
            assert not (out / "_atlas.json").exists() and not out.exists(), name
    finally:
        srv.shutdown()
        silent.close()


def test_check_scheduler_accepts_a_real_scheduler_and_refuses_bad_addresses():
    """The probe against Dask's own listener (a Scheduler in this process) and malformed input."""
    from distributed import LocalCluster

    from freeswing.atlas.run import check_scheduler

    with LocalCluster(n_workers=0, processes=False, dashboard_address=":0") as cluster:
        check_scheduler(cluster.scheduler_address)  # no exception
    with pytest.raises(ValueError, match="expected tcp://HOST:PORT"):
        check_scheduler("tcp://127.0.0.1:notaport")


@pytest.mark.slow
def test_ctrl_c_to_the_process_group_of_a_local_cluster_run(tmp_path):
    """Ctrl-C printed a traceback from each of the 3 worker processes."""
    out = tmp_path / "c.parquet"
    p = subprocess.Popen([sys.executable, "-m", "freeswing.cli", "atlas", "--robot", "ssrms_bupt", "--mission",
                          str(MISSION), "--out", str(out), "--no-report", "--workers", "2"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        # Wait until both workers have loaded freeswing's _core (the cluster has started and run
        # the client's version probe), then interrupt.
        t_end = time.monotonic() + 120
        while time.monotonic() < t_end and p.poll() is None:
            kids = subprocess.run(["pgrep", "-g", str(p.pid)], capture_output=True, text=True).stdout.split()
            loaded = 0
            for k in kids:
                try:
                    loaded += int(k) != p.pid and "freeswing/_core" in open(f"/proc/{k}/maps").read()
                except OSError:
                    pass
            if loaded >= 2:
                break
            time.sleep(0.5)
        time.sleep(1)
        os.killpg(p.pid, signal.SIGINT)
        t0 = time.perf_counter()
        stdout, stderr = p.communicate(timeout=60)
        wall = time.perf_counter() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130, (p.returncode, stderr)
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    lines = [ln for ln in stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "interrupted" in lines[0], stderr
    assert wall <= DEADLINE_S, wall
