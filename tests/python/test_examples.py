"""examples/: every Python example runs as written and checks its own result (each ends with an
assert against an independent fact: FK of the chosen configuration, finite differences of the
written positions, the straight line); the C++ example is a ctest (example_treat_scenario)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

import freeswing as fs

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((REPO / "examples" / "python").glob("*.py"))


def test_there_is_an_example_per_stage():
    assert {p.stem for p in EXAMPLES} >= {"lock_angle_study", "adjustment", "dwwikp_map", "planning",
                                          "trajectory", "treatment"}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(path, tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(fs.__file__).resolve().parent.parent), os.environ.get("PYTHONPATH", "")])}
    r = subprocess.run([sys.executable, str(path)], cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.strip()  # it says what it found
