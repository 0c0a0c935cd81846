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
