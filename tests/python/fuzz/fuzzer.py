"""A mutation fuzzer for freeswing's input files: robot files (YAML DH, URDF) and scenarios.

Each case is a mutated copy of a seed file (the packaged robots and scenarios, and third-party
URDFs when example-robot-data is installed), made deterministically from (seed, index); a tenth
of them also get a file-type mutation (a URDF or obstacle mesh, the scenario's robot, or the
case file itself made a FIFO, a directory, a device or a procfs file). Its outcome must be one of:

- accepted: for a robot, FK is finite at random configurations within the limits, and the mass
  matrix is finite and positive definite there (or, for a kinematics-only file, mass_matrix
  raises InputError); for a scenario, every check the treatment makes before its work passes;
- refused with a freeswing.InputError whose message names the file.

Anything else is a finding: another exception type, a signal (the worker process dies) or a hang
(no answer within the time limit). Cases run in a worker process, many per process ("in-process"
for speed); a worker that dies or hangs is replaced and the case recorded.

Run directly: python tests/python/fuzz/fuzzer.py [--cases N] [--seed S] [--keep DIR]
"""
from __future__ import annotations

import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[3]
# libyaml's loader and dumper when PyYAML has them (the pure-Python ones take most of the time).
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _load(text):
    # libyaml's composer recurses per nesting level (a deep flow would overflow this process's
    # stack): such text is left to the byte mutations.
    b = text.encode("utf-8", "surrogateescape") if isinstance(text, str) else text
    if b.count(b"[") + b.count(b"{") > 2000:
        raise ValueError("too deeply nested for the mutator")
    return yaml.load(text, Loader=_LOADER)


def _dump(doc, **kw):
    return yaml.dump(doc, Dumper=_DUMPER, **kw)
DATA = REPO / "data"

# Values that probe ranges, types and casts.
INTERESTING = [0, -1, 1, 2, 7, 8, 13, -0.0, 0.5, 1e-9, 1e-300, 1e300, -1e300, 1e12, 4294967297,
               2**63, -2**63, 2**64 + 1, float("nan"), float("inf"), float("-inf"), "J9", "J0", "abc",
               "", "1e999", "0x10", "true", None, True, [], {}, [1, 2], [[1]], {"a": 1}, "é",
               "astar-ikpii", "monte-carlo", "pfl"]
NUMBER_STRINGS = ["0", "-1", "1e300", "-1e300", "nan", "inf", "-inf", "1e-300", "abc", "", "1 2",
                  "1e999", "0x1p3", "   ", "1,5", "9" * 400]


def seed_files() -> dict:
    robots = [DATA / "robots" / n for n in ("ssrms_bupt.yaml", "canadarm2.yaml", "canadarm2.urdf",
                                          "test_modified_dh.yaml")]
    erd = Path(sys.prefix) / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / \
        "site-packages" / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
    for rel in ("xarm_description/urdf/xarm7.urdf", "panda_description/urdf/panda.urdf"):
        if (erd / rel).exists():
            robots.append(erd / rel)
    scenarios = sorted((DATA / "scenarios").glob("*.yaml"))
    return {"robot": [p for p in robots if p.exists()], "scenario": scenarios,
            "atlas": sorted((DATA / "missions").glob("*.yaml"))}


# ---- mutations ------------------------------------------------------------------------------

def _paths(node, prefix=()):
    """Every (path, value) in a YAML structure."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _set(root, path, value):
    if not path:
        return value
    node = root
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return root


def _del(root, path):
    node = root
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


def mutate_yaml_tree(doc, rng: random.Random):
    paths = [p for p, _ in _paths(doc) if p]
    if not paths:
        return rng.choice(INTERESTING)
    p = rng.choice(paths)
    parent = doc
    for q in p[:-1]:
        parent = parent[q]
    value = parent[p[-1]]
    op = rng.randrange(9)
    if op <= 2:  # a scalar → an interesting value
        _set(doc, p, rng.choice(INTERESTING))
    elif op == 3:  # a number scaled or perturbed
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            _set(doc, p, value * rng.choice([-1, 0, 1e-9, 1e9, 1e300, 2, 0.5]) + rng.choice([0, 1e-12, -1]))
        else:
            _set(doc, p, rng.choice(INTERESTING))
    elif op == 4:  # delete
        _del(doc, p)
    elif op == 5 and isinstance(parent, dict):  # an unknown or odd key beside it
        parent[rng.choice(["unknown", "Name", "x" * 300, "é", 1, "samples"])] = rng.choice(INTERESTING)
    elif op == 6 and isinstance(value, list):  # list length changes
        if value and rng.random() < 0.5:
            value.pop(rng.randrange(len(value)))
        else:
            value.append(value[0] if value else 0)
            if rng.random() < 0.3:
                value.extend(value * rng.randrange(1, 20))
    elif op == 7 and isinstance(value, dict) and value:  # a sub-map → a scalar or a list
        _set(doc, p, rng.choice([1, "x", [1, 2, 3], None]))
    else:  # swap with another value of the document
        other = rng.choice(paths)
        try:
            ov = doc
            for q in other:
                ov = ov[q]
            _set(doc, p, json.loads(json.dumps(ov, default=str)))
        except (KeyError, IndexError, TypeError):
            _set(doc, p, rng.choice(INTERESTING))
    return doc


def mutate_text(text: bytes, rng: random.Random) -> bytes:
    """Byte-level mutations (the parsers' error paths)."""
    b = bytearray(text)
    op = rng.randrange(9)
    if op == 0 and b:  # flip bytes
        for _ in range(rng.randrange(1, 8)):
            i = rng.randrange(len(b))
            b[i] = rng.randrange(256)
    elif op == 1:  # insert invalid UTF-8 or control bytes
        i = rng.randrange(len(b) + 1)
        b[i:i] = rng.choice([b"\xff\xfe", b"\xc3\x28", b"\x00", b"\xed\xa0\x80", b"\x1b[31m", b"\xf4\x90\x80\x80"])
    elif op == 2 and b:  # truncate
        del b[rng.randrange(len(b)):]
    elif op == 3:  # duplicate a line
        lines = bytes(b).split(b"\n")
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
        b = bytearray(b"\n".join(lines))
    elif op == 4:  # delete a line
        lines = bytes(b).split(b"\n")
        if lines:
            del lines[rng.randrange(len(lines))]
        b = bytearray(b"\n".join(lines))
    elif op == 5:  # a number replaced by an odd one
        nums = [m.span() for m in re.finditer(rb"-?\d+(\.\d+)?(e-?\d+)?", bytes(b))]
        if nums:
            s, e = rng.choice(nums)
            b[s:e] = rng.choice(NUMBER_STRINGS).encode()
    elif op == 6:  # swap two chunks
        if len(b) > 4:
            i, j = sorted(rng.sample(range(len(b)), 2))
            b = b[:i] + b[j:] + b[i:j]
    elif op == 7:  # deep flow nesting (a parser that recurses per level)
        i = rng.randrange(len(b) + 1)
        depth = rng.choice([10, 1000, 100000])
        b[i:i] = rng.choice([b"[", b"{a: "]) * depth
    else:  # a random printable insert
        i = rng.randrange(len(b) + 1)
        b[i:i] = bytes(rng.choice(b"{}[]:,-&*!|>'\"#%@` \n\t") for _ in range(rng.randrange(1, 6)))
    return bytes(b)


def mutate_urdf(text: bytes, rng: random.Random) -> bytes:
    try:
        return _mutate_urdf_tree(text, rng)
    except (ET.ParseError, RecursionError, ValueError):  # not XML any more, or too deep for ElementTree
        return mutate_text(text, rng)


def _mutate_urdf_tree(text: bytes, rng: random.Random) -> bytes:
    root = ET.fromstring(text)
    elems = list(root.iter())
    op = rng.randrange(8)
    e = rng.choice(elems)
    if op <= 2 and e.attrib:  # an attribute value
        k = rng.choice(list(e.attrib))
        v = e.attrib[k]
        parts = v.split()
        if parts and rng.random() < 0.7:
            parts[rng.randrange(len(parts))] = rng.choice(NUMBER_STRINGS)
            e.attrib[k] = " ".join(parts)
        else:
            e.attrib[k] = rng.choice(NUMBER_STRINGS + ["revolute", "fixed", "prismatic", "floating", "base_link",
                                                        "continuous", "planar", ""])
    elif op == 3 and e is not root:  # remove an element
        for parent in root.iter():
            if e in list(parent):
                parent.remove(e)
                break
    elif op == 4:  # duplicate an element
        import copy

        if e is not root:
            for parent in root.iter():
                if e in list(parent):
                    parent.append(copy.deepcopy(e))
                    break
    elif op == 5:  # nested elements (50 000 overflowed urdfdom's stack), by text
        depth = rng.choice([2, 10, 100, 199, 201, 1000, 50000])
        tag = rng.choice([b"x", b"link", b"origin"])
        nest = (b"<" + tag + b">") * depth + (b"</" + tag + b">") * depth
        return text.replace(b"</robot>", nest + b"</robot>", 1)
    elif op == 6 and rng.random() < 0.1:  # a long flat chain of links hung below the root
        n = rng.choice([20, 1001, 3000])
        root_link = root.find("link")
        parent = root_link.attrib.get("name", "") if root_link is not None else ""
        for i in range(n):
            ET.SubElement(root, "link", name=f"fz{i}")
            j = ET.SubElement(root, "joint", name=f"fzj{i}", type=rng.choice(["revolute", "fixed"]))
            ET.SubElement(j, "parent", link=parent if i == 0 else f"fz{i - 1}")
            ET.SubElement(j, "child", link=f"fz{i}")
            ET.SubElement(j, "limit", lower="-1", upper="1", effort="1", velocity="1")
    elif op == 6:  # joints whose parent/child are shuffled
        joints = root.findall("joint")
        if len(joints) >= 2:
            a, b = rng.sample(joints, 2)
            pa, pb = a.find("parent"), b.find("child")
            if pa is not None and pb is not None:
                pa.attrib["link"], pb.attrib["link"] = pb.attrib.get("link", ""), pa.attrib.get("link", "")
    else:
        return mutate_text(text, rng)
    return ET.tostring(root)


# ---- file-type mutations: paths that are not regular files -----------------------------------
# Meshes, robots and scenarios pointed at kernel files (procfs: a read of /proc/kmsg blocks for
# ever), devices, FIFOs, directories and symlinks to them. Names in LOCAL_SPECIALS are made in
# the case's folder by materialize().
ABSOLUTE_SPECIALS = ["/proc/kmsg", "/dev/zero", "/dev/urandom", "/proc/self/status",
                     "/sys/kernel/mm/transparent_hugepage/enabled", "/dev/null", "/tmp", "/nonexistent/x.stl"]
LOCAL_SPECIALS = {"fz_fifo.stl": "fifo", "fz_dir.stl": "dir", "fz_zero.stl": "/dev/zero",
                  "fz_kmsg.stl": "/proc/kmsg", "fz_loop.stl": "fz_loop.stl"}


def special_path(rng: random.Random) -> str:
    return rng.choice(ABSOLUTE_SPECIALS + list(LOCAL_SPECIALS))


def materialize(folder: Path, name: str, what: str) -> None:
    """A FIFO, a directory or a symlink (to a device, procfs, or itself) at folder/name."""
    p = folder / name
    if p.exists() or p.is_symlink():
        return
    if what == "fifo":
        os.mkfifo(p)
    elif what == "dir":
        p.mkdir()
    else:
        os.symlink(what, p)


def materialize_all(folder: Path, text: bytes) -> None:
    for name, what in LOCAL_SPECIALS.items():
        if name.encode() in text:
            materialize(folder, name, what)


def mutate_file_types(kind: str, path: Path, rng: random.Random) -> None:
    """One file-type mutation of the case at `path` (a robot or a scenario file), in place: a
    mesh path (URDF collision, scenario obstacle), the scenario's robot path, or the case file
    itself replaced by a FIFO, a directory or a symlink to a kernel file or device."""
    op = rng.randrange(3)
    if op == 0:  # the case file itself
        what = rng.choice(["fifo", "dir", "/proc/kmsg", "/dev/zero", "/proc/self/status"])
        path.unlink()
        materialize(path.parent, path.name, what)
        return
    text = path.read_bytes()
    target = special_path(rng)
    if path.suffix in (".urdf", ".xml"):
        try:
            root = ET.fromstring(text)
            links = root.findall("link")
            if not links:
                return
            meshes = [m for m in root.iter("mesh")]
            if meshes and rng.random() < 0.5:
                rng.choice(meshes).attrib["filename"] = target
            else:
                c = ET.SubElement(rng.choice(links), "collision")
                ET.SubElement(ET.SubElement(c, "geometry"), "mesh", filename=target)
            text = ET.tostring(root)
        except (ET.ParseError, RecursionError, ValueError):  # not XML, or too deep for ElementTree
            return
    elif kind in ("scenario", "atlas"):
        try:
            doc = _load(text)
        except Exception:  # noqa: BLE001 - not YAML any more: nothing to point elsewhere
            return
        if not isinstance(doc, dict):
            return
        if op == 1:
            obs = doc.get("obstacles")
            if not isinstance(obs, list):
                obs = doc["obstacles"] = []
            obs.append({"name": "fz_mesh", "mesh": {"file": target}})
        else:
            doc["robot"] = target
        text = _dump(doc, sort_keys=False, allow_unicode=True).encode("utf-8", "surrogateescape")
    else:
        return
    path.write_bytes(text)
    materialize_all(path.parent, text)


def make_case(kind: str, seed_path: Path, rng: random.Random) -> bytes:
    text = seed_path.read_bytes()
    rounds = rng.choice([1, 1, 1, 2, 3, 5])
    for _ in range(rounds):
        if seed_path.suffix in (".urdf", ".xml"):
            text = mutate_urdf(text, rng) if rng.random() < 0.75 else mutate_text(text, rng)
        else:
            if rng.random() < 0.7:
                try:
                    doc = _load(text)
                    doc = mutate_yaml_tree(doc, rng)
                    text = _dump(doc, allow_unicode=True, sort_keys=False).encode("utf-8", "surrogateescape")
                    continue
                except Exception:  # not YAML any more: mutate bytes
                    pass
            text = mutate_text(text, rng)
    return text


@dataclass
class Case:
    index: int
    kind: str          # "robot" | "scenario" | "atlas"
    seed: str          # the seed file's name
    path: str          # the mutated file (robot or scenario)


FILE_TYPE_RATE = 0.1  # the share of cases that also get a file-type mutation
ATLAS_SHARE = 0.1     # atlas files, as a share of the robot and scenario cases


def generate(n: int, seed: int, folder: Path) -> list:
    """n cases under folder; scenarios get a copy of their robot beside them (maybe mutated)."""
    files = seed_files()
    rng = random.Random(seed)
    cases = []
    for i in range(n):
        kind = "scenario" if rng.random() < 0.4 else "robot"
        src = rng.choice(files[kind])
        d = folder / f"case{i:05d}"
        d.mkdir(parents=True, exist_ok=True)
        if kind == "robot":
            p = d / f"robot{src.suffix}"
            p.write_bytes(make_case(kind, src, rng))
        else:
            doc = _load(src.read_text())
            robot_src = (src.parent / doc["robot"]).resolve()
            if not robot_src.exists():  # a packaged robot's name
                robot_src = DATA / "robots" / f"{doc['robot']}.yaml"
            robot = d / robot_src.name
            if rng.random() < 0.2:
                robot.write_bytes(make_case("robot", robot_src, rng))
            else:
                shutil.copy(robot_src, robot)
            doc["robot"] = robot.name
            base = _dump(doc, sort_keys=False).encode()
            tmp = d / "seed.yaml"
            tmp.write_bytes(base)
            p = d / "scenario.yaml"
            p.write_bytes(make_case(kind, tmp, rng))
            tmp.unlink()
        # File-type mutations from their own stream (the corpus above stays as it was).
        frng = random.Random(f"{seed}-file-types-{i}")
        if frng.random() < FILE_TYPE_RATE:
            mutate_file_types(kind, p, frng)
        cases.append(Case(i, kind, src.name, str(p)))
    # Atlas files (a scenario without the state at failure, plus mission/joints/out), read by
    # the same C++ reader: extra cases from their own stream, so the corpus above stays as it was.
    arng = random.Random(f"{seed}-atlas")
    for j in range(max(1, round(n * ATLAS_SHARE))):
        i = n + j
        src = arng.choice(files["atlas"])
        d = folder / f"case{i:05d}"
        d.mkdir(parents=True, exist_ok=True)
        doc = _load(src.read_text())
        robot_src = (src.parent / doc["robot"]).resolve()
        shutil.copy(robot_src, d / robot_src.name)
        doc["robot"] = robot_src.name
        mission = (src.parent / doc["mission"]).resolve()
        shutil.copy(mission, d / mission.name)
        doc["mission"] = mission.name
        tmp = d / "seed.yaml"
        tmp.write_bytes(_dump(doc, sort_keys=False).encode())
        p = d / "atlas.yaml"
        p.write_bytes(make_case("atlas", tmp, arng))
        tmp.unlink()
        if arng.random() < FILE_TYPE_RATE:
            mutate_file_types("atlas", p, arng)
        cases.append(Case(i, "atlas", src.name, str(p)))
    return cases


# ---- the oracle (runs in the worker) --------------------------------------------------------

# Where an InputError puts the fault: a field of the file ("field 'map.cell'"), a joint, link or
# element of the robot (urdfdom names them in brackets: "joint [wrist_pitch]"), a line of the
# text, or the whole file: its size, nesting or link count, its top level, XML that is not
# well-formed (TinyXML gives no line), or what the path is (a FIFO, a directory, procfs, ...).
LOCATED = re.compile(r"field '|line \d+|\bjoint\b|\blinks?\b|\bJ\d+\b|\[[^\]]*\]|top level|nested more than|"
                     r"above the cap|not well-formed XML|'robot' element|material '|no root link|tip_link|base_link|"
                     r"not a regular file|is on [a-z0-9]+fs \(")

def check_robot(fs, np, path: str, index: int) -> str:
    r = fs.Robot.from_file(path)
    rng = np.random.default_rng(index)
    Q = rng.uniform(r.lower, r.upper, size=(4, r.n))
    Q = np.vstack([Q, r.lower, r.upper, 0.5 * (r.lower + r.upper)])
    T = r.fk(Q)
    if not np.all(np.isfinite(T)):
        return "accepted robot: FK not finite"
    if r.n > 0:
        J = r.jacobian(Q)
        if not np.all(np.isfinite(J)):
            return "accepted robot: Jacobian not finite"
    # Its collision shapes (URDF meshes and primitives, DH capsules) load and can be queried.
    w = fs._core.CollisionWorld(r)
    w.collides(Q)
    try:
        for q in Q:
            M = r.mass_matrix(q)
            if not np.all(np.isfinite(M)):
                return "accepted robot: mass matrix not finite"
            w = np.linalg.eigvalsh(0.5 * (M + M.T))
            if not (w.min() > 1e-12 * max(abs(w).max(), 1e-300)):
                return f"accepted robot: mass matrix not positive definite (eigenvalues {w.min():.3g}..{w.max():.3g})"
    except fs.InputError as e:
        if "kinematics only" not in str(e):
            raise
        if any(m > 0 for m in r.link_masses):
            return "mass_matrix refused a robot with masses"
    return "accepted"


def worker() -> None:
    """Reads case JSON lines on stdin, answers one JSON line each on stdout."""
    import numpy as np

    import freeswing as fs

    selftest = os.environ.get("FREESWING_FUZZ_SELFTEST")
    sys.stdout.write("ready\n")  # imports done: the per-case clock starts now
    sys.stdout.flush()
    for line in sys.stdin:
        c = json.loads(line)
        out = {"index": c["index"]}
        if selftest and c["index"] == 0:  # the driver's own test: a hang, then a crash
            import time

            time.sleep(60)
        if selftest and c["index"] == 1:
            import signal

            os.kill(os.getpid(), signal.SIGSEGV)
        try:
            if c["kind"] == "robot":
                out["outcome"] = check_robot(fs, np, c["path"], c["index"])
            elif c["kind"] == "atlas":
                fs._core.load_atlas([(c["path"], "", "atlas")], str(DATA))
                out["outcome"] = "accepted"
            else:
                fs._core.check_scenario(c["path"], str(DATA))
                out["outcome"] = "accepted"
        except fs.InputError as e:
            msg = str(e)
            out["outcome"] = "InputError"
            out["message"] = msg[:500]
            if c["path"] not in msg and os.path.dirname(c["path"]) not in msg:
                out["outcome"] = "InputError without the file name"
            elif not LOCATED.search(msg):
                out["outcome"] = "InputError without the field"
        except BaseException as e:  # noqa: BLE001 - any other type is a finding
            out["outcome"] = f"foreign exception {type(e).__name__}"
            out["message"] = str(e)[:500]
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


# ---- the driver -----------------------------------------------------------------------------

@dataclass
class Report:
    cases: int = 0
    accepted: int = 0
    refused: int = 0
    findings: list = field(default_factory=list)  # (case, outcome, message)

    def summary(self) -> str:
        return (f"{self.cases} cases: {self.accepted} accepted, {self.refused} refused with InputError, "
                f"{len(self.findings)} findings")


def run(cases: list, timeout_s: float = 20.0, env=None, startup_s: float = 300.0) -> Report:
    """Runs the cases in worker processes; a crash or a hang is recorded and the worker replaced."""
    import selectors

    rep = Report()
    pending = list(cases)
    env = dict(os.environ if env is None else env)
    env.setdefault("OMP_NUM_THREADS", "1")
    while pending:
        proc = subprocess.Popen([sys.executable, __file__, "--worker"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)
        sel = selectors.DefaultSelector()
        sel.register(proc.stdout, selectors.EVENT_READ)
        buf = b""

        def read_line(seconds):
            nonlocal buf
            import time

            t_end = time.monotonic() + seconds
            while b"\n" not in buf:
                left = t_end - time.monotonic()
                if left <= 0 or not sel.select(left):
                    return None
                chunk = os.read(proc.stdout.fileno(), 65536)
                if not chunk:  # the worker closed its output: it died
                    try:
                        proc.wait(timeout=30)
                    except subprocess.TimeoutExpired:
                        pass
                    return None
                buf += chunk
            line, buf = buf.split(b"\n", 1)
            return line

        try:
            if read_line(startup_s) != b"ready":
                raise RuntimeError("the fuzz worker did not start (cannot import freeswing?)")
            while pending:
                c = pending[0]
                proc.stdin.write((json.dumps(c.__dict__) + "\n").encode())
                proc.stdin.flush()
                line = read_line(timeout_s)
                pending.pop(0)
                rep.cases += 1
                if line is None:
                    alive = proc.poll() is None
                    what = "hang" if alive else f"crash (signal {-proc.returncode})" if proc.returncode < 0 \
                        else f"worker exited with {proc.returncode}"
                    rep.findings.append((c, what, ""))
                    break  # replace the worker
                r = json.loads(line)
                if r["outcome"] == "accepted":
                    rep.accepted += 1
                elif r["outcome"] == "InputError":
                    rep.refused += 1
                else:
                    rep.findings.append((c, r["outcome"], r.get("message", "")))
        except BrokenPipeError:
            rep.cases += 1
            rep.findings.append((pending.pop(0), f"crash (exit {proc.wait()})", ""))
        finally:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            sel.close()
    return rep


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", default=None, help="keep the cases in this folder")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.worker:
        worker()
        return 0
    folder = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="freeswing-fuzz-"))
    try:
        rep = run(generate(a.cases, a.seed, folder))
    finally:
        if not a.keep:
            shutil.rmtree(folder, ignore_errors=True)
    print(rep.summary())
    for c, what, msg in rep.findings[:50]:
        print(f"  case {c.index} ({c.kind} from {c.seed}): {what}: {msg}")
    return 1 if rep.findings else 0


if __name__ == "__main__":
    sys.exit(main())
