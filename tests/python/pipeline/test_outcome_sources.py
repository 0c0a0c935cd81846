"""Bad input is an InputError; a finding is an Outcome. A stage that cannot do what is asked
(a controller refusing a target, a healthy-joint motion over its limits, a branch that cannot be
mapped, a start or goal the map cannot use) says so in its result (`refusal`, `infeasible`), and
treat() gathers those into TreatmentResult.outcome. This checks the source: no C++ code catches an
InputError and makes something other than a (re-worded) InputError of it, the apps only turn one
into exit status 2 (bad input), and Python catches one only in the CLI's top level."""
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]


def outcome_catches(text: str) -> list[tuple[int, str]]:
    """(line, body) of each `catch (const InputError& ...) { body }` that does not throw (or
    fail(), the readers' way of throwing an InputError naming the field)."""
    out = []
    for m in re.finditer(r"catch \(const (?:freeswing::)?(?:InputError|InfeasibleError)&[^)]*\) \{", text):
        depth, i = 1, m.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        body = text[m.end():i - 1]
        if not re.search(r"\bthrow\b|\bfail\(", body):
            out.append((text.count("\n", 0, m.start()) + 1, body))
    return out


def sources(*dirs: str, exts=(".cpp", ".hpp")):
    for d in dirs:
        for p in sorted((REPO / d).rglob("*")):
            if p.suffix in exts:
                yield p


def test_the_library_and_bindings_make_no_outcome_of_an_input_error():
    bad = [f"{p.relative_to(REPO)}:{line}" for p in sources("cpp")
           for line, _ in outcome_catches(p.read_text())]
    assert bad == [], f"return an outcome (refusal / infeasible), do not catch InputError: {bad}"


def test_the_checker_sees_a_catch_that_makes_an_outcome():
    made = "try { f(); } catch (const InputError& e) {\n  R.status = 3;\n  R.message = e.what();\n}"
    rethrown = "try { f(); } catch (const InputError& e) { throw InputError(std::string(\"x: \") + e.what()); }"
    assert [line for line, _ in outcome_catches(made)] == [1]
    assert outcome_catches(rethrown) == []


def test_the_apps_turn_an_input_error_into_bad_input_only():
    for p in sources("apps"):
        for line, body in outcome_catches(p.read_text()):
            assert re.search(r"\breturn 2;", body), f"{p.relative_to(REPO)}:{line}: exit 2 (bad input) only"


def test_no_infeasible_error_is_left():
    # A finding is a result field now; the exception type that said "infeasible" is gone.
    for p in sources("cpp", "apps"):
        assert "InfeasibleError" not in p.read_text(), p


def test_python_catches_an_input_error_only_at_the_cli_top_level():
    for p in sorted((REPO / "python" / "freeswing").rglob("*.py")):
        if re.search(r"except[^:\n]*InputError", p.read_text()):
            assert p.relative_to(REPO).as_posix() == "python/freeswing/cli/__init__.py", p
