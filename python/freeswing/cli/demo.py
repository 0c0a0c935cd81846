"""The main job on the built-in reference scenario: the paper's case (ssrms_bupt, J2
free-swinging; data/scenarios/paper_j2.yaml), treated end to end into ./freeswing-demo."""
from __future__ import annotations

HELP = "run the whole treatment on the built-in paper scenario into ./freeswing-demo"


def add_arguments(p) -> None:
    from .treat import add_figure_arguments

    p.add_argument("--out", default="freeswing-demo", help="output folder (default ./freeswing-demo)")
    add_figure_arguments(p)


def run(args) -> int:
    from .. import data_path
    from ..progress import Progress
    from ..treatment import treat
    from .treat import figure_mode, print_summary

    with Progress("demo") as bar:
        t = treat(data_path("scenarios", "paper_j2.yaml"), args.out, progress=bar, figures=figure_mode(args),
                  workers=args.figure_workers)
    print_summary(t, args.out)
    return int(t.result.status)
