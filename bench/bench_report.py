"""The report's cost against the computation it reports, measured in the same run (summary.json
``stage_times_s``: ``figures`` = every figure and report.html; ``total`` = the C++ pipeline).
Target: figures <= 30 % of the compute time on the paper scenario, in every figure mode.

    PYTHONPATH=python python bench/bench_report.py [scenario.yaml] [--repeat N] [modes...]

Default: the paper scenario, modes none (the baseline), html (the default), both, png, each run
in a fresh process (as a command would: nothing imported or warmed by a former run). Per run
one line:

- the target's measure: the wall-clock stage times and their ratio;
- the same in CPU time (robust to other load on the machine: on a busy 2-core machine the
  wall-clock ratio swings by +-10 points between runs): the pipeline's CPU time (all its
  threads) against the figures' (this process and the figure processes), the figures' imports
  and warm-up that run in a thread beside the C++ pipeline counted as figures, not pipeline;
- against the ``none`` run: the CPU and wall time the figures add to the whole call.
"""
import json
import os
import resource
import subprocess
import sys
import tempfile
import time


def cpu_now() -> float:
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + c.ru_utime + c.ru_stime


def one(scen: str, mode: str) -> dict:
    """One treatment in this process: its stage times and CPU times."""
    import freeswing as fs
    from freeswing import _core, report
    from freeswing.report import static

    cpu = {"pipeline": 0.0, "figures": 0.0}
    treat, build = _core.treat, report.build_report

    def timed(key, f):
        def g(*a, **k):
            c0 = cpu_now()
            try:
                return f(*a, **k)
            finally:
                cpu[key] += cpu_now() - c0
        return g

    _core.treat, report.build_report = timed("pipeline", treat), timed("figures", build)
    with tempfile.TemporaryDirectory() as out:
        c0, t0 = cpu_now(), time.perf_counter()
        s = fs.treat(scen, out, figures=mode)
        wall, total = time.perf_counter() - t0, cpu_now() - c0
        size = sum(os.path.getsize(os.path.join(out, f)) for f in s.files) / 2**20
    warm = static._warming["cpu_s"]
    return {"mode": mode, "stage": s.stage_times, "wall": wall, "cpu": total, "files": len(s.files),
            "mib": size, "cpu_pipeline": cpu["pipeline"] - warm, "cpu_figures": cpu["figures"] + warm,
            "load": os.getloadavg()[0]}


def main():
    args = sys.argv[1:]
    if args[:1] == ["--one"]:
        print(json.dumps(one(args[1], args[2])))
        return
    scen = args.pop(0) if args and args[0].endswith((".yaml", ".yml")) else None
    repeat = 1
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i:i + 2]
    modes = args or ["none", "html", "both", "png"]
    if scen is None:
        import freeswing as fs

        scen = str(fs.data_path("scenarios", "paper_j2.yaml"))
    print(f"scenario {scen}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, figure workers "
          f"{os.environ.get('FREESWING_FIGURE_WORKERS', 'default')}")
    ratios: dict = {}
    for _ in range(repeat):
        base = None
        for mode in modes:
            p = subprocess.run([sys.executable, __file__, "--one", scen, mode], capture_output=True, text=True)
            if p.returncode:
                sys.exit(f"bench_report: the {mode} run failed:\n{p.stderr}")
            r = json.loads(p.stdout.strip().splitlines()[-1])
            st = r["stage"]
            ratio, cratio = st["figures"] / st["total"], r["cpu_figures"] / r["cpu_pipeline"]
            ratios.setdefault(mode, []).append((ratio, cratio))
            extra = ""
            if mode == "none":
                base = (r["cpu"], r["wall"])
            elif base is not None:
                extra = (f"; vs none: CPU {r['cpu'] - base[0]:+.2f} s, wall {r['wall'] - base[1]:+.1f} s")
            print(f"figures={mode:5s} compute {st['total']:6.2f} s  figures {st['figures']:5.2f} s  ratio {ratio:6.1%}"
                  f" | CPU: pipeline {r['cpu_pipeline']:5.2f} s  figures {r['cpu_figures']:4.2f} s  ratio {cratio:6.1%}"
                  f"{extra}  (wall {r['wall']:.1f} s, {r['files']} files, {r['mib']:.1f} MiB, load {r['load']:.1f})",
                  flush=True)
    if repeat > 1:
        for mode, v in ratios.items():
            w, c = zip(*v)
            print(f"figures={mode:5s} over {repeat} runs: ratio {min(w):.1%}-{max(w):.1%} (wall), "
                  f"{min(c):.1%}-{max(c):.1%} (CPU)")


if __name__ == "__main__":
    main()
