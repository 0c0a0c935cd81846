"""A run's output folder is one unit (OutputRun): staged beside the target, manifest.json with
every file's size and sha256 (checked here with hashlib), swapped into place. A kill at any
step of the commit leaves the previous complete run or the new one, never a mix; nothing of an
older run survives a newer one; no temporary file is left behind."""
import hashlib
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import freeswing as fs


def manifest_ok(folder: Path) -> dict:
    """The manifest lists exactly the folder's files, with their true sizes and sha256."""
    m = json.loads((folder / "manifest.json").read_text())
    listed = {f["name"]: f for f in m["files"]}
    present = {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}
    assert present == set(listed) | {"manifest.json"}, (present, set(listed))
    for name, f in listed.items():
        data = (folder / name).read_bytes()
        assert f["size"] == len(data) and f["sha256"] == hashlib.sha256(data).hexdigest(), name
    assert m["version"] == fs.__version__
    return m


def leftovers(parent: Path, name: str) -> list:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


def write_run(target, files: dict, scenario=None):
    with fs._core.OutputRun(str(target), "test") as run:
        for k, v in files.items():
            run.write(k, v)
        if scenario:
            run.set_scenario(str(scenario))
        return run.commit()


def test_manifest_and_replacement(tmp_path):
    out = tmp_path / "out"
    scen = fs.data_path("scenarios", "paper_j2.yaml")
    write_run(out, {"summary.json": "{}\n", "trajectory_a.csv": "t\n0\n", "task_a/fig.png": b"\x89PNG"}, scen)
    m = manifest_ok(out)
    assert m["scenario"]["sha256"] == hashlib.sha256(scen.read_bytes()).hexdigest()
    assert {f["name"] for f in m["files"]} == {"summary.json", "trajectory_a.csv", "task_a/fig.png"}
    # A second run without task a: its trajectory and figure folder do not survive.
    write_run(out, {"summary.json": '{"run": 2}\n', "trajectory_b.csv": "t\n0\n"})
    manifest_ok(out)
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "summary.json", "trajectory_b.csv"]
    assert leftovers(tmp_path, "out") == []


def test_abandoned_run_leaves_the_previous_one(tmp_path):
    out = tmp_path / "out"
    write_run(out, {"a.txt": "first"})
    with pytest.raises(RuntimeError):
        with fs._core.OutputRun(str(out), "test") as run:
            run.write("a.txt", "second")
            Path(run.staging, ".half-written.tmp").write_text("x")
            raise RuntimeError("the pipeline failed")
    assert (out / "a.txt").read_text() == "first"
    manifest_ok(out)
    assert leftovers(tmp_path, "out") == []


def test_writer_temporaries_are_not_part_of_the_run(tmp_path):
    out = tmp_path / "out"
    with fs._core.OutputRun(str(out), "test") as run:
        Path(run.path("fig.png")).write_bytes(b"png")
        Path(run.staging, ".fig.png.abc.png").write_bytes(b"")  # a savefig temporary
        run.commit()
    assert sorted(p.name for p in out.iterdir()) == ["fig.png", "manifest.json"]


@pytest.mark.parametrize("bad, why", [("file", "not a folder"), ("foreign", "no manifest.json")])
def test_refused_targets(tmp_path, bad, why):
    target = tmp_path / "t"
    if bad == "file":
        target.write_text("precious")
    else:
        target.mkdir()
        (target / "thesis.tex").write_text("precious")
    with pytest.raises(fs.InputError, match=why):
        fs._core.OutputRun(str(target), "test")
    assert (target.read_text() if bad == "file" else (target / "thesis.tex").read_text()) == "precious"
    assert leftovers(tmp_path, "t") == []


CHILD = textwrap.dedent("""
    import sys
    import freeswing as fs
    run = fs._core.OutputRun(sys.argv[1], "test")
    for i in range(5):
        run.write(f"new_{i}.txt", "new run " * 100)
    run.commit()
""")


@pytest.mark.parametrize("exchange", [True, False])
@pytest.mark.parametrize("step", ["manifest", "exchange", "aside", "moved", "cleaned"])
def test_kill_at_every_commit_step(tmp_path, step, exchange):
    """SIGKILL at each step of the commit: the target is then the old run or the new one, whole
    (its manifest matches its files), and the next run on the target clears every leftover."""
    if step == "exchange" and not exchange or step in ("aside", "moved") and exchange:
        pytest.skip("not a step of this swap")
    out = tmp_path / "out"
    write_run(out, {f"old_{i}.txt": "old run" for i in range(5)})
    env = {**os.environ, "FREESWING_TEST_KILL_AT": step}
    if not exchange:
        env["FREESWING_TEST_NO_EXCHANGE"] = "1"
    p = subprocess.run([sys.executable, "-c", CHILD, str(out)], env=env, capture_output=True, timeout=60)
    assert p.returncode == -9, p.stderr
    # Between the two renames of the fallback the target is briefly absent: the next OutputRun
    # (any writer's, or a reader opening one) puts the previous run back.
    fs._core.OutputRun(str(out), "test").abort()
    names = {f.name for f in out.iterdir()} - {"manifest.json"}
    assert names in ({f"old_{i}.txt" for i in range(5)}, {f"new_{i}.txt" for i in range(5)}), names
    manifest_ok(out)
    expect_new = step not in ("manifest", "aside")
    assert names == ({f"new_{i}.txt" for i in range(5)} if expect_new else {f"old_{i}.txt" for i in range(5)})
    assert leftovers(tmp_path, "out") == []


SMALL = """\
name: small
robot: ../robots/ssrms_bupt.yaml
failed_joint: J2
q_at_failure_deg: [115.624920541, 76.0, 45.641606240, 105.431264912, -76.433979715, -82.051102988, -176.106940347]
dq_at_failure_deg_s: [0, 4, 0, 0, 0, 0, 0]
lock_angle: {step_deg: 2, range_deg: [86, 96], samples: 2000, seeds: 1, cell: 1.0}
map: {mode: fixed-attitude, cell: 1.0, samples: 2000}
planning:
  tasks:
{tasks}
"""


@pytest.mark.slow
def test_app_run_replaces_the_previous_run_whole(tmp_path):
    """Two app runs into one folder: the second has one task fewer, and that task's trajectory
    does not survive; each run's manifest matches its files."""
    from test_exit_codes import run_app, scenario

    two = "    - {name: a, goal: [4.5, 2.4, 0.3]}\n    - {name: b, goal: [4.0, 2.0, 0.5]}"
    out = tmp_path / "out"
    p = scenario(tmp_path, text=SMALL.replace("{tasks}", two))
    code, status, err = run_app([p, "--out", out, "--quiet"], timeout=600)
    assert code in (0, 3), (status, err)
    first = {f["name"] for f in manifest_ok(out)["files"]}
    assert {"summary.json", "lock_angle.csv"} <= first
    p = scenario(tmp_path, text=SMALL.replace("{tasks}", two.splitlines()[0]))
    code, status, err = run_app([p, "--out", out, "--quiet"], timeout=600)
    m = manifest_ok(out)
    assert m["tool"] == "freeswing-treat" and m["scenario"]["sha256"] == hashlib.sha256(p.read_bytes()).hexdigest()
    assert not (out / "trajectory_b.csv").exists()
    assert json.loads((out / "summary.json").read_text())["scenario"] == "small"
    assert [t["name"] for t in json.loads((out / "summary.json").read_text())["tasks"]] == ["a"]
    assert leftovers(tmp_path, "out") == []


def test_amend_changes_a_run_as_one_unit(tmp_path):
    """A command adding files to an existing run (freeswing report) works on a copy: the previous
    run stays whole until the swap, and the new manifest covers old and new files."""
    out = tmp_path / "out"
    write_run(out, {"summary.json": "{}\n", "map.npz": b"npz"})
    with fs._core.OutputRun(str(out), "report", "folder", True) as run:
        assert sorted(p.name for p in Path(run.staging).iterdir()) == ["manifest.json", "map.npz", "summary.json"]
        Path(run.staging, "summary.json").write_text('{"rewritten": true}\n')  # in place, on the copy
        run.write("report.html", "<html></html>")
        assert (out / "summary.json").read_text() == "{}\n"  # the previous run is untouched
        run.commit()
    assert {f["name"] for f in manifest_ok(out)["files"]} == {"summary.json", "map.npz", "report.html"}
    assert (out / "summary.json").read_text() == '{"rewritten": true}\n'
    (tmp_path / "plain").mkdir()
    with pytest.raises(fs.InputError, match="not a freeswing run"):
        fs._core.OutputRun(str(tmp_path / "plain"), "report", "folder", True)
    assert leftovers(tmp_path, "out") == [] and leftovers(tmp_path, "plain") == []


def _treat_cli(scenario_path, out, env=None, popen=False):
    args = [sys.executable, "-m", "freeswing.cli", "treat", str(scenario_path), "--out", str(out),
            "--figures", "both", "--figure-workers", "1"]
    env = {**os.environ, **(env or {})}
    if popen:
        return subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return subprocess.run(args, env=env, capture_output=True, timeout=600)


@pytest.mark.slow
def test_killed_treat_of_another_scenario_leaves_the_finished_run(tmp_path):
    """The probe's case: treat for one scenario killed while it writes into a folder holding a
    finished run of another left summary.json of one run beside map.* and CSVs of the other,
    stale trajectory_* files and 0-byte temporary figures. Here: a finished app run of scenario
    two (tasks a, b); `freeswing treat` of scenario one (task a, PNG figures) killed while its
    files are written, and killed again with every file staged, just before the swap: the folder
    is still run two, whole. Then a completed run of one: only its files, none empty, none hidden,
    and nothing beside the folder."""
    import time

    from test_exit_codes import run_app, scenario

    two_tasks = "    - {name: a, goal: [4.5, 2.4, 0.3]}\n    - {name: b, goal: [4.0, 2.0, 0.5]}"
    two = scenario(tmp_path, text=SMALL.replace("{tasks}", two_tasks), name="two.yaml")
    one = scenario(tmp_path, text=SMALL.replace("{tasks}", two_tasks.splitlines()[0]), name="one.yaml")
    out = tmp_path / "out"
    code, status, err = run_app([two, "--out", out, "--quiet"], timeout=600)
    assert code == 0, (status, err)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert "trajectory_b.csv" in before

    def still_run_two():
        m = manifest_ok(out)
        assert m["tool"] == "freeswing-treat" and m["scenario"]["sha256"] == hashlib.sha256(two.read_bytes()).hexdigest()
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before

    # SIGKILL while the run's files are being written (the staging folder holds some of them).
    proc = _treat_cli(one, out, popen=True)
    try:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and proc.poll() is None:
            staged = [p for p in tmp_path.glob(".out.*/*") if p.is_file()]
            if staged:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "treat finished before it could be killed"
        proc.kill()
    finally:
        proc.wait(timeout=60)
    still_run_two()
    # SIGKILL with every file staged and the manifest being written, before the swap.
    p = _treat_cli(one, out, env={"FREESWING_TEST_KILL_AT": "manifest"})
    assert p.returncode == -9, p.stderr
    still_run_two()
    # Leftovers of the killed runs are cleared by the next run, which replaces run two whole.
    p = _treat_cli(one, out)
    assert p.returncode == 0, p.stderr
    m = manifest_ok(out)
    assert m["scenario"]["sha256"] == hashlib.sha256(one.read_bytes()).hexdigest()
    names = {f["name"] for f in m["files"]}
    assert "trajectory_a.csv" in names and "trajectory_b.csv" not in names
    assert any(n.endswith(".png") for n in names), names
    files = [p for p in out.rglob("*") if p.is_file()]
    assert all(p.stat().st_size > 0 for p in files), [p.name for p in files if p.stat().st_size == 0]
    assert not [p for p in out.rglob(".*")], "hidden (temporary) files in the run"
    assert leftovers(tmp_path, "out") == []


def test_paths_may_be_pathlike_and_commit_lists_typed_entries(tmp_path):
    """os.PathLike is taken wherever a path is (target, scenario); commit() returns the manifest's
    entries as ManifestEntry objects whose sizes and hashes are the files' own (hashlib)."""
    from freeswing import _core

    scen = fs.data_path("scenarios", "paper_j2.yaml")  # a pathlib.Path
    with _core.OutputRun(tmp_path / "run", "test") as run:
        Path(run.path("a.txt")).write_text("hello")
        run.set_scenario(scen)
        entries = run.commit()
    assert [e.name for e in entries] == ["a.txt"]
    assert entries[0].size == 5 and entries[0].sha256 == hashlib.sha256(b"hello").hexdigest()
    assert entries[0].to_dict() == {"name": "a.txt", "size": 5, "sha256": entries[0].sha256}
    assert json.loads((tmp_path / "run" / "manifest.json").read_text())["scenario"]["path"].endswith("paper_j2.yaml")
    assert _core.CollisionWorld.from_scenario(scen).robot.n == 7
