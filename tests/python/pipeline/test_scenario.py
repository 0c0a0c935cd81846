"""Scenario files: every packaged one loads; malformed ones fail naming the field."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

SCEN = fs.data_path("scenarios")


@pytest.mark.parametrize("name", sorted(p.stem for p in SCEN.glob("*.yaml")))
def test_packaged_scenarios_load(name):
    s = _core.load_scenario(str(SCEN / f"{name}.yaml"))
    r = fs.Robot.from_file(s["robot_path"])
    assert s["q_at_failure"].shape == (r.n,)
    r.joint_index(s["failed_joint"])
    assert s["planning"]["tasks"]


def test_paper_scenario_pose_is_the_papers():
    """q at failure has the same end-effector pose as the paper's locked configuration."""
    s = _core.load_scenario(str(SCEN / "paper_j2.yaml"))
    r = fs.Robot.from_file(s["robot_path"])
    paper = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
    np.testing.assert_allclose(r.fk(s["q_at_failure"]), r.fk(paper), atol=1e-6)


@pytest.mark.parametrize("old, new, field", [
    ("failed_joint: J2\n", "", "failed_joint"),
    ("samples: 400000", "samples: -5", "lock_angle.samples"),
    ("samples: 400000", "samples: 1.5", "lock_angle.samples"),
    ("controller: pd-shooting", "controller: bang-bang", "adjustment.controller"),
    ("u_min: 1.2", "u_min: 7", "planning.u_min"),
    ("goal: [4.50, 2.40, 0.30]", "goal: [4.50, 2.40]", r"planning.tasks\[0\].goal"),
    ("mode: fixed-attitude", "mode: fixed", "map.mode"),
    ("cell: 0.5\nplanning", "cell: 0.5\n  bxo: [1]\nplanning", "map.bxo"),
    ("robot: ../robots/ssrms_bupt.yaml", "robot: nowhere.yaml", "robot"),
    ("step_deg: 1", "step_deg: 0", "lock_angle.step_deg"),
    ("reduce: true", "reduce: maybe", "planning.reduce"),
])
def test_bad_scenario_names_field(tmp_path, old, new, field):
    text = (SCEN / "paper_j2.yaml").read_text()
    assert old in text
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "ssrms_bupt.yaml").write_text(fs.data_path("robots", "ssrms_bupt.yaml").read_text())
    d = tmp_path / "scenarios"
    d.mkdir()
    p = d / "s.yaml"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(ValueError, match=field):
        _core.load_scenario(str(p))


def test_robot_map_selects_urdf_chain(tmp_path):
    """robot: {file, base_link, tip_link} picks the chain of a URDF tree; a plain path still works."""
    from third_party_arms import erd_path

    urdf = erd_path("panda_description/urdf/panda.urdf")
    body = ("failed_joint: J3\nq_at_failure_deg: [0, -30, 0, -120, 0, 90, 45]\n"
            "planning: {tasks: [{goal: [0.3, 0.1, 0.5]}]}\n")
    p = tmp_path / "s.yaml"
    p.write_text(f"robot: {{file: '{urdf}', base_link: panda_link0, tip_link: panda_link8}}\n" + body)
    s = _core.load_scenario(str(p))
    assert (s["robot_path"], s["robot_base_link"], s["robot_tip_link"]) == (str(urdf), "panda_link0", "panda_link8")
    r8 = fs.Robot.from_file(s["robot_path"], s["robot_base_link"], s["robot_tip_link"])
    p.write_text(f"robot: '{urdf}'\n" + body)
    s = _core.load_scenario(str(p))
    assert s["robot_base_link"] is None and s["robot_tip_link"] is None
    tcp = fs.Robot.from_file(s["robot_path"])
    q = np.radians([0, -30, 0, -120, 0, 90, 45])
    # panda_hand_tcp (the default tip) is 0.1034 m past the flange panda_link8 (panda_hand_tcp_joint).
    np.testing.assert_allclose(np.linalg.inv(r8.fk(q)) @ tcp.fk(q)[:, 3], [0, 0, 0.1034, 1], atol=1e-12)
    for bad, field in [("{file: x.urdf}", "robot.file"), ("{base_link: a}", "robot.file"),
                       (f"{{file: '{urdf}', tip: a}}", "robot.tip")]:
        p.write_text(f"robot: {bad}\n" + body)
        with pytest.raises(ValueError, match=field):
            _core.load_scenario(str(p))


def test_cli_base_and_tip_links(capsys):
    from third_party_arms import erd_path

    from freeswing.cli import main

    urdf = str(erd_path("ur_description/urdf/ur5_robot.urdf"))
    assert main(["info", "--robot", urdf, "--q-deg", "0", "0", "0", "0", "0", "0"]) == 2
    assert "several tips" in capsys.readouterr().err
    assert main(["info", "--robot", urdf, "--tip-link", "tool0", "--q-deg", "0", "0", "0", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "EE position" in out
