"""The report's cost against the computation it reports, measured in the same run
(summary.json ``stage_times_s``: ``figures`` = CSV parsing, every figure and report.html;
``total`` = the C++ pipeline). Target: figures <= 30 % of the compute time on the paper scenario.

    PYTHONPATH=python python bench/bench_report.py [scenario.yaml] [modes...]

Default: the paper scenario, modes html (the default), both, png. Prints one line per mode and
the ratio figures / compute of each.
"""
import os
import sys
import tempfile
import time

import freeswing as fs


def main():
    args = sys.argv[1:]
    scen = args.pop(0) if args and args[0].endswith((".yaml", ".yml")) else str(fs.data_path("scenarios", "paper_j2.yaml"))
    modes = args or ["html", "both", "png"]
    print(f"scenario {scen}, {os.cpu_count()} cores, figure workers "
          f"{os.environ.get('FREESWING_FIGURE_WORKERS', 'default')}")
    for mode in modes:
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            s = fs.treat(scen, out, figures=mode)
            wall = time.perf_counter() - t0
            st = s["stage_times_s"]
            size = sum(os.path.getsize(os.path.join(out, f)) for f in s["files"]) / 2**20
        print(f"figures={mode:5s} compute {st['total']:7.2f} s  figures {st['figures']:6.2f} s  "
              f"ratio {st['figures'] / st['total']:6.1%}  (wall {wall:.1f} s, {len(s['files'])} files, {size:.1f} MiB)")


if __name__ == "__main__":
    main()
