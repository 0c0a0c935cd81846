"""The app and the output folder at the edges. freeswing-treat died
on SIGINT with no status line and left its staging folder; its argument errors printed no JSON
line; a symlinked --out was replaced by a folder (its target left empty or holding an old run); a
read-only --out ran the whole pipeline before failing with exit 1; files a user had put into a
previous run's folder were deleted on the next run; a goal 10^12 m away ran every stage and was
reported infeasible. Every reproducer runs with a deadline."""
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

import freeswing as fs
from test_exit_codes import run_app, scenario
from test_treat import app_path

DEADLINE_S = 10


# ---- signals and argument errors -------------------------------------------------------------

@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_app_interrupted_prints_its_status_and_removes_its_staging_folder(sig, tiny_scenario, tmp_path):
    out = tmp_path / "out"
    p = subprocess.Popen([app_path(), str(tiny_scenario), "--out", str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        # The first stage line on stderr: the run is under way, its staging folder made.
        line = p.stderr.readline()
        assert line.startswith("freeswing-treat:"), line
        assert list(tmp_path.glob(".out.staging-*")), "no staging folder while the run is under way"
        os.killpg(p.pid, sig)  # the whole process group, as a terminal's Ctrl-C
        stdout, stderr = p.communicate(timeout=DEADLINE_S)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, (p.returncode, stderr)
    status = json.loads(stdout.strip().splitlines()[-1])
    assert status["status"] == "interrupted" and status["exit_code"] == 130, status
    assert signal.Signals(sig).name in status["message"]
    assert not list(tmp_path.glob(".out.staging-*")) and not out.exists()
    assert "interrupted" in stderr


@pytest.mark.parametrize("args, words", [
    (["--memory-cap-mb", "0"], "--memory-cap-mb"),
    (["--bogus"], "unknown option --bogus"),
    ([], "no scenario file given"),
])
def test_app_argument_errors_print_a_json_status_line(args, words, tmp_path):
    extra = [str(fs.data_path("scenarios", "paper_j2.yaml")), "--out", str(tmp_path / "o")] if args and \
        args[0] == "--memory-cap-mb" else []
    r = subprocess.run([app_path(), *extra, *args], capture_output=True, text=True, timeout=DEADLINE_S)
    assert r.returncode == 2
    status = json.loads(r.stdout.strip().splitlines()[-1])
    assert status == {"tool": "freeswing-treat", "status": "bad-input", "exit_code": 2,
                      "message": status["message"]} and words in status["message"], status


# ---- the output folder -----------------------------------------------------------------------

def _run(target, files, **kw):
    run = fs._core.OutputRun(str(target), "test", **kw)
    for name, text in files.items():
        run.write(name, text)
    run.commit()
    return run


def test_a_symlinked_out_is_written_through(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    link.symlink_to(real)
    for k in range(2):  # a first run into the empty folder, then one replacing it
        run = _run(link, {"a.txt": f"run {k}"})
        assert link.is_symlink() and os.readlink(link) == str(real)
        assert (real / "a.txt").read_text() == f"run {k}" and (real / "manifest.json").exists()
        assert Path(run.target) == real.resolve()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]  # nothing left beside
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    with pytest.raises(fs.InputError, match="symbolic link to .*nowhere.*not an existing folder"):
        fs._core.OutputRun(str(dangling), "test")
    assert dangling.is_symlink() and not (tmp_path / "nowhere").exists()


def test_files_not_in_the_previous_runs_manifest_are_never_deleted(tmp_path):
    out = tmp_path / "out"
    _run(out, {"a.txt": "1", "sub/b.csv": "2"})
    (out / "NOTES.txt").write_text("mine")
    (out / "mydata").mkdir()
    (out / "mydata" / "x.csv").write_text("1,2")
    with pytest.raises(fs.InputError, match=r"not part of its previous run \(NOTES.txt, mydata/x.csv\)"):
        fs._core.OutputRun(str(out), "test")
    assert (out / "NOTES.txt").read_text() == "mine" and (out / "mydata" / "x.csv").read_text() == "1,2"
    # Added while a run was under way: that run is not swapped in (the files stay).
    (out / "NOTES.txt").unlink()
    (out / "mydata" / "x.csv").unlink()
    run = fs._core.OutputRun(str(out), "test")
    run.write("a.txt", "new")
    (out / "late.txt").write_text("mine too")
    with pytest.raises(RuntimeError, match="late.txt"):
        run.commit()
    assert (out / "late.txt").read_text() == "mine too" and (out / "a.txt").read_text() == "1"
    # The app refuses it before any stage runs (exit 2 at once).
    code, status, _ = run_app([fs.data_path("scenarios", "paper_j2.yaml"), "--out", out], timeout=DEADLINE_S)
    assert code == 2 and "late.txt" in status["message"], status
    assert (out / "late.txt").read_text() == "mine too"
    # amend (a report added to the run) keeps every file: nothing to refuse.
    _run(out, {"report.html": "r"}, amend=True)
    assert (out / "late.txt").read_text() == "mine too" and (out / "report.html").exists()


def _unshare_ok():
    try:
        return subprocess.run(["unshare", "-m", "true"], capture_output=True, timeout=DEADLINE_S).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


@pytest.mark.skipif(not _unshare_ok(), reason="needs a private mount namespace (unshare -m) to mount a tmpfs")
@pytest.mark.parametrize("mode", ["ro", "rw"])
def test_a_read_only_or_mount_point_out_is_refused_before_any_stage(mode, tmp_path):
    """--out on a read-only mount point ran the whole pipeline, then failed with exit 1. A mount
    point cannot be swapped by renaming at all: both are refused at once (exit 2)."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    cmd = (f"mount -t tmpfs -o {mode},size=1m none {mnt} && exec {app_path()} "
           f"{fs.data_path('scenarios', 'paper_j2.yaml')} --out {mnt}")
    t0 = time.perf_counter()
    r = subprocess.run(["unshare", "-m", "--propagation", "private", "sh", "-c", cmd], capture_output=True,
                       text=True, timeout=DEADLINE_S)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    status = json.loads(r.stdout.strip().splitlines()[-1])
    assert "mount point" in status["message"] and str(mnt) in status["message"], status
    assert "lock" not in r.stderr.split("error:")[0], r.stderr  # no stage line: refused before the work
    assert time.perf_counter() - t0 < DEADLINE_S


def test_out_beside_a_read_only_folder_is_refused_before_any_stage(tmp_path):
    """The staging folder is made beside --out: a parent on a read-only file system is refused
    first (here /proc/sys, read-only, so the check needs no mount; as root too)."""
    code, status, _ = run_app([fs.data_path("scenarios", "paper_j2.yaml"), "--out", "/proc/sys/fs/freeswing-out"],
                              timeout=DEADLINE_S)
    assert code == 2 and "/proc/sys/fs" in status["message"], status


# ---- a goal outside the map ------------------------------------------------------------------

@pytest.mark.parametrize("goal, words", [
    ("[1e12, 0, 0]", "beyond the arm's reach"),
    ("[-1e12, 3, 1e12]", "beyond the arm's reach"),
])
def test_a_goal_far_outside_the_map_is_refused_at_load(goal, words, tmp_path):
    text = fs.data_path("scenarios", "paper_j2.yaml").read_text()
    p = scenario(tmp_path)
    doc_goal = text.split("goal: ", 1)[1].split("}", 1)[0]
    p.write_text(text.replace("goal: " + doc_goal, "goal: " + goal, 1))
    t0 = time.perf_counter()
    code, status, err = run_app([p, "--out", tmp_path / "o"], timeout=DEADLINE_S)
    assert code == 2 and "planning.tasks[0].goal" in status["message"] and words in status["message"], status
    assert "1e+12" in status["message"] and "000000000" not in status["message"]
    assert time.perf_counter() - t0 < DEADLINE_S and not (tmp_path / "o").exists()
    with pytest.raises(fs.InputError, match="planning.tasks.0..goal"):
        fs.treat(p, tmp_path / "o2", progress=False)  # progress=False: silent, as fs.atlas


def test_a_goal_outside_map_box_is_refused_at_load(tmp_path):
    """Inside the arm's reach, but outside the map.box the scenario asks for: the map cannot hold it."""
    p = scenario(tmp_path, "  mode: fixed-attitude-branch\n  cell: 0.5\n",
                 "  mode: fixed-attitude-branch\n  cell: 0.5\n  box: [-1, -1, -1, 4, 4, 4]\n")
    code, status, _ = run_app([p, "--out", tmp_path / "o"], timeout=DEADLINE_S)
    assert code == 2 and "planning.tasks[0].goal" in status["message"], status
    assert "(4.5, 2.4, 0.3) m is outside map.box [-1, -1, -1] .. [4, 4, 4] m" in status["message"], status
