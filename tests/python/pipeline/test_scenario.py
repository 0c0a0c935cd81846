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


def _write(tmp_path, robot, body):
    p = tmp_path / "s.yaml"
    p.write_text(f"robot: {robot}\n" + body)
    return p


def test_six_joint_arm_refused_when_read(tmp_path):
    from third_party_arms import erd_path

    ur5 = erd_path("ur_description/urdf/ur5_robot.urdf")
    p = _write(tmp_path, f"{{file: '{ur5}', tip_link: tool0}}",
               "failed_joint: J2\nq_at_failure_deg: [0, -90, 90, 0, 90, 0]\n"
               "planning: {tasks: [{goal: [0.3, 0.1, 0.5]}]}\n")
    with pytest.raises(ValueError, match=r"field 'failed_joint': robot 'ur5' with J2 locked keeps 5 joints, "
                                         r"fewer than the 6 an end-effector pose needs"):
        _core.load_scenario(str(p))


def test_rank_deficient_locked_arm_refused(tmp_path):
    """Seven joints, but J1 and J2 share an axis: with J3 locked the six left span 5 directions."""
    from third_party_arms import synthetic_7dof_urdf

    u = tmp_path / "coaxial.urdf"
    u.write_text(synthetic_7dof_urdf([170] * 7).replace("<axis xyz='0 1 0'/><limit lower='-2.96",
                                                         "<axis xyz='0 0 1'/><limit lower='-2.96", 1))
    r = fs.Robot.from_file(str(u))
    p = _write(tmp_path, "coaxial.urdf", "failed_joint: J3\nq_at_failure_deg: [0, 10, 0, -60, 0, 40, 0]\n"
               "planning: {tasks: [{goal: [0.3, 0.1, 0.5]}]}\n")
    with pytest.raises(ValueError, match="cannot move the end-effector in all 6 directions"):
        _core.load_scenario(str(p))
    # Independent check: the degraded Jacobian has rank 5 at random configurations.
    Q = np.random.default_rng(0).uniform(r.lower, r.upper, (20, 7))
    J = np.delete(r.jacobian(Q), 2, axis=2)
    assert np.all(np.linalg.matrix_rank(J, tol=1e-9) == 5)


def test_q_at_failure_outside_limits_names_joint(tmp_path):
    from third_party_arms import erd_path

    urdf = erd_path("panda_description/urdf/panda.urdf")
    p = _write(tmp_path, f"'{urdf}'", "failed_joint: J3\nq_at_failure_deg: [0, -45, 0, 10, 0, 90, 45]\n"
               "planning: {tasks: [{goal: [0.3, 0.1, 0.5]}]}\n")
    with pytest.raises(ValueError, match=r"q_at_failure_deg': J4 \(panda_joint4\) = 10 deg is outside its limits"):
        _core.load_scenario(str(p))


def test_threshold_ik_and_branch_fields(tmp_path):
    from third_party_arms import erd_path

    urdf = erd_path("panda_description/urdf/panda.urdf")
    head = "failed_joint: panda_joint3\nq_at_failure_deg: [0, -45, 0, -135, 0, 90, 45]\n"
    tail = "planning: {tasks: [{goal: [0.3, 0.1, 0.5]}]}\n"
    p = _write(tmp_path, f"'{urdf}'", head + tail)
    s = _core.load_scenario(str(p))
    assert s["lock_angle"]["thresholds"] is None and s["lock_angle"]["threshold_rule"] == "relative"
    assert s["lock_angle"]["margin"] == 0.25
    assert s["lock_angle"]["cell"] == 0 and s["lock_angle"]["samples"] == 0 and s["map"]["cell"] == 0
    assert s["map"]["mode"] == "fixed-attitude-branch"
    p = _write(tmp_path, f"'{urdf}'", head + "lock_angle: {thresholds: {top_fraction: 0.25}, converge: true}\n"
               "ik: {multistart_seeds: 50, sweep_samples: 60}\n"
               "map: {branch: {max_step_deg: 10, start_step: 0.005, start_attitude_step_deg: 1, "
               "start_joint_step_deg: 3}}\n" + tail)
    s = _core.load_scenario(str(p))
    assert s["lock_angle"]["top_fraction"] == 0.25 and s["lock_angle"]["converge"]
    assert s["lock_angle"]["threshold_rule"] == "top_fraction"
    assert s["ik"] == {"multistart_seeds": 50, "sweep_samples": 60}
    b = s["map"]["branch"]
    assert b["max_step"] == pytest.approx(np.radians(10)) and b["start_step"] == 0.005
    assert b["start_attitude_step"] == pytest.approx(np.radians(1)) and b["start_joint_step"] == pytest.approx(np.radians(3))
    p = _write(tmp_path, f"'{urdf}'", head + "lock_angle: {thresholds: {margin: 0.4}}\n" + tail)
    s = _core.load_scenario(str(p))
    assert s["lock_angle"]["margin"] == 0.4 and s["lock_angle"]["threshold_rule"] == "relative"
    p = _write(tmp_path, f"'{urdf}'", head + "lock_angle: {thresholds: {manipulability: 0.01}}\n" + tail)
    assert _core.load_scenario(str(p))["lock_angle"]["thresholds"] == (0.01, 9, 0.85)
    for bad, field in [("lock_angle: {thresholds: {top_fraction: 0.2, manipulability: 1}}", "lock_angle.thresholds"),
                       ("lock_angle: {thresholds: {top_fraction: 0}}", "lock_angle.thresholds.top_fraction"),
                       ("lock_angle: {thresholds: {margin: 1}}", "lock_angle.thresholds.margin"),
                       ("lock_angle: {thresholds: {margin: 0.2, top_fraction: 0.1}}", "lock_angle.thresholds"),
                       ("ik: {multistart_seeds: 0}", "ik.multistart_seeds"),
                       ("ik: {seeds: 3}", "ik.seeds"),
                       ("map: {branch: {max_step_deg: -1}}", "map.branch.max_step_deg"),
                       ("map: {branch: {step: 1}}", "map.branch.step")]:
        p = _write(tmp_path, f"'{urdf}'", head + bad + "\n" + tail)
        with pytest.raises(ValueError, match=field):
            _core.load_scenario(str(p))
