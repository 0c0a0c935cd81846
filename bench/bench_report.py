"""The report's cost against the computation it reports, measured in the same run
(summary.json ``stage_times_s``: ``figures`` = CSV parsing, every figure and report.html;
``total`` = the C++ pipeline). Target: figures <= 30 % of the compute time on the paper scenario.

    PYTHONPATH=python python bench/bench_report.py [scenario.yaml] [modes...]

Default: the paper scenario, modes none (the baseline), html (the default), both, png. Per mode
one line: the stage times and their ratio (the target's measure); the CPU time of the whole call
(this process and the figure processes: robust to other load on the machine), and, against the
``none`` run, the CPU and wall time the figures add (with the PNG modes the figures' imports run
beside the C++ pipeline, so part of their cost is not in stage_times_s.figures: these columns
count it).
"""
import os
import resource
import sys
import tempfile
import time

import freeswing as fs


def cpu_now() -> float:
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + c.ru_utime + c.ru_stime


def main():
    args = sys.argv[1:]
    scen = args.pop(0) if args and args[0].endswith((".yaml", ".yml")) else str(fs.data_path("scenarios", "paper_j2.yaml"))
    modes = args or ["none", "html", "both", "png"]
    print(f"scenario {scen}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, figure workers "
          f"{os.environ.get('FREESWING_FIGURE_WORKERS', 'default')}")
    base = None
    for mode in modes:
        with tempfile.TemporaryDirectory() as out:
            c0, t0 = cpu_now(), time.perf_counter()
            s = fs.treat(scen, out, figures=mode)
            wall, cpu = time.perf_counter() - t0, cpu_now() - c0
            st = s["stage_times_s"]
            size = sum(os.path.getsize(os.path.join(out, f)) for f in s["files"]) / 2**20
        extra = ""
        if mode == "none":
            base = (cpu, wall)
        elif base is not None:
            extra = (f"; vs none: CPU +{cpu - base[0]:.2f} s ({(cpu - base[0]) / base[0]:+.1%}), "
                     f"wall {wall - base[1]:+.1f} s ({(wall - base[1]) / base[1]:+.1%})")
        print(f"figures={mode:5s} compute {st['total']:7.2f} s  figures {st['figures']:6.2f} s  "
              f"ratio {st['figures'] / st['total']:6.1%}  CPU {cpu:6.2f} s{extra}  "
              f"(wall {wall:.1f} s, {len(s['files'])} files, {size:.1f} MiB, load {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
