"""The one progress bar: drawn on a terminal (a real pseudo-terminal here), silent in a pipe,
one line per stage, exact counts from many threads."""
import io
import os
import pty
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

import freeswing as fs
from freeswing.progress import Progress

Q = ["115.6", "76", "45.6", "105.4", "-76.4", "-82.1", "-176.1"]


def run_lock_angle(stderr_tty: bool):
    return run_cli(["lock-angle", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
                    "--q-deg", *Q, "--step-deg", "30", "--samples", "2000", "--seeds", "1"], stderr_tty)


def run_cli(args, stderr_tty: bool, cwd=None, python=("-m", "freeswing.cli")):
    """(exit code, stderr) of `python -m freeswing.cli ARGS`, stderr a pipe or a pseudo-terminal."""
    cmd = [sys.executable, *python, *args]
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


# `freeswing demo` treats the packaged paper scenario (seconds); here it is pointed at a smaller
# one (data_path answers for scenarios/paper_j2.yaml with it) to test the command's own bar.
DEMO_ON = """import sys
import freeswing
from freeswing.cli import main
scenario, real = sys.argv[1], freeswing.data_path
freeswing.data_path = lambda *p: scenario if p == ("scenarios", "paper_j2.yaml") else real(*p)
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.slow  # six command-line runs (3.3 s of CPU); the default tier keeps the bar's own tests
def test_demo_plan_adjust_show_progress_on_a_terminal_only(smaller_scenario, tmp_path):
    """demo (on the smaller scenario), plan (a synthetic map) and adjust: a bar on a terminal,
    nothing in a pipe; the same exit code either way."""
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "planning"))
    from plan_maps import SHELL_GOAL, SHELL_START, shell_map

    shell_map(cell=1.0).save(tmp_path / "shell.npz")
    robot = str(fs.data_path("robots", "ssrms_bupt.yaml"))
    commands = {
        "demo": (lambda k: [str(smaller_scenario), "demo", "--out", str(tmp_path / f"d{k}"), "--figures", "none"],
                 ("-c", DEMO_ON)),
        "plan": (lambda k: ["plan", "--map", str(tmp_path / "shell.npz"), "--start", *map(str, SHELL_START),
                            "--goal", *map(str, SHELL_GOAL)], ("-m", "freeswing.cli")),
        "adjust": (lambda k: ["adjust", "--robot", robot, "--failed-joint", "J2", "--q-deg", *Q,
                              "--dq-deg-s", "0", "4", "0", "0", "0", "0", "0", "--target-deg", "94", "--dt", "0.01"],
                   ("-m", "freeswing.cli")),
    }
    for name, (args, python) in commands.items():
        with ThreadPoolExecutor(2) as ex:  # the terminal and the pipe run side by side (2 cores)
            tty = ex.submit(run_cli, args(0), True, tmp_path, python)
            pipe = ex.submit(run_cli, args(1), False, tmp_path, python)
            (rc, err), (rc2, err2) = tty.result(), pipe.result()
        assert rc == 0, (name, err)
        assert f"\r{name}: " in err and "100.0%" in err and "[" in err, (name, err)
        assert rc2 == rc and f"{name}:" not in err2 and "\r" not in err2, (name, err2)
    assert (tmp_path / "d0" / "summary.json").is_file()  # the demo ran, on the smaller scenario
    assert "smaller_j2" in (tmp_path / "d0" / "summary.json").read_text()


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
