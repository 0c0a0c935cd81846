"""The robot arguments every subcommand that loads a robot shares: the file and, for a URDF tree,
the base and tip links of the chain."""
from __future__ import annotations


def add_robot_arguments(p) -> None:
    p.add_argument("--robot", required=True, help="robot file (.yaml DH or .urdf)")
    p.add_argument("--base-link", default=None,
                   help="URDF: the chain's base link (default: the root link)")
    p.add_argument("--tip-link", default=None,
                   help="URDF: the chain's tip link (default: the only leaf a chain of revolute "
                        "joints ends at)")


def load_robot(args):
    from .. import Robot

    return Robot.from_file(args.robot, base_link=args.base_link, tip_link=args.tip_link)
