"""The atlas YAML is a scenario without the state at failure, plus a mission: read by the C++
scenario reader (one reader, its caps and messages). Checked against load_scenario, the reader of
`freeswing treat`: the same field, mutated the same way, gives the same message in both."""
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import freeswing as fs
from freeswing import _core
from freeswing.atlas.options import resolve_options

STATE = ("failed_joint: J2\n"
         "q_at_failure_deg: [115.6, 76.0, 45.6, 105.4, -76.4, -82.1, -176.1]\n")
BODY = textwrap.dedent("""\
    robot: ssrms_bupt
    seed: 1
    gravity: [0, 0, 0]
    limits: {max_velocity_deg_s: 4}
    lock_angle: {step_deg: 15, samples: 400, seeds: 1, choose: nearest,
                 thresholds: {manipulability: 100, condition_number: 9, min_singular_value: 0.85}}
    ik: {multistart_seeds: 4}
    adjustment: {controller: pd-shooting, dt: 0.02, t_max: 100}
    map: {mode: fixed-attitude-branch, cell: 1.0, samples: 4000}
    planning: {planner: astar-ikpi, r: 5, u_min: 1.2, reduce: true, tasks: [{name: near, goal: [4.5, 2.4, 0.3]}]}
    trajectory: {ds: 0.01}
    """)


def _pair(tmp_path, body):
    """(scenario, atlas file) of the same body: the scenario with the state at failure, the atlas
    with a mission in its place."""
    s, a = tmp_path / "s" / "x.yaml", tmp_path / "a" / "x.yaml"
    s.parent.mkdir(exist_ok=True), a.parent.mkdir(exist_ok=True)
    s.write_text(STATE + body)
    a.write_text("mission: m.csv\njoints: [J2]\n" + body)
    return s, a


def _message(fn, path):
    with pytest.raises(fs.InputError) as e:
        fn()
    text = str(e.value)
    assert text.startswith(f"{path}: "), text  # names the file
    return text[len(str(path)):]


MUTATIONS = [
    ("seed: 1", "seed: -1"),
    ("seed: 1", "sede: 1"),
    ("gravity: [0, 0, 0]", "gravity: [0, 0]"),
    ("max_velocity_deg_s: 4", "max_velocity_deg_s: -4"),
    ("max_velocity_deg_s: 4", "max_velocity_deg_s: [1, 2]"),
    ("step_deg: 15", "step_deg: 0"),
    ("samples: 400", "samples: 1.5"),
    ("samples: 400", "samples: 1e30"),
    ("choose: nearest", "choose: farthest"),
    ("manipulability: 100", "manipulability: x"),
    ("multistart_seeds: 4", "multistart_seeds: 0"),
    ("controller: pd-shooting", "controller: bang-bang"),
    ("dt: 0.02", "dt: 0.02, gravity: [0, 0, -9.81]"),   # the atlas's former adjustment.gravity
    ("t_max: 100", "t_max: 1e9"),
    ("mode: fixed-attitude-branch", "mode: fixed"),
    ("cell: 1.0", "cell: 1.0, bxo: [1]"),
    ("planner: astar-ikpi", "planner: nope"),
    ("u_min: 1.2", "u_min: 7"),
    ("reduce: true", "reduce: maybe"),
    ("goal: [4.5, 2.4, 0.3]", "goal: [4.5, 2.4]"),
    ("ds: 0.01", "ds: 1e-9"),
    ("robot: ssrms_bupt", "robot: no_such_arm"),
    ("robot: ssrms_bupt", "robot: {file: ssrms_bupt, tip: x}"),
]


@pytest.mark.parametrize("old, new", MUTATIONS)
def test_atlas_file_and_scenario_refuse_the_same_fields_with_the_same_messages(tmp_path, old, new):
    assert old in BODY
    s, a = _pair(tmp_path, BODY.replace(old, new, 1))
    want = _message(lambda: _core.load_scenario(str(s), str(fs.data_path())), s)
    got = _message(lambda: _core.load_atlas([(str(a), "", "atlas")], str(fs.data_path())), a)
    # The robot message says what a relative path is relative to.
    assert got == want.replace("relative to the scenario", "relative to the atlas file")


def test_atlas_file_and_scenario_accept_the_same_fields(tmp_path):
    s, a = _pair(tmp_path, BODY)
    want = _core.load_scenario(str(s), str(fs.data_path()))
    got = _core.load_atlas([(str(a), "", "atlas")], str(fs.data_path()))
    for k in ("path", "failed_joint", "q_at_failure", "dq_at_failure", "name"):
        want.pop(k), got.pop(k)
    assert got.pop("mission") == str(a.parent / "m.csv") and got.pop("joints") == ["J2"]
    assert got.pop("out") is None
    assert repr(got) == repr(want)  # every section, default and resolved robot the same
    # The state at failure is the mission's, not a field of the atlas file; the mission is not
    # a scenario's.
    a.write_text(STATE + BODY)
    assert "field 'failed_joint': unknown field" in _message(
        lambda: _core.load_atlas([(str(a), "", "atlas")], ""), a)
    s.write_text(STATE + "mission: m.csv\n" + BODY)
    assert "field 'mission': unknown field" in _message(lambda: _core.load_scenario(str(s), ""), s)


def test_robot_names_resolve_as_in_a_scenario(tmp_path):
    # canadarm2 is packaged as .yaml and .urdf: a name is the .yaml, in both readers.
    body = BODY.replace("robot: ssrms_bupt", "robot: canadarm2").replace("J2", "J3")
    s, a = _pair(tmp_path, body)
    s.write_text(s.read_text().replace("failed_joint: J2", "failed_joint: J3"))
    want = _core.load_scenario(str(s), str(fs.data_path()))["robot_path"]
    assert want.endswith("canadarm2.yaml")
    assert _core.load_atlas([(str(a), "", "atlas")], str(fs.data_path()))["robot_path"] == want
    m = tmp_path / "a" / "m.csv"
    m.write_text("t_s," + ",".join(f"J{i}_deg" for i in range(1, 8)) + "\n0" + ",0" * 7 + "\n")
    assert resolve_options(a).robot == want


def test_layers_override_and_the_command_line_is_read_by_the_same_reader(tmp_path):
    _, a = _pair(tmp_path, BODY)
    (tmp_path / "a" / "m.csv").write_text("t_s\n")
    o = resolve_options(a, samples=500, step_deg=30, tasks=[{"name": "far", "goal": [40, 0, 0]}])
    la = o.settings["lock_angle"]
    assert la["samples"] == 500 and la["step"] == pytest.approx(0.5235987755982988) and la["seeds"] == 1
    assert [t["name"] for t in o.tasks] == ["far"]
    with pytest.raises(fs.InputError, match=r"^command line: field 'lock_angle\.samples': must be an integer >= 1"):
        resolve_options(a, samples=-3)
    t = tmp_path / "tasks.yaml"
    t.write_text("tasks: [{name: 'a b', goal: [1, 2, 3]}]\n")
    with pytest.raises(fs.InputError, match=r"tasks\.yaml: field 'tasks\[0\]\.name': 'a b': use letters"):
        resolve_options(a, t)


# The edge cases of an input file, through `freeswing atlas` in a child process (a hang would
# otherwise hang the suite): each ends within its deadline with exit 2 and a short message naming
# the file.
def _atlas_cli(path, timeout=10):
    r = subprocess.run([sys.executable, "-m", "freeswing", "atlas", str(path), "--out", str(path) + ".out"],
                       capture_output=True, text=True, timeout=timeout, errors="replace")
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr
    assert str(path) in r.stderr, r.stderr
    return r.stderr


def _bomb(levels, field="description"):
    """A YAML alias bomb as the value of `field`: level i lists level i-1 ten times (10^levels
    strings if expanded)."""
    parts = ["&a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, levels + 1):
        parts.append(f"&a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    return f"robot: ssrms_bupt\nmission: m.csv\n{field}: [{', '.join(parts)}]\n"


@pytest.mark.parametrize("field", ["description", "joints", "map"])
def test_an_alias_bomb_is_refused_quickly_with_a_short_message(tmp_path, field):
    p = tmp_path / "bomb.yaml"
    p.write_text(_bomb(9, field))
    assert len(_atlas_cli(p)) < 1000
    p7 = tmp_path / "bomb7.yaml"
    p7.write_text(_bomb(7, field))
    assert len(_atlas_cli(p7)) < 1000


def test_a_40_mb_file_is_refused_by_its_size(tmp_path):
    p = tmp_path / "big.yaml"
    with open(p, "w") as f:
        f.write("description: |\n")
        line = "  " + "x" * 98 + "\n"
        f.write(line * 400_000)
    assert "above the cap" in _atlas_cli(p)


def test_nesting_1000_deep_is_an_input_error_naming_the_file(tmp_path):
    p = tmp_path / "deep.yaml"
    p.write_text("map: " + "[" * 1000 + "]" * 1000 + "\n")
    _atlas_cli(p)
    with pytest.raises(fs.InputError, match="deep.yaml"):
        resolve_options(p)


def test_a_file_not_in_utf8_is_named(tmp_path):
    p = tmp_path / "latin1.yaml"
    p.write_bytes("robot: ssrms_bupt\nname: caf\xe9\nmission: m.csv\nlock_angle: {choose: n\xe9}\n".encode("latin-1"))
    err = _atlas_cli(p)
    assert "lock_angle.choose" in err


def test_what_the_treatment_refuses_is_refused_before_any_row(tmp_path):
    # A map too fine for the arm's reach cube passes the reader (its cell is fine alone) and is
    # refused by the treatment's own checks: at load, before any row or the output folder.
    from freeswing.atlas.mission import write_mission

    write_mission(tmp_path / "m.csv", [0.0], [[115.6, 76.0, 45.6, 105.4, -76.4, -82.1, -176.1]])
    a = tmp_path / "a.yaml"
    a.write_text("robot: ssrms_bupt\nmission: m.csv\njoints: [J2]\nout: o.parquet\nmap: {cell: 0.001}\n"
                 "planning: {tasks: [{name: g, goal: [4.5, 2.4, 0.3]}]}\n")
    with pytest.raises(fs.InputError, match=r"a\.yaml: field 'map\.cell': .*cells of the arm's reach cube"):
        fs.atlas(a, scheduler="inline", progress=False)
    assert not (tmp_path / "o.parquet").exists()
