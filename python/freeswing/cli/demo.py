"""The main job on the built-in reference scenario: the paper's case (ssrms_bupt, J2
free-swinging; data/scenarios/paper_j2.yaml), treated end to end into ./freeswing-demo."""
from __future__ import annotations

HELP = "run the whole treatment on the built-in paper scenario into ./freeswing-demo"


def add_arguments(p) -> None:
    p.add_argument("--out", default="freeswing-demo", help="output folder (default ./freeswing-demo)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")


def run(args) -> int:
    from .. import data_path
    from ..progress import Progress
    from ..treatment import treat
    from .treat import print_summary

    bar = Progress("demo")
    s = treat(data_path("scenarios", "paper_j2.yaml"), args.out, progress=bar, figures=not args.no_figures)
    bar.close()
    print_summary(s, args.out)
    return int(s["exit_code"])
