"""Third-party 7-DOF arms for the IK tests and benchmarks: Panda and xArm7 from pip
`example-robot-data` (tests/python/third_party_arms.py: the unmodified URDFs, side subtrees
lumped by the loader) and the KUKA iiwa 14 from its published DH (data/robots/kuka_iiwa14.yaml)."""
import sys
from pathlib import Path

import freeswing as fs

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import third_party_arms  # noqa: E402


def load(name):
    """A freeswing Robot for 'panda', 'xarm7' or 'iiwa'."""
    if name == "iiwa":
        return fs.Robot.from_file(str(fs.data_path("robots", "kuka_iiwa14.yaml")))
    return third_party_arms._load(name)
