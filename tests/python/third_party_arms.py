"""Third-party arms for the tests: the unmodified URDFs of pip `example-robot-data` (a test
dependency, installed by tools/setup.sh)."""
from __future__ import annotations

import functools
from importlib import metadata
from pathlib import Path

import freeswing as fs


def erd_path(rel: str) -> Path:
    """A file of example-robot-data's robots folder, e.g. 'panda_description/urdf/panda.urdf'."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as e:  # a test dependency: say how to get it
        raise RuntimeError("pip package example-robot-data is missing (tools/setup.sh installs it)") from e
    p = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")) / rel
    if not p.exists():
        raise RuntimeError(f"example-robot-data has no {rel} (looked in {p})")
    return p


# name → (file, base_link, tip_link): the chains the tests use.
CHAINS = {
    "panda": ("panda_description/urdf/panda.urdf", None, None),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None, None),
}


@functools.lru_cache(maxsize=None)
def _load(name: str):
    rel, base, tip = CHAINS[name]
    return fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)


def erd_robots() -> dict:
    return {name: _load(name) for name in CHAINS}
