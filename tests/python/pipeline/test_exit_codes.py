"""The right class of answer. Exit 2: bad input, found when the scenario is read, before any
stage runs (names, ranges, types, caps on the work and memory it asks for); exit 3: a
well-formed problem without a solution. The CLI and the app never print a traceback, and the
app's status line is always valid JSON. Each case reproduces a finding of the reliability probe."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import freeswing as fs
from test_treat import app_path

SCEN = fs.data_path("scenarios", "paper_j2.yaml")
ROBOT = fs.data_path("robots", "ssrms_bupt.yaml")


def scenario(tmp_path, old=None, new=None, text=None, name="s.yaml"):
    text = SCEN.read_text() if text is None else text
    if old is not None:
        assert old in text, old
        text = text.replace(old, new, 1)
    (tmp_path / "robots").mkdir(exist_ok=True)
    shutil.copy(ROBOT, tmp_path / "robots")
    (tmp_path / "scenarios").mkdir(exist_ok=True)
    p = tmp_path / "scenarios" / name
    (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
    return p


def run_app(args, timeout=120):
    r = subprocess.run([app_path(), *map(str, args)], capture_output=True, timeout=timeout)
    out, err = r.stdout.decode("utf-8"), r.stderr.decode("utf-8")  # both must be UTF-8
    status = json.loads(out.strip().splitlines()[-1])               # and the status line JSON
    assert status["exit_code"] == r.returncode
    return r.returncode, status, err


def run_cli(args, timeout=120, process=False):
    """`freeswing ARGS`: (exit code, stderr). In this process by default (`cli.main`, what the
    console script runs; a Python start costs 0.35 s of CPU per case); process=True runs
    `python -m freeswing.cli` (the real exit status, stderr's bytes decoded as UTF-8)."""
    if process:
        r = subprocess.run([sys.executable, "-m", "freeswing.cli", *map(str, args)], capture_output=True,
                           timeout=timeout)
        code, err = r.returncode, r.stderr.decode("utf-8")
    else:
        import contextlib
        import io

        from freeswing.cli import main

        buf = io.StringIO()
        with contextlib.redirect_stderr(buf), contextlib.redirect_stdout(io.StringIO()):
            code = main([str(a) for a in args])
        err = buf.getvalue()
    assert "Traceback" not in err, err
    return code, err


BAD = [
    # (old text, new text, field named in the message)
    ("planner: astar-ikpi", "planner: astar-ikpii", "planning.planner"),  # exited 3 after every stage
    ("compare_with: [astar]", "compare_with: [astar, rrt]", "planning.compare_with[1]"),
    ("controller: pd-shooting", "controller: pd_shooting", "adjustment.controller"),
    ("controller: pd-shooting", "{controller: pd-shooting, t_max: 1e12}", "adjustment.t_max"),  # exited 3
    ("controller: pd-shooting", "{controller: pd-shooting, dt: 1e-9}", "adjustment.dt"),       # ran forever
    ("controller: pd-shooting", "{controller: pd-shooting, rechoices: 1.5}",
     "adjustment.rechoices': must be an integer >= 0"),  # the field is known, its value is not
    ("seeds: 2", "seeds: 4294967297", "lock_angle.seeds"),                # silently became 1
    ("samples: 400000", "samples: 1e12", "lock_angle.samples"),           # ran forever
    ("step_deg: 1", "step_deg: 1e-7", "lock_angle.step_deg"),             # exit 1, std::vector max_size
    ("cell: 0.5\nadjustment", "cell: 0.5\n  characteristic_length: -1\nadjustment", "lock_angle.characteristic_length"),
    ("mode: fixed-attitude-branch", "mode: fixed-attitude-branch\n  samples: 1e12", "map.samples"),
    ("  cell: 0.5\nplanning", "  cell: 0.0005\n  box: [-10, -10, -10, 10, 10, 10]\nplanning", "map.cell"),
    ("  cell: 0.5\nplanning", "  cell: 0.002\nplanning", "map.cell"),      # no box: the arm's reach cube
    ("r: 5", "r: 1e308", "planning.r"),                                   # gave "no path"
    ("ds: 0.01", "ds: 1e-9", "trajectory.ds"),                            # grew past 3.2 GB
    ("dt: 0.05", "dt: 1e-9", "trajectory.dt"),                            # int-cast overflow
    ("path_tolerance: 0.001", "path_tolerance: 0", "trajectory.path_tolerance"),
    ("path_tolerance: 0.001", "path_tolerance: .nan", "trajectory.path_tolerance"),
    ("name: paper_j2", "name: [a, b]", "name"),                           # yaml-cpp conversion: exit 1
    ("seed: 1", "seed: -1", "seed"),
    ("failed_joint: J2", "failed_joint: J9", "failed_joint"),
    # Obstacles are read, and their meshes loaded, with the rest of the scenario.
    ("seed: 1", "seed: 1\nobstacles: [{name: [a, b], box: {center: [9, 9, 9], size: [1, 1, 1]}}]",
     "obstacles[0].name"),                                                # silently renamed 'obstacle1'
    ("seed: 1", "seed: 1\nobstacles: [{box: {center: [9, 9, 9], size: [1e300, 1, 1]}}]",
     "obstacles[0].box.size[0]"),
    ("seed: 1", "seed: 1\nobstacles: [{mesh: {file: no_such.stl}}]", "obstacles[0].mesh.file"),
    ("seed: 1", "seed: 1\nobstacles: [{box: {center: [4.5, 2.4, 0.3], size: [1, 1, 1]}}]",
     "planning.tasks[0].goal"),                                           # the goal inside an obstacle
    ("seed: 1", "seed: 1\ncollision: {[a]: 1}", "collision"),            # yaml-cpp conversion error
]


@pytest.mark.parametrize("old, new, field", BAD, ids=[b[2] + ":" + b[1][:20] for b in BAD])
def test_bad_scenario_exits_2_before_any_stage(tmp_path, old, new, field):
    p = scenario(tmp_path, old, new)
    code, status, err = run_app([p, "--out", tmp_path / "out"])  # not --quiet: stages would show
    assert code == 2 and status["status"] == "bad-input", (status, err)
    assert field in status["message"] and str(p) in status["message"], status["message"]
    assert "lock angle" not in err, err  # refused before the first stage
    assert not (tmp_path / "out").exists()
    code, err = run_cli(["treat", p, "--out", tmp_path / "out2", "--no-figures"])
    assert code == 2 and field in err, err
    assert not (tmp_path / "out2").exists()


READ_TIME = [
    # Values that were accepted silently: refused by the scenario reader, naming the field.
    ("manipulability: 100", "manipulability: .nan", "lock_angle.thresholds.manipulability"),
    ("condition_number: 9", "condition_number: .nan", "lock_angle.thresholds.condition_number"),
    ("min_singular_value: 0.85", "min_singular_value: .nan", "lock_angle.thresholds.min_singular_value"),
    ("cell: 0.5\nadjustment", "cell: 0.5\n  characteristic_length: .nan\nadjustment",
     "lock_angle.characteristic_length"),
    ("path_tolerance: 0.001", "path_tolerance: -1", "trajectory.path_tolerance"),
    ("path_tolerance: 0.001", "path_tolerance: .inf", "trajectory.path_tolerance"),
]


@pytest.mark.parametrize("old, new, field", READ_TIME, ids=[b[2] + ":" + b[1][-8:] for b in READ_TIME])
def test_silently_accepted_values_are_refused_when_read(tmp_path, old, new, field):
    p = scenario(tmp_path, old, new)
    with pytest.raises(fs.InputError, match=re.escape(f"{p}: field '{field}'")):
        fs._core.load_scenario(str(p))


def test_non_utf8_key_gives_utf8_messages_and_a_json_status_line(tmp_path):
    """A non-UTF-8 key raised UnicodeDecodeError and broke the app's status line."""
    text = SCEN.read_bytes().replace(b"seed: 1", b"seed: 1\n\xff\xfe: 3", 1)
    p = scenario(tmp_path, text=text)
    code, status, err = run_app([p, "--out", tmp_path / "out"])
    assert code == 2 and "unknown field" in status["message"] and "\\xff" in status["message"], status
    code, err = run_cli(["treat", p, "--out", tmp_path / "o"], process=True)
    assert code == 2 and "\\xff" in err
    with pytest.raises(fs.InputError, match=r"\\xff"):
        fs._core.load_scenario(str(p))


def test_treat_out_existing_file_and_scenario_directory(tmp_path):
    """Both exited 1 with a traceback."""
    f = tmp_path / "file.txt"
    f.write_text("precious")
    code, status, _ = run_app([SCEN, "--out", f])
    assert code == 2 and "not a folder" in status["message"]
    code, err = run_cli(["treat", SCEN, "--out", f], process=True)
    assert code == 2 and "not a folder" in err
    assert f.read_text() == "precious"
    code, status, _ = run_app([tmp_path, "--out", tmp_path / "o"])
    assert code == 2 and "is a directory" in status["message"]
    code, err = run_cli(["treat", tmp_path, "--out", tmp_path / "o"])
    assert code == 2 and "is a directory" in err


def test_treat_out_foreign_folder_is_not_replaced(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("precious")
    code, status, _ = run_app([SCEN, "--out", tmp_path / "mine"])
    assert code == 2 and "manifest.json" in status["message"]
    assert (tmp_path / "mine" / "notes.txt").read_text() == "precious"


def test_memory_cap_above_physical_memory(tmp_path):
    """--memory-cap-mb could exceed the machine's memory (8 GB was reached)."""
    mb = fs._core.physical_memory_bytes() / 2**20 * 1.5
    code, status, _ = run_app([SCEN, "--out", tmp_path / "o", "--memory-cap-mb", mb])
    assert code == 2 and "--memory-cap-mb" in status["message"] and "physical memory" in status["message"]
    code, err = run_cli(["treat", SCEN, "--out", tmp_path / "o", "--memory-cap-mb", mb])
    assert code == 2 and "physical memory" in err
    code, err = run_cli(["map", "--robot", ROBOT, "--failed-joint", "J2", "--locked-deg", "10", "--mode",
                         "monte-carlo", "--memory-cap-mb", mb, "--out", tmp_path / "m.npz"])
    assert code == 2 and "physical memory" in err


@pytest.mark.parametrize("cmd", [
    ["map", "--robot", ROBOT, "--failed-joint", "J2", "--locked-deg", "10", "--mode", "monte-carlo",
     "--samples", "100", "--cell", "2", "--seed", "-1", "--out", "{tmp}/m.npz"],
    ["lock-angle", "--robot", ROBOT, "--failed-joint", "J2", "--q-deg", "0", "60", "30", "90", "-60", "30", "0",
     "--seed", "-1"],
    ["lock-angle", "--robot", ROBOT, "--failed-joint", "J2", "--q-deg", "0", "60", "30", "90", "-60", "30", "0",
     "--seeds", "4294967297"],
    ["lock-angle", "--robot", ROBOT, "--failed-joint", "J2", "--q-deg", "0", "60", "30", "90", "-60", "30", "0",
     "--thresholds", "nan", "9", "0.85"],
])
def test_cli_bad_numbers_exit_2(tmp_path, cmd):
    """--seed -1 printed a traceback and exited 1."""
    code, err = run_cli([c.format(tmp=tmp_path) if isinstance(c, str) else c for c in cmd])
    assert code == 2 and "error:" in err, err


def test_internal_errors_are_one_line(tmp_path, monkeypatch):
    """Any unexpected exception in a command is one line on stderr, exit 1, no traceback."""
    from freeswing import cli

    def boom(args):
        raise KeyError("something internal")

    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    parser._subparsers._group_actions[0].choices["info"].set_defaults(_run=boom)
    import io
    import contextlib

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = cli.main(["info", "--robot", str(ROBOT), "--q-deg", "0"])
    assert code == 1 and "internal error: KeyError" in err.getvalue() and "Traceback" not in err.getvalue()
