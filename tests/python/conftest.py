import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import freeswing as fs


@pytest.fixture(scope="session")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


@pytest.fixture(scope="session")
def canadarm2():
    return fs.Robot.from_file(str(fs.data_path("robots", "canadarm2.yaml")))


@pytest.fixture(scope="session")
def canadarm2_urdf():
    return fs.Robot.from_file(str(fs.data_path("robots", "canadarm2.urdf")))


def random_q(robot, n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.n))


# --- the treatment, once per session --------------------------------------------------------
# The default tier treats a test-sized copy of the paper's case (same arm, failure, tasks and
# checks; few samples, 1 m cells, a narrow lock-angle range); the slow tier also treats the full
# packaged scenario. Tests that need a treated run take one of these fixtures: no scenario is
# treated twice in a session.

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
# The arm's self-collision (end link against the booms, docs/collision.md) empties the 'far'
# goal's cell on this coarse branch map; the tests of this case do not depend on it.
collision: {{self: false}}
"""


@pytest.fixture(scope="session")
def tiny_scenario(tmp_path_factory):
    p = tmp_path_factory.mktemp("tiny") / "tiny_j2.yaml"
    p.write_text(TINY.format(robot=fs.data_path("robots", "ssrms_bupt.yaml")))
    return p


@pytest.fixture(scope="session")
def tiny_treatment(tiny_scenario, tmp_path_factory):
    """The Treatment freeswing.treat returns on the test-sized scenario (interactive report)."""
    out = tmp_path_factory.mktemp("tiny_treated")
    t = fs.treat(tiny_scenario, out)
    assert t.result.outcome.name == "done", t.result.message
    return t


@pytest.fixture(scope="session")
def tiny_treated(tiny_treatment):
    """(folder, summary) of that run: the summary as written (summary.json read back), with the
    written files' names under "files"."""
    t = tiny_treatment
    return Path(t.folder), dict(t.summary(), files=list(t.files))


@pytest.fixture(scope="session")
def tiny_result(tiny_scenario):
    """The typed TreatmentResult of the test-sized scenario (_core.treat, nothing written)."""
    return fs._core.treat(str(tiny_scenario), str(fs.data_path()))


@pytest.fixture(scope="session")
def paper_treated(tmp_path_factory):
    """(folder, summary) of `freeswing demo`: the full packaged paper scenario (slow tier)."""
    out = tmp_path_factory.mktemp("paper_treated")
    p = subprocess.run([sys.executable, "-m", "freeswing.cli", "demo", "--out", str(out)],
                       capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout + p.stderr
    return out, json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="session", params=["tiny", pytest.param("paper", marks=pytest.mark.slow)])
def treated(request):
    """(scenario file, folder, summary): the same checks on the test-sized and (slow tier) the
    full paper scenario."""
    if request.param == "tiny":
        return (request.getfixturevalue("tiny_scenario"), *request.getfixturevalue("tiny_treated"))
    return (fs.data_path("scenarios", "paper_j2.yaml"), *request.getfixturevalue("paper_treated"))


# --- the default tier's budget ---------------------------------------------------------------
# The rule: the README's test command (the default tier) answers in <= 90 s on 2 cores, so every
# test in it costs well under TEST_BUDGET_CPU_S seconds of CPU (its own, its threads' and its
# subprocesses'; a session fixture is charged to the first test that uses it). Anything longer
# belongs to the slow tier (@pytest.mark.slow) or needs a test-sized input. CPU time, unlike wall
# time, barely depends on how busy the machine is. The summary lists the dearest tests; with
# FREESWING_TIER_STRICT=1 a default-tier run fails when a test or the whole tier is over budget.
TEST_BUDGET_CPU_S = 5.0
TIER_BUDGET_CPU_S = 150.0
_COST: dict = {}


def _cpu_s() -> float:
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    t0, c0 = time.perf_counter(), _cpu_s()
    yield
    _COST[item.nodeid] = (_cpu_s() - c0, time.perf_counter() - t0)


def _default_tier(config) -> bool:
    return "not slow" in (config.getoption("markexpr") or "")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not _COST or not _default_tier(config):
        return
    cpu = sum(c for c, _ in _COST.values())
    wall = sum(w for _, w in _COST.values())
    over = sorted(((c, w, n) for n, (c, w) in _COST.items() if c > TEST_BUDGET_CPU_S), reverse=True)
    tr = terminalreporter
    tr.section("default-tier budget")
    tr.write_line(f"{len(_COST)} tests: {cpu:.1f} s CPU (budget {TIER_BUDGET_CPU_S:g} s), {wall:.1f} s wall, "
                  f"load average {os.getloadavg()[0]:.1f}")
    for c, w, n in sorted(((c, w, n) for n, (c, w) in _COST.items()), reverse=True)[:10]:
        tr.write_line(f"  {c:6.1f} s CPU {w:6.1f} s wall  {n}")
    if over:
        tr.write_line(f"over {TEST_BUDGET_CPU_S:g} s CPU each (make them test-sized or mark them slow): "
                      + ", ".join(n for _, _, n in over))
    if _over_budget(config):
        tr.write_line("FREESWING_TIER_STRICT: the default tier is over its budget", red=True)


def _over_budget(config) -> bool:
    if os.environ.get("FREESWING_TIER_STRICT") != "1" or not _COST or not _default_tier(config):
        return False
    return (any(c > TEST_BUDGET_CPU_S for c, _ in _COST.values())
            or sum(c for c, _ in _COST.values()) > TIER_BUDGET_CPU_S)


def pytest_sessionfinish(session, exitstatus):
    if _over_budget(session.config) and exitstatus == 0:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
