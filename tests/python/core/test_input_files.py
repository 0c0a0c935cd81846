"""Input files at the edges: every input file — scenario, robot, URDF
mesh, obstacle mesh — is read only when it is a regular file that is not on a kernel pseudo file
system, and the message says what the path is. A FIFO, /proc/kmsg (procfs: a regular file of size
0 whose read blocks for ever), /dev/zero, a directory and a socket each hung or were refused with
"does not exist"; a URDF of 140 000 chained links (15 MB) killed every reader with SIGSEGV. Each
reproducer runs in a subprocess with a deadline, so a hang or a signal fails the test, not the
session."""
import json
import os
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import freeswing as fs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "pipeline"))
from test_treat import app_path  # noqa: E402
from test_input_errors import _flat_chain_urdf  # noqa: E402  (this folder: a chain of n links)

ROBOT = fs.data_path("robots", "ssrms_bupt.yaml")
SCEN = fs.data_path("scenarios", "paper_j2.yaml")
DEADLINE_S = 10


def specials(tmp_path, ext):
    """name → (path, words the message must hold): paths ending in `ext` that are not regular
    files (devices and procfs files through a symlink of that name: the readers go by the
    extension first)."""
    fifo = tmp_path / f"fifo{ext}"
    os.mkfifo(fifo)
    d = tmp_path / f"dir{ext}"
    d.mkdir()
    sock_path = tmp_path / f"s{ext}"
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(sock_path))
    out = {"fifo": (fifo, "a FIFO"), "directory": (d, "a directory"), "socket": (sock_path, "a socket")}
    links = {"dev_zero": ("/dev/zero", "a character device"), "procfs": ("/proc/self/status", "procfs"),
             "kmsg": ("/proc/kmsg", "procfs")}
    for name, (target, words) in links.items():
        if Path(target).exists():
            link = tmp_path / f"{name}{ext}"
            link.symlink_to(target)
            out[name] = (link, words)
    return out, s


# Defined in every child: what one load gives, "accepted" or the InputError's message.
CHILD_PRELUDE = """
import json, freeswing as fs
def outcome(load):
    try:
        load()
        return "accepted"
    except fs.InputError as e:
        return str(e)
"""


def run_py(code, timeout=DEADLINE_S):
    """A Python snippet in a subprocess (after CHILD_PRELUDE); its last stdout line is JSON."""
    r = subprocess.run([sys.executable, "-c", CHILD_PRELUDE + textwrap.dedent(code)], capture_output=True, text=True,
                       timeout=timeout)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("ext", [".urdf", ".yaml"])
def test_robot_and_scenario_files_that_are_not_regular_files(ext, tmp_path):
    paths, sock = specials(tmp_path, ext)
    try:
        got = run_py(f"""
            out = {{}}
            for name, p in {json.dumps({k: str(v[0]) for k, v in paths.items()})}.items():
                out[name] = [outcome(lambda: fs.Robot.from_file(p)), outcome(lambda: fs._core.load_scenario(p))]
            print(json.dumps(out))
        """)
    finally:
        sock.close()
    for name, (p, words) in paths.items():
        for msg in got[name]:
            assert str(p) in msg and words in msg and "does not exist" not in msg, (name, msg)


def _urdf_with_mesh(mesh):
    return (f'<robot name="m"><link name="a"/><link name="b"><collision><geometry><mesh filename="{mesh}"/>'
            '</geometry></collision></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
            '<axis xyz="0 0 1"/><origin xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')


def test_urdf_and_obstacle_meshes_that_are_not_regular_files(tmp_path):
    """The URDF mesh and the obstacle mesh readers hung on a FIFO and on /proc/kmsg."""
    paths, sock = specials(tmp_path, ".stl")
    paths["dev_zero_itself"] = (Path("/dev/zero"), "a character device")
    if Path("/proc/kmsg").exists():
        paths["kmsg_itself"] = (Path("/proc/kmsg"), "procfs")
    cases = {}
    for name, (p, _) in paths.items():
        u = tmp_path / f"robot_{name}.urdf"
        u.write_text(_urdf_with_mesh(p))
        cases[name] = str(u)
    try:
        got = run_py(f"""
            arm = fs.Robot.from_file({str(ROBOT)!r})
            out = {{}}
            for name, (urdf, mesh) in {json.dumps({k: (cases[k], str(v[0])) for k, v in paths.items()})}.items():
                obstacle = "- {{name: o, mesh: {{file: '" + mesh + "'}}}}"
                out[name] = [outcome(lambda: fs._core.CollisionWorld(fs.Robot.from_file(urdf))),
                             outcome(lambda: fs._core.CollisionWorld(arm, obstacle, "obst.yaml"))]
            print(json.dumps(out))
        """)
    finally:
        sock.close()
    for name, (p, words) in paths.items():
        urdf_msg, obstacle_msg = got[name]
        assert str(p) in urdf_msg and words in urdf_msg and cases[name] in urdf_msg, (name, urdf_msg)
        assert str(p) in obstacle_msg and words in obstacle_msg and "obstacles[0]" in obstacle_msg, (name, obstacle_msg)


def test_app_on_a_fifo_and_on_proc_kmsg(tmp_path):
    """`freeswing-treat /proc/kmsg --out o` hung: exit 2 now, with a JSON status line."""
    fifo = tmp_path / "scen.yaml"
    os.mkfifo(fifo)
    for p in [fifo, Path("/proc/kmsg") if Path("/proc/kmsg").exists() else Path("/proc/self/status")]:
        r = subprocess.run([app_path(), str(p), "--out", str(tmp_path / "o")], capture_output=True, text=True,
                           timeout=DEADLINE_S)
        status = json.loads(r.stdout.strip().splitlines()[-1])
        assert r.returncode == 2 and status["exit_code"] == 2 and str(p) in status["message"], (r, status)
        assert not (tmp_path / "o").exists()


def _deep_chain(n):
    return _flat_chain_urdf(n, joint_type="fixed", joint_text="")


def test_urdf_of_140000_fixed_links_in_a_chain_is_refused_cleanly(tmp_path):
    """140 000 fixed links (15 MB, under the 16 MB cap) killed `freeswing info`, `treat` and the app
    with SIGSEGV: urdfdom freed the chain recursively. The link count is now bounded by a scan
    of the text before urdfdom parses it: InputError / exit 2, within the deadline."""
    text = _deep_chain(140_000)
    assert 14e6 < len(text) < fs._core.CAPS["urdf_bytes"]
    p = tmp_path / "deep.urdf"
    p.write_text(text)
    cap = int(fs._core.CAPS["urdf_links"])
    want = f"140000 links, above the cap of {cap}"
    got = run_py(f"""
        print(json.dumps(outcome(lambda: fs.Robot.from_file({str(p)!r}))))
    """)
    assert want in got and str(p) in got, got
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "info", "--robot", str(p), "--q-deg", "0"], capture_output=True, text=True,
                       timeout=DEADLINE_S)
    assert r.returncode == 2 and want in r.stderr and "Traceback" not in r.stderr, (r.returncode, r.stderr)
    scen = tmp_path / "s.yaml"
    scen.write_text(SCEN.read_text().replace("robot: ../robots/ssrms_bupt.yaml", f"robot: {p}", 1))
    assert str(p) in scen.read_text()
    r = subprocess.run([app_path(), str(scen), "--out", str(tmp_path / "o")], capture_output=True, text=True,
                       timeout=DEADLINE_S)
    status = json.loads(r.stdout.strip().splitlines()[-1])
    assert r.returncode == 2 and want in status["message"], (r.returncode, status)
