"""Third-party 7-DOF arms for the IK tests and benchmarks: Panda and xArm7 from pip
`example-robot-data`, cut down to the serial arm (the hand and fingers removed, the flange kept)
in a temporary copy, and the KUKA iiwa 14 from its published DH (data/robots/kuka_iiwa14.yaml).
xArm7's ±360° joints are narrowed to ±180° (freeswing's loader refuses ranges over 540°)."""
import math
import os
import tempfile
import xml.etree.ElementTree as ET

import freeswing as fs

ERD_ARMS = {  # robot: (file below the package's robots/, last arm link to keep)
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link7"),
}


def _erd_path(rel):
    try:
        from example_robot_data import path as erd_path  # newer releases

        base = erd_path.EXAMPLE_ROBOT_DATA_MODEL_DIR
    except Exception:
        import sysconfig

        base = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share",
                            "example-robot-data", "robots")
    return os.path.join(base, rel)


def serial_urdf(path, tip_link, max_range=math.pi):
    """The chain from the root to `tip_link` as URDF text; revolute limits clipped to
    ±max_range."""
    root = ET.parse(path).getroot()
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    keep_links, keep_joints = set(), []
    link = tip_link
    while link in joints:
        j = joints[link]
        keep_links.add(link)
        keep_joints.append(j)
        link = j.find("parent").get("link")
    keep_links.add(link)
    out = ET.Element("robot", name=root.get("name", "arm"))
    for ln in root.findall("link"):
        if ln.get("name") in keep_links:
            for v in ln.findall("visual") + ln.findall("collision"):
                ln.remove(v)  # meshes and materials are not needed here
            out.append(ln)
    for j in reversed(keep_joints):
        lim = j.find("limit")
        if j.get("type") == "revolute" and lim is not None:
            lim.set("lower", repr(max(float(lim.get("lower")), -max_range)))
            lim.set("upper", repr(min(float(lim.get("upper")), max_range)))
        out.append(j)
    return ET.tostring(out, encoding="unicode")


def load(name):
    """A freeswing Robot for 'panda', 'xarm7' or 'iiwa'."""
    if name == "iiwa":
        return fs.Robot.from_file(str(fs.data_path("robots", "kuka_iiwa14.yaml")))
    rel, tip = ERD_ARMS[name]
    xml = serial_urdf(_erd_path(rel), tip)
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, name + ".urdf")
        with open(p, "w") as f:
            f.write(xml)
        return fs.Robot.from_file(p)
