"""The one progress bar: drawn on a terminal (a real pseudo-terminal here), silent in a pipe,
one line per stage, exact counts from many threads."""
import io
import os
import pty
import subprocess
import sys
import threading

import pytest

import freeswing as fs
from freeswing.progress import Progress

Q = ["115.6", "76", "45.6", "105.4", "-76.4", "-82.1", "-176.1"]


def run_lock_angle(stderr_tty: bool):
    return run_cli(["lock-angle", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
                    "--q-deg", *Q, "--step-deg", "30", "--samples", "2000", "--seeds", "1"], stderr_tty)


def run_cli(args, stderr_tty: bool, cwd=None):
    """(exit code, stderr) of `python -m freeswing.cli ARGS`, stderr a pipe or a pseudo-terminal."""
    cmd = [sys.executable, "-m", "freeswing.cli", *args]
    if not stderr_tty:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=cwd)
        return p.returncode, p.stderr
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=slave, cwd=cwd)
    os.close(slave)
    chunks = []
    while True:
        try:
            b = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not b:
            break
        chunks.append(b)
    os.close(master)
    return p.wait(timeout=300), b"".join(chunks).decode()


def test_lock_angle_shows_progress_on_a_terminal_only():
    rc, err = run_lock_angle(stderr_tty=True)
    assert rc == 0, err
    assert "\rlock-angle: " in err and "100.0%" in err and "[" in err
    rc, err = run_lock_angle(stderr_tty=False)
    assert rc == 0 and "lock-angle:" not in err and "\r" not in err


@pytest.mark.slow
def test_map_treat_compare_atlas_show_progress_on_a_terminal_only(tiny_scenario, tmp_path):
    """The other long commands of the list (map, treat, compare, atlas) and `report`: a bar on
    a terminal, nothing in a pipe; the same exit code either way."""
    from freeswing.atlas.mission import write_mission

    robot = str(fs.data_path("robots", "ssrms_bupt.yaml"))
    mission = write_mission(tmp_path / "mission.csv", [0.0], [[float(x) for x in Q]], None)
    commands = {
        "map": lambda k: ["map", "--robot", robot, "--failed-joint", "J2", "--locked-deg", "94", "--q-deg", *Q,
                          "--mode", "monte-carlo", "--cell", "1.0", "--samples", "20000",
                          "--out", str(tmp_path / f"m{k}.npz")],
        "treat": lambda k: ["treat", str(tiny_scenario), "--out", str(tmp_path / f"t{k}"), "--figures", "none"],
        # the report of the run just treated, with its static figures (drawn by a process pool)
        "report": lambda k: ["report", str(tmp_path / f"t{k}"), "--scenario", str(tiny_scenario), "--figures", "png"],
        "compare": lambda k: ["compare", "--map", str(tmp_path / "m0.npz"), "--pair", "4.5", "2.4", "0.3", "2", "4", "2",
                              "--planners", "astar", "astar-ikpi", "--out", str(tmp_path / f"c{k}")],
        "atlas": lambda k: ["atlas", "--robot", robot, "--mission", str(mission), "--joints", "J2", "J5",
                            "--samples", "400", "--step-deg", "30", "--seeds", "1", "--scheduler", "inline",
                            "--no-report", "--out", str(tmp_path / f"a{k}.parquet")],
    }
    for name, args in commands.items():
        rc, err = run_cli(args(0), stderr_tty=True, cwd=tmp_path)
        assert rc in (0, 3), (name, err)  # 3: infeasible rows or paths are results, not failures
        assert f"\r{name}" in err and "%" in err and "[" in err, (name, err)
        rc2, err2 = run_cli(args(1), stderr_tty=False, cwd=tmp_path)
        assert rc2 == rc and f"{name}:" not in err2.replace(f"freeswing {name}:", "") and "\r" not in err2, (name, err2)


def test_one_line_per_stage_and_counted_items():
    s = io.StringIO()
    p = Progress("treat", stream=s, enabled=True, min_interval=0)
    p("lock angle", 0.0)
    p("lock angle", 0.5)
    p("map", 0.25)
    p.update(0, total=3, stage="figures")
    p.advance(note="a.png")
    p.close()
    lines = s.getvalue().split("\n")
    finished = [ln.rsplit("\r", 1)[-1] for ln in lines[:-1]]
    assert [ln.split()[1] for ln in finished] == ["lock", "map", "figures"]
    assert "100.0%" in finished[0] and "100.0%" in finished[1]  # a stage ends full when the next starts
    assert " 1/3 " in finished[2] and finished[2].endswith("a.png\x1b[K") and "33.3%" in finished[2]
    assert lines[-1] == ""


def test_silent_off_a_terminal_and_thread_safe_counts():
    s = io.StringIO()  # not a terminal
    p = Progress("x", total=10, stream=s)
    assert not p.enabled
    p("stage", 0.5)
    p.advance()
    p.close()
    assert s.getvalue() == "" and p.done == 1
    p = Progress("x", total=16_000, stream=io.StringIO(), enabled=True)
    ts = [threading.Thread(target=lambda: [p.advance() for _ in range(2000)]) for _ in range(8)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert p.done == 16_000
