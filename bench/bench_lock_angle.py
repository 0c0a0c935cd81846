"""The default paper study (docs/lock_angle.md; target: <= 1.0 s wall on 2 cores or <= 2 s CPU):
ssrms_bupt, J2, the paper's configuration as q, every default (1° sweep, the relative set-B
rule, 400 000 samples x 3 seeds per candidate angle).

Reported in the same run: wall and CPU time (process_time: every thread) with 2 threads and with
1 (the speed-up), the machine's load, and the same study by a baseline build of freeswing (the
tree before this change) in a subprocess, on its defaults and on the same set B (top_fraction
0.1, the old default) as the new code, with the volumes of every candidate compared.

    PYTHONPATH=python python bench/bench_lock_angle.py [--baseline /path/to/old/python] [--repeat 3]

--baseline: a folder holding an older ``freeswing`` package with its built ``_core`` (default:
/work/main/python when it has one); without one only the new times are reported.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

PAPER_Q_DEG = [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61]

# Run in this process or in the baseline's: times the study, prints one JSON line.
CHILD = r"""
import json, os, sys, time
import numpy as np
import freeswing as fs
from freeswing.lock_angle import lock_angle_study
q = np.radians(%(q)r)
robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
kw = %(kw)r
lock_angle_study(robot, "J2", q=q, samples=2000, seeds=1, step=np.radians(10))  # warm-up (IK plans, pages)
out = {}
for threads in %(threads)r:
    fs.set_num_threads(threads)
    best = None
    for _ in range(%(repeat)d):
        w0, c0 = time.perf_counter(), time.process_time()
        r = lock_angle_study(robot, "J2", q=q, **kw)
        w, c = time.perf_counter() - w0, time.process_time() - c0
        if best is None or w < best[0]:
            best = (w, c, r.time_ik, r.time_volume)
    out[str(threads)] = {"wall_s": best[0], "cpu_s": best[1], "ik_s": best[2], "volume_s": best[3]}
j = json.loads(r.to_json())
out["study"] = {"A": r.set_a_count, "B": r.set_b_count, "C": r.set_c_count, "samples": r.samples,
                "seeds": r.seeds, "best_angle_deg": r.best_angle_deg,
                "volumes": {str(round(float(np.degrees(c.angle)), 6)): list(c.volumes) for c in r.candidates},
                "winner": {k: j["choice"]["winner"][k] for k in ("angle_deg", "motion_deg")}}
print("RESULT " + json.dumps(out))
"""


def run(pythonpath: str, kw: dict, threads, repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=pythonpath)
    code = CHILD % {"q": PAPER_Q_DEG, "kw": kw, "threads": list(threads), "repeat": repeat}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise RuntimeError(f"study under PYTHONPATH={pythonpath} failed:\n{p.stderr[-2000:]}")
    line = next(x for x in p.stdout.splitlines() if x.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", default=None)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    here = str(Path(__file__).resolve().parents[1] / "python")
    base = a.baseline
    if base is None and any(Path("/work/main/python/freeswing").glob("_core*.so")):
        base = "/work/main/python"
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} on {os.cpu_count()} cores")
    new = run(here, {}, (2, 1), a.repeat)
    s = new["study"]
    print(f"new, defaults: sets A/B/C = {s['A']}/{s['B']}/{s['C']}, {s['samples']} samples x {s['seeds']} seeds, "
          f"chosen {s['best_angle_deg']:g} deg ({s['winner']['motion_deg']:.2f} deg of motion)")
    for t in ("2", "1"):
        x = new[t]
        print(f"  {t} thread{'s' if t != '1' else ' '}: wall {x['wall_s']:6.3f} s, CPU {x['cpu_s']:6.3f} s "
              f"(IK {x['ik_s']:.3f} s, volumes {x['volume_s']:.3f} s)")
    print(f"  speed-up 2 threads / 1: {new['1']['wall_s'] / new['2']['wall_s']:.2f}x (wall)")
    same = {"top_fraction": 0.1}
    new_tf = run(here, same, (2,), a.repeat)
    print(f"new, set B = best 0.1 of set A (the old default): C = {new_tf['study']['C']}, "
          f"wall {new_tf['2']['wall_s']:.3f} s, CPU {new_tf['2']['cpu_s']:.3f} s")
    if base is None:
        print("no baseline build (--baseline): old times not measured")
        return
    old = run(base, {}, (2,), a.repeat)
    o = old["study"]
    print(f"old ({base}), its defaults: C = {o['C']}, wall {old['2']['wall_s']:.3f} s, CPU {old['2']['cpu_s']:.3f} s "
          f"(IK {old['2']['ik_s']:.3f} s, volumes {old['2']['volume_s']:.3f} s), chosen {o['best_angle_deg']:g} deg "
          f"({o['winner']['motion_deg']:.2f} deg of motion)")
    print(f"  old / new on the same set B: {old['2']['wall_s'] / new_tf['2']['wall_s']:.2f}x wall, "
          f"{old['2']['cpu_s'] / new_tf['2']['cpu_s']:.2f}x CPU")
    # Same seeds, same candidates: the volumes, seed by seed.
    vo, vn = o["volumes"], new_tf["study"]["volumes"]
    common = sorted(set(vo) & set(vn), key=float)
    diff = [(k, i, vo[k][i], vn[k][i]) for k in common for i in range(len(vo[k])) if vo[k][i] != vn[k][i]]
    cell3 = 0.125
    print(f"  volumes of {len(common)} common angles x {len(vo[common[0]]) if common else 0} seeds: "
          f"{len(diff)} differ" + (", largest by " + f"{max(abs(a - b) for *_, a, b in diff) / cell3:.0f} cells"
                                   if diff else " (identical)"))


if __name__ == "__main__":
    main()
