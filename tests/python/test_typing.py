"""Types: the package ships its C++ module's stubs and py.typed, and mypy passes on the package
and on the documentation's examples (each file's python blocks, in order, as one module).

Slow tier: a cold mypy run over numpy's stubs takes tens of seconds."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import freeswing as fs

from test_doc_examples import DOCS, blocks

pytestmark = pytest.mark.slow
PKG = Path(fs.__file__).resolve().parent
REPO = Path(__file__).resolve().parents[2]


def test_stubs_and_py_typed_are_shipped():
    assert (PKG / "py.typed").exists()
    stub = (PKG / "_core.pyi").read_text()
    for name in ("class PlanResult", "class PlanRequest", "class LockAngleResult", "def plan(",
                 "class TreatmentResult"):
        assert name in stub
    assert "freeswing::" not in stub and "Eigen::" not in stub  # no C++ type left in a signature


def mypy(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    # An installed package (CI) is found by mypy in site-packages; run from a neutral folder
    # then, since a cwd of site-packages makes every module there look like the user's own.
    if PKG.parent.name in ("site-packages", "dist-packages"):
        cwd = Path(args[args.index("--cache-dir") + 1]).parent
    return subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(REPO / "pyproject.toml"),
                           "--no-error-summary", *args], cwd=cwd, capture_output=True, text=True, timeout=900)


def test_mypy_passes_on_the_package(tmp_path):
    p = mypy("--cache-dir", str(tmp_path / "cache"), "-p", "freeswing", cwd=PKG.parent)
    assert p.returncode == 0, p.stdout + p.stderr


def test_mypy_passes_on_the_doc_examples(tmp_path):
    files = []
    for doc in DOCS:
        code = [c for _, c in blocks(doc, "python")]
        if code:
            f = tmp_path / f"doc_{doc.stem}.py"
            f.write_text("\n".join(code))
            files.append(str(f))
    p = mypy("--cache-dir", str(tmp_path / "cache"), *files, cwd=PKG.parent)
    assert p.returncode == 0, p.stdout + p.stderr
