"""The ``freeswing`` command line. Each subcommand lives in its own module under
``freeswing.cli`` and registers itself in COMMANDS below."""
from __future__ import annotations

import argparse
import sys

from .._core import InputError

# name → module path; each module defines add_arguments(parser) and run(args) -> int.
COMMANDS = {
    "info": "freeswing.cli.info",
    "demo": "freeswing.cli.demo",
    "lock-angle": "freeswing.cli.lock_angle",
    "treat": "freeswing.cli.treat",
    "report": "freeswing.cli.report",
    "map": "freeswing.cli.map",
    "plan": "freeswing.cli.plan",
    "compare": "freeswing.cli.compare",
    "adjust": "freeswing.cli.adjust",
    "atlas": "freeswing.cli.atlas",
}


def build_parser() -> argparse.ArgumentParser:
    import importlib

    parser = argparse.ArgumentParser(
        prog="freeswing",
        description="Free-swinging joint failure treatment for redundant space manipulators.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, modname in COMMANDS.items():
        mod = importlib.import_module(modname)
        p = sub.add_parser(name, help=mod.HELP, description=mod.__doc__)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except (InputError, ValueError, FileNotFoundError, IsADirectoryError, NotADirectoryError) as e:
        print(f"freeswing {args.command}: error: {_safe(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"freeswing {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # never a traceback: a one-line internal error (FREESWING_DEBUG=1 shows it)
        import os

        if os.environ.get("FREESWING_DEBUG"):
            raise
        print(f"freeswing {args.command}: internal error: {type(e).__name__}: {_safe(e)}", file=sys.stderr)
        return 1


def _safe(e: BaseException) -> str:
    """The message with bytes that are not UTF-8 shown as \\xNN (surrogate escapes included)."""
    return str(e).encode("utf-8", "backslashreplace").decode("utf-8")
