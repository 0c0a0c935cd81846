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


@pytest.mark.parametrize("doc", [p.name for p in DOCS if blocks(p, "bash")])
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
