"""The layout's rules, checked on the source: library code never imports the CLI and never
chooses matplotlib's backend (nor pyplot, which would), and no code comment points at documents
outside the repository ("issue N", "SPEC §")."""
from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PKG = REPO / "python" / "freeswing"  # the source tree (what the package ships)


def library_modules():
    """(path, dotted name) of every module of the package outside freeswing.cli (and __main__,
    the command line's entry point)."""
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        if parts[:2] != ("freeswing", "cli") and parts != ("freeswing", "__main__"):
            yield p, ".".join(parts)


def imported(path: Path, module: str) -> set[str]:
    """Every module an import statement in the file names (function-level ones too), absolute."""
    out = set()
    pkg = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = pkg.split(".")
            if node.level:
                base = base[:len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            out.add(name)
            out.update(f"{name}.{a.name}" for a in node.names)
    return out


def test_library_never_imports_the_cli():
    mods = list(library_modules())
    assert len(mods) > 30  # the walk found the package
    bad = {m: sorted(i for i in imported(p, m) if i == "freeswing.cli" or i.startswith("freeswing.cli."))
           for p, m in mods}
    assert not {m: v for m, v in bad.items() if v}


def test_library_never_touches_the_backend_or_pyplot():
    bad = []
    for p, m in library_modules():
        names = imported(p, m)
        if any(n == "matplotlib.pyplot" or n.endswith(".pyplot") for n in names):
            bad.append(f"{m}: imports pyplot")
        if re.search(r"matplotlib\.use\(|\.switch_backend\(|MPLBACKEND", p.read_text()):
            bad.append(f"{m}: sets the backend")
    assert not bad


def test_importing_and_drawing_leaves_the_backend_alone(tmp_path):
    """At run time: every library module imported and a static figure drawn, with a backend the
    user chose: the backend is still the user's and pyplot was never loaded."""
    names = [m for _, m in library_modules()]
    code = f"""
import importlib, sys
import matplotlib
matplotlib.use("svg")
for name in {names!r}:
    importlib.import_module(name)
import numpy as np
from freeswing.plots.mpl import figure, save
fig = figure()
fig.add_subplot().plot(np.arange(3))
save(fig, {str(tmp_path / "f.png")!r})
assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
assert "matplotlib.pyplot" not in sys.modules
assert not [m for m in sys.modules if m.startswith("freeswing.cli")]
"""
    # The child imports the freeswing this session imports (the source tree with a built _core
    # in a dev build, the installed package in CI), not the bare source tree.
    import freeswing

    here = str(Path(freeswing.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": here + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_no_comment_points_outside_the_repository():
    pat = re.compile(r"SPEC\s*§|\bissue\s+#?\d+|\bissues?\s+\d+\s+(?:point|item)", re.I)
    hits = []
    for folder in ("cpp", "python", "apps", "bench", "tests", "tools"):
        for p in (REPO / folder).rglob("*"):
            if p.suffix not in (".cpp", ".hpp", ".h", ".py", ".sh", ".txt", ".cmake") or p == Path(__file__):
                continue
            for k, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
                if pat.search(line):
                    hits.append(f"{p.relative_to(REPO)}:{k}: {line.strip()}")
    assert not hits


def test_one_meaning_of_a_degree():
    """Degrees and radians convert through core/units.hpp only (kRadPerDeg, kDegPerRad): no C++
    file defines a constant of its own named kDeg (it once meant pi/180 in three files and 180/pi
    in another)."""
    pat = re.compile(r"\b(?:constexpr|const)\s+double\s+k[A-Za-z]*Deg[A-Za-z]*\s*=")
    units = REPO / "cpp" / "include" / "freeswing" / "core" / "units.hpp"
    hits = []
    for folder in ("cpp", "apps", "bench", "tests"):
        for p in (REPO / folder).rglob("*"):
            if p.suffix not in (".cpp", ".hpp", ".h") or p == units:
                continue
            for k, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
                if pat.search(line) or re.search(r"\bkDeg\b", line):
                    hits.append(f"{p.relative_to(REPO)}:{k}: {line.strip()}")
    assert not hits
    assert "kRadPerDeg = kPi / 180.0" in units.read_text() and "kDegPerRad = 180.0 / kPi" in units.read_text()


# --- Python: module boundaries ---------------------------------------------------------------
def all_modules():
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent).with_suffix("")
        yield p, ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)


def test_no_private_name_is_imported_from_another_module():
    """A name with a leading underscore is its module's own (the compiled _core aside)."""
    bad = []
    for p, m in all_modules():
        for node in ast.walk(ast.parse(p.read_text(), str(p))):
            if isinstance(node, ast.ImportFrom):
                bad += [f"{m}: from {'.' * node.level}{node.module or ''} import {a.name}" for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__") and a.name != "_core"]
    assert not bad


def test_figures_are_called_not_looked_up_by_name():
    for p in sorted((PKG / "report").rglob("*.py")) + sorted((PKG / "plots").rglob("*.py")):
        # importlib.util.find_spec (where plotly.js is) is a location, not a lookup of code to run
        assert not re.search(r"importlib\.import_module|__import__\(|getattr\(\s*import", p.read_text()), p


def test_planner_labels_and_colours_live_in_one_place():
    """The paper's planner names and the paths' colours are planner_style.py's: no other module
    spells the table again (a label used as a key or a colour beside it)."""
    own = PKG / "plots" / "planner_style.py"
    pat = re.compile(r"""["']astar(?:-ikpi)?["']\s*:\s*["']|["'](?:improved|traditional) A\*[^"']*["']\s*:\s*\(""")
    hits = [str(p.relative_to(REPO)) for p in sorted(PKG.rglob("*.py")) if p != own and pat.search(p.read_text())]
    assert not hits
    assert pat.search(own.read_text())


# --- C++: layers -----------------------------------------------------------------------------
# core <- stages <- pipeline <- bindings (and apps, and the umbrella header freeswing.hpp).
CPP_LAYER = {"core": 0, "collision": 1, "ik": 1, "lock_angle": 1, "dwwikp": 1, "dynamics": 1, "planning": 1,
             "trajectory": 1, "pipeline": 2}


def cpp_layer(path: Path):
    """(layer, folder) of a C++ file of the library, its bindings or its apps; None elsewhere."""
    rel = path.relative_to(REPO).parts
    if rel[:2] == ("cpp", "bindings") or rel[0] == "apps" or rel[-1] == "freeswing.hpp":
        return 3, rel[-2]
    folder = rel[3] if rel[:3] == ("cpp", "include", "freeswing") else rel[2] if rel[:2] == ("cpp", "src") else None
    return (CPP_LAYER[folder], folder) if folder in CPP_LAYER else None


def test_no_cpp_include_runs_upward_and_detail_is_gone():
    assert not (REPO / "cpp" / "src" / "detail").exists()
    bad, seen = [], 0
    for p in sorted((REPO / "cpp").rglob("*")) + sorted((REPO / "apps").rglob("*")):
        if p.suffix not in (".cpp", ".hpp"):
            continue
        mine = cpp_layer(p)
        assert mine is not None, f"{p.relative_to(REPO)}: a C++ file outside the layers' folders"
        for inc in re.findall(r'#include "([^"]+)"', p.read_text()):
            parts = inc.split("/")
            folder = parts[1] if parts[0] == "freeswing" and len(parts) > 2 else parts[0] if len(parts) > 1 else None
            if folder is None:  # beside the file (bindings.hpp) or the umbrella header
                continue
            assert folder in CPP_LAYER, f"{p.relative_to(REPO)}: #include \"{inc}\": no such layer"
            seen += 1
            if CPP_LAYER[folder] > mine[0]:
                bad.append(f"{p.relative_to(REPO)} ({mine[1]}) includes {inc}")
    assert seen > 300 and not bad, bad
