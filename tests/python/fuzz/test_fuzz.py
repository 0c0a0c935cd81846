"""Mutation fuzzing of robot files (YAML DH, URDF), scenarios and atlas files (fuzzer.py): every mutated file
is accepted (finite FK, positive-definite mass matrix; or every pre-work check of the treatment
passes) or refused with a freeswing.InputError naming the file; never another exception type, a
signal or a hang. A fixed-seed corpus in the default tier, 10 000 files in the slow tier."""
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import fuzzer  # noqa: E402


def _run(n, seed, tmp_path):
    cases = fuzzer.generate(n, seed, tmp_path)
    rep = fuzzer.run(cases)
    detail = "\n".join(f"case {c.index} ({c.kind} from {c.seed}, {c.path}): {what}: {msg}"
                       for c, what, msg in rep.findings[:20])
    assert not rep.findings, rep.summary() + "\n" + detail
    assert rep.cases == len(cases) and len(cases) > n
    # The corpus is not trivial: both outcomes occur, for every kind of file.
    assert rep.accepted > n // 20 and rep.refused > n // 4, rep.summary()
    for kind in ("robot", "scenario", "atlas"):
        assert any(c.kind == kind for c in cases), kind
    print(rep.summary())  # the counts (pytest -s)
    return rep


def test_fuzz_fixed_corpus(tmp_path):
    _run(200, 1, tmp_path)


@pytest.mark.slow
def test_fuzz_10000_files(tmp_path):
    _run(10_000, 2, tmp_path)


def test_the_fuzzer_sees_crashes_and_hangs(tmp_path):
    """The driver records a silent worker (case 0 sleeps) and a dying one (case 1 raises SIGSEGV
    in the self-test mode) as findings, and goes on with a new worker."""
    cases = fuzzer.generate(3, 5, tmp_path)[:3]  # the robot and scenario cases
    rep = fuzzer.run(cases, timeout_s=3, env={**os.environ, "FREESWING_FUZZ_SELFTEST": "1"})
    assert rep.cases == 3
    assert sorted(w for _, w, _ in rep.findings) == ["crash (signal 11)", "hang"], rep.findings
    assert rep.accepted + rep.refused == 1
