"""Bad input is an InputError; a finding is an Outcome. This checks the source for the places
that catch an InputError (or InfeasibleError, one of them) and make a finding of it instead of
passing it on: none in the atlas (its rows are treat()'s outcomes), and in treat() no more than
the five left to remove (the passive stage's controller refusing a target, the healthy-joint
stage, the map's InfeasibleError, a task's planning, the corner-cutting probe), and in the
adjustment's search over active joints no more than two, so that a new one fails here."""
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]


def outcome_catches(path: Path) -> list[int]:
    """Line numbers of `catch (const InputError|InfeasibleError ...)` blocks that neither throw nor
    fail() (the readers' way of throwing an InputError naming the field)."""
    text = path.read_text()
    out = []
    for m in re.finditer(r"catch \(const (InputError|InfeasibleError)&[^)]*\) \{", text):
        depth, i = 1, m.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        if not re.search(r"\bthrow\b|\bfail\(", text[m.end():i]):  # fail(): a reader's throw
            out.append(text.count("\n", 0, m.start()) + 1)
    return out


def test_the_atlas_turns_no_input_error_into_a_row_outcome():
    for p in (REPO / "python" / "freeswing" / "atlas").glob("*.py"):
        assert not re.search(r"except[^:\n]*InputError", p.read_text()), p


def test_treat_makes_no_new_outcome_of_an_input_error():
    sites = outcome_catches(REPO / "cpp" / "src" / "pipeline" / "treatment.cpp")
    assert len(sites) <= 5, f"treatment.cpp lines {sites}: return an Outcome, do not catch InputError"
    for f in ("scenario.cpp", "treatment_report.cpp"):
        assert outcome_catches(REPO / "cpp" / "src" / "pipeline" / f) == [], f
    # The adjustment's search over (controller, active joint): one controller's refusal of one
    # joint is recorded as that attempt's reason, and the closest angle of a refused attempt is
    # best effort. Both go when the controllers return an outcome instead of throwing.
    sites = outcome_catches(REPO / "cpp" / "src" / "pipeline" / "adjustment.cpp")
    assert len(sites) <= 2, f"adjustment.cpp lines {sites}: return an Outcome, do not catch InputError"
