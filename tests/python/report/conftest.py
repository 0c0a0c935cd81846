"""A test-sized treatment run shared by the report tests: the paper's case (ssrms_bupt, J2
free-swinging) with few samples, 1 m cells and a narrow lock-angle range, two tasks."""
import pytest

import freeswing as fs

TINY = """name: tiny_j2
description: test-sized paper case
robot: {robot}
failed_joint: J2
q_at_failure_deg: [115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347]
dq_at_failure_deg_s: [0, 4, 0, 0, 0, 0, 0]
seed: 1
lock_angle:
  step_deg: 2
  range_deg: [86, 98]
  thresholds: {{manipulability: 100, condition_number: 9, min_singular_value: 0.85}}
  samples: 5000
  seeds: 1
  cell: 1.0
adjustment:
  controller: pd-shooting
  dt: 0.004
map:
  mode: fixed-attitude-branch
  cell: 1.0
  samples: 20000
planning:
  planner: astar-ikpi
  compare_with: [astar]
  r: 5
  u_min: 1.2
  reduce: true
  tasks:
    - {{name: near, goal: [4.50, 2.40, 0.30]}}
    - {{name: far, goal: [2.0, 4.0, 2.0]}}
trajectory: {{ds: 0.05, dt: 0.2, path_tolerance: 0.001}}
"""


@pytest.fixture(scope="session")
def tiny_scenario(tmp_path_factory):
    p = tmp_path_factory.mktemp("tiny") / "tiny_j2.yaml"
    p.write_text(TINY.format(robot=fs.data_path("robots", "ssrms_bupt.yaml")))
    return p


@pytest.fixture(scope="session")
def tiny_html(tiny_scenario, tmp_path_factory):
    """(folder, summary) of the tiny run with the interactive report."""
    out = tmp_path_factory.mktemp("tiny_html")
    s = fs.treat(tiny_scenario, out, figures="html")
    assert s["status"] == "done", s["message"]
    return out, s


@pytest.fixture(scope="session")
def tiny_data(tiny_html):
    from freeswing.report import RunData

    return RunData.from_folder(tiny_html[0], fs.data_path("robots", "ssrms_bupt.yaml"))
