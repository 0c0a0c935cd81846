"""Every example in README.md and docs/*.md runs as written: the ```python blocks of a file in
order, in one session (one namespace) per file, and its ```bash blocks as shell commands, in a
scratch folder where `data/` is the package's data folder. A block preceded by the comment
`<!-- doc-test: skip (reason) -->` is not run (installing the machine, running the whole suite);
```yaml blocks are parsed, and a scenario among them is read by the core's scenario reader;
```text blocks are synopses (an API's signatures, a file's layout), not examples. Any other block
(another language, or none named) fails the test: every block is one of these."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import freeswing as fs
from freeswing.data import data_dir

REPO = Path(__file__).resolve().parents[2]
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
FENCE = re.compile(r"(<!-- doc-test: skip[^>]*-->\s*\n)?```(\w*)[^\n]*\n(.*?)```", re.S)
LANGS = {"python", "bash", "yaml", "text"}


def blocks(path: Path, lang: str) -> list[tuple[int, str]]:
    """(line, code) of the file's blocks in `lang`, in order, without the skipped ones."""
    text = path.read_text()
    out = []
    for m in FENCE.finditer(text):
        if m.group(2) == lang and not m.group(1):
            out.append((text[:m.start(3)].count("\n") + 1, m.group(3)))
    return out


def scratch(tmp_path: Path) -> Path:
    (tmp_path / "data").symlink_to(data_dir(), target_is_directory=True)
    return tmp_path


@pytest.mark.parametrize("doc", [p.name for p in DOCS if blocks(p, "python")])
def test_python_examples_run(doc, tmp_path, monkeypatch):
    path = next(p for p in DOCS if p.name == doc)
    monkeypatch.chdir(scratch(tmp_path))
    session: dict = {"__name__": f"doc_{path.stem}"}
    for line, code in blocks(path, "python"):
        try:
            exec(compile(code, f"{path.relative_to(REPO)}:{line}", "exec"), session)
        except Exception as e:  # name the block, keep the traceback
            raise AssertionError(f"{path.name}, the python block at line {line} fails: {e!r}") from e


def app_dir() -> str:
    """Where the compiled apps of the freeswing under test are."""
    from_source = Path(fs.__file__).resolve().is_relative_to(REPO / "python")
    return str(REPO / "build" / "dev") if from_source else str(Path(sys.executable).parent)


# README's shell blocks (treatments and an atlas of the packaged arm: 6 s of CPU) in the slow tier,
# the docs' in the default one.
@pytest.mark.parametrize("doc", [pytest.param(p.name, marks=pytest.mark.slow) if p.name == "README.md" else p.name
                                 for p in DOCS if blocks(p, "bash")])
def test_shell_examples_run(doc, tmp_path):
    path = next(p for p in DOCS if p.name == doc)
    cwd = scratch(tmp_path)
    env = dict(os.environ, PATH=app_dir() + os.pathsep + os.environ["PATH"],
               PYTHONPATH=os.pathsep.join([str(Path(fs.__file__).resolve().parents[1]),
                                           os.environ.get("PYTHONPATH", "")]))
    # `freeswing` is this Python's freeswing, whether or not the console script is installed.
    prelude = f'set -euo pipefail\nfreeswing() {{ "{sys.executable}" -m freeswing.cli "$@"; }}\n'
    for line, code in blocks(path, "bash"):
        p = subprocess.run(["bash", "-c", prelude + code], cwd=cwd, env=env, capture_output=True, text=True,
                           timeout=300)
        assert p.returncode == 0, f"{path.name}, the bash block at line {line} exits {p.returncode}:\n{p.stderr}"


def test_every_block_is_run_or_checked():
    bad = []
    for path in DOCS:
        text = path.read_text()
        for m in FENCE.finditer(text):
            if m.group(2) not in LANGS:
                bad.append(f"{path.name}:{text[:m.start()].count(chr(10)) + 1}: ```{m.group(2)}")
    assert not bad, "blocks neither run nor checked (tag them python, bash, yaml or text): " + ", ".join(bad)


@pytest.mark.parametrize("doc", [p.name for p in DOCS if blocks(p, "yaml")])
def test_yaml_examples_parse(doc, tmp_path):
    import yaml

    from freeswing import _core

    path = next(p for p in DOCS if p.name == doc)
    for line, code in blocks(path, "yaml"):
        d = yaml.safe_load(code)
        assert isinstance(d, dict), f"{path.name}:{line}: not a mapping"
        # A whole scenario (not a snippet naming the user's own robot file): the core reads it, its
        # robot relative to it as packaged.
        if "failed_joint" in d and "q_at_failure_deg" in d and isinstance(d.get("robot"), str):
            (tmp_path / "robots").symlink_to(data_dir() / "robots", target_is_directory=True)
            (tmp_path / "scenarios").mkdir()
            f = tmp_path / "scenarios" / "example.yaml"
            f.write_text(code)
            s = _core.load_scenario(str(f), str(data_dir()))
            assert s["failed_joint"] == d["failed_joint"]


def _source_text() -> str:
    """Every tracked file outside the docs (code, stubs, data, tests, CI), with its path."""
    files = subprocess.run(["git", "ls-files", "cpp", "python", "apps", "data", "tools", "bench", "examples",
                            "tests", ".ci"], cwd=REPO, capture_output=True, text=True).stdout.split()
    this = Path(__file__).resolve()
    return "\n".join(f + "\n" + (REPO / f).read_text(errors="ignore") for f in files
                     if (REPO / f).is_file() and (REPO / f).resolve() != this)


# Names in the docs' prose that are symbols of the method (docs/method.md's equations), not code.
MATH_NAMES = {"q_p0", "q_ref"}


@pytest.mark.skipif(not (REPO / ".git").exists(), reason="needs the source tree")
def test_the_docs_name_only_options_and_symbols_that_exist():
    """A name the docs quote (`snake_case`, `fs.name`, `Class.field`) exists: snake_case names
    somewhere in the code, data or tests (so a removed option still quoted by a doc is caught),
    `fs.x` and `Class.field` as attributes of the package and of its bound classes."""
    import importlib

    text = _source_text()
    stale = []
    for path in DOCS:
        for m in re.finditer(r"`([^`\n]+)`", path.read_text()):
            quoted = m.group(1)
            for name in re.findall(r"(?<![\w./-])([a-z][a-z0-9]*(?:_[a-z0-9]+)+)(?![\w(])", quoted):
                if name not in text and name not in MATH_NAMES:
                    stale.append(f"{path.name}: `{name}`")
            for owner, attr in re.findall(r"(?<![\w/.-])(fs|freeswing|[A-Z][A-Za-z0-9]+)\.([A-Za-z_]\w*)(?![\w.])", quoted):
                if owner in ("fs", "freeswing"):
                    if not hasattr(fs, attr) and importlib.util.find_spec(f"freeswing.{attr}") is None:
                        stale.append(f"{path.name}: `fs.{attr}`")
                    continue
                cls = getattr(fs, owner, None) or getattr(fs._core, owner, None)
                if isinstance(cls, type) and not hasattr(cls, attr):
                    stale.append(f"{path.name}: `{owner}.{attr}`")
    assert not stale, "the docs name what no longer exists: " + ", ".join(sorted(set(stale)))
