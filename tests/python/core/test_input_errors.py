"""Bad robot files and arguments are refused with an InputError naming the file and the field,
before any work: yaml-cpp conversions, bytes that are not UTF-8, deep or huge URDFs, offsets that
make the mass matrix overflow, kinematics-only files, joint arguments, complex arrays, the memory
budget. Each reproduces a finding of the reliability probe and checks its correct answer."""
import math
import subprocess
import sys
import time

import numpy as np
import pytest

import freeswing as fs

BUPT = fs.data_path("robots", "ssrms_bupt.yaml")
URDF = fs.data_path("robots", "canadarm2.urdf")


def bupt_text():
    return BUPT.read_text()


def write(tmp_path, name, data):
    p = tmp_path / name
    (p.write_bytes if isinstance(data, bytes) else p.write_text)(data)
    return p


@pytest.mark.parametrize("old, new, field", [
    ("name: ssrms_bupt", "name: [a, b]", "name"),
    ("name: ssrms_bupt", "[a, b]: 1\nname: x", "a key must be a plain name"),
    ("convention: standard", "convention: {a: 1}", "convention"),
])
def test_yaml_conversions_are_input_errors(tmp_path, old, new, field):
    text = bupt_text()
    assert old in text
    p = write(tmp_path, "r.yaml", text.replace(old, new, 1))
    with pytest.raises(fs.InputError, match=field) as e:
        fs.Robot.from_file(str(p))
    assert str(p) in str(e.value)


def test_info_cli_exits_2_without_traceback(tmp_path):
    p = write(tmp_path, "r.yaml", bupt_text().replace("name: ssrms_bupt", "name: [a, b]", 1))
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "info", "--robot", str(p), "--q-deg"] + ["0"] * 7,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "name" in r.stderr, r.stderr


def test_non_utf8_bytes_are_escaped(tmp_path):
    p = write(tmp_path, "r.yaml", BUPT.read_bytes().replace(b"name: ssrms_bupt", b"name: ok\n\xff\xfebad: 1", 1))
    with pytest.raises(fs.InputError) as e:
        fs.Robot.from_file(str(p))
    assert "\\xff\\xfebad" in str(e.value) and "unknown field" in str(e.value)
    # A name that is not UTF-8 is kept, escaped, so it can reach Python and JSON.
    p2 = write(tmp_path, "r2.yaml", BUPT.read_bytes().replace(b"name: ssrms_bupt", b"name: arm\xe9", 1))
    assert fs.Robot.from_file(str(p2)).name == "arm\\xe9"


def test_deep_urdf_is_refused_quickly(tmp_path):
    """50 000 nested elements used to overflow urdfdom's stack (after ~13 s): refused before
    parsing. Run in a child process so that a regression shows as a crash, not a dead runner."""
    text = URDF.read_text().replace("</robot>", "<a>" * 50000 + "</a>" * 50000 + "</robot>")
    p = write(tmp_path, "deep.urdf", text)
    code = f"import freeswing as fs\ntry:\n fs.Robot.from_file({str(p)!r})\nexcept fs.InputError as e:\n print(e)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "nested more than 200 deep" in r.stdout and str(p) in r.stdout


def test_urdf_depth_cap_counts_only_elements(tmp_path):
    """Comments, CDATA, declarations and '>' inside attribute values do not count as nesting."""
    text = URDF.read_text().replace("<robot", "<!-- " + "<a>" * 500 + " -->\n<robot", 1)
    text = text.replace("</robot>", "<![CDATA[" + "<b>" * 500 + "]]></robot>")
    assert fs.Robot.from_file(str(write(tmp_path, "c.urdf", text))).n == 7
    text = URDF.read_text().replace("</robot>", "<a>" * 150 + "</a>" * 150 + "</robot>")
    assert fs.Robot.from_file(str(write(tmp_path, "d.urdf", text))).n == 7  # within the cap


def test_huge_urdf_is_refused(tmp_path):
    text = URDF.read_text().replace("</robot>", "<!--" + "x" * 17_000_000 + "--></robot>")
    with pytest.raises(fs.InputError, match="above the cap"):
        fs.Robot.from_file(str(write(tmp_path, "big.urdf", text)))


def test_tool_offset_minus_1e300_refused(tmp_path):
    """A tool offset of -1e300 m gave a non-finite mass matrix; lengths are capped at 1e4 m."""
    text = bupt_text()
    assert "joints:" in text and "tool:" not in text
    p = write(tmp_path, "t.yaml", text.replace("joints:", "tool: {xyz: [-1e300, 0, 0]}\njoints:", 1))
    with pytest.raises(fs.InputError, match=r"tool\.xyz.*cap"):
        fs.Robot.from_file(str(p))
    # 1e4 m is accepted, and the mass matrix is then finite and positive definite.
    p = write(tmp_path, "t2.yaml", text.replace("joints:", "tool: {xyz: [-1e4, 0, 0]}\njoints:", 1))
    r = fs.Robot.from_file(str(p))
    M = r.mass_matrix(0.5 * (r.lower + r.upper))
    assert np.all(np.isfinite(M)) and np.linalg.eigvalsh(M).min() > 0


def test_urdf_offset_above_cap_refused(tmp_path):
    text = URDF.read_text()
    i = text.index('xyz="', text.index("<joint"))
    j = text.index('"', i + 5)
    p = write(tmp_path, "o.urdf", text[:i] + 'xyz="1e300 0 0' + text[j:])
    with pytest.raises(fs.InputError, match="cap of 1e4 m") as e:
        fs.Robot.from_file(str(p))
    assert str(p) in str(e.value)


def test_massless_link_at_the_tip_makes_the_mass_matrix_singular(tmp_path):
    """A robot with masses must have a positive-definite mass matrix: a last link without mass
    or inertia leaves J7 moving nothing."""
    import yaml

    doc = yaml.safe_load(bupt_text())
    doc["joints"][-1].update(mass=0, inertia=[0, 0, 0])
    p = write(tmp_path, "m.yaml", yaml.safe_dump(doc))
    with pytest.raises(fs.InputError, match="J7.*no mass or inertia"):
        fs.Robot.from_file(str(p))


def test_kinematics_only_robot_has_no_mass_matrix(tmp_path):
    import yaml

    doc = yaml.safe_load(bupt_text())
    for j in doc["joints"]:
        for k in ("mass", "com", "inertia"):
            j.pop(k, None)
    r = fs.Robot.from_file(str(write(tmp_path, "k.yaml", yaml.safe_dump(doc))))
    assert np.all(np.isfinite(r.fk(np.zeros(7))))
    with pytest.raises(fs.InputError, match="kinematics only"):
        r.mass_matrix(np.zeros(7))


@pytest.mark.parametrize("arg, ok", [(2, 1), ("J3", 2), (np.int64(4), 3), (None, None), ([2, 3], None),
                                     ((1,), None), (True, None), (0, None), (8, None), (2**70, None),
                                     (np.array([2, 3]), None), (2.5, None)])
def test_joint_index(bupt, arg, ok):
    """joint_index(None) used to return 32 and joint_index([2, 3]) 1."""
    if ok is None:
        with pytest.raises(fs.InputError, match="joint"):
            bupt.joint_index(arg)
    else:
        assert bupt.joint_index(arg) == ok


@pytest.mark.parametrize("q", [np.zeros(7) + 0.5j, [0, 0, 0, 0, 0, 0, 1j], [0] * 6 + [complex(1, 0)]])
def test_complex_arrays_are_refused(bupt, q):
    """numpy's cast dropped the imaginary part silently."""
    with pytest.raises(fs.InputError, match="complex"):
        bupt.fk(q)
    with pytest.raises(fs.InputError, match="complex"):
        fs.degraded_indices(bupt, q, failed_joint=2)


@pytest.mark.parametrize("q", [None, "abc", [[0] * 7, [0] * 6], [object()] * 7])
def test_non_numeric_arrays_are_refused(bupt, q):
    with pytest.raises(fs.InputError, match="numeric|expected"):
        bupt.fk(q)


@pytest.mark.parametrize("cl", [-1.0, float("nan"), float("inf")])
def test_characteristic_length_refused(bupt, cl):
    with pytest.raises(fs.InputError, match="characteristic_length"):
        fs.degraded_indices(bupt, np.zeros(7), failed_joint=2, characteristic_length=cl)


def test_memory_budget_is_capped_by_physical_memory():
    phys = fs._core.physical_memory_bytes()
    with open("/proc/meminfo") as f:
        ram = int(next(l for l in f if l.startswith("MemTotal")).split()[1]) * 1024
    assert 0 < phys <= ram
    assert fs._core.memory_budget(phys / 2) == phys / 2
    with pytest.raises(fs.InputError, match="physical memory"):
        fs._core.memory_budget(phys * 1.01, "--memory-cap-mb")
    assert fs._core.default_memory_budget() <= min(2 * 2**30, phys / 2)


def test_build_map_memory_cap_above_ram_refused(bupt):
    mb = fs._core.physical_memory_bytes() / 2**20 * 2
    with pytest.raises(fs.InputError, match="memory_cap_mb.*physical memory"):
        fs.build_map(bupt, 2, 1.0, np.radians([0, 60, 30, 90, -60, 30, 0]), cell=2.0, samples=100,
                     memory_cap_mb=mb, progress=False)


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, "1"])
def test_bad_seeds_are_input_errors(bupt, seed):
    with pytest.raises(fs.InputError, match="seed"):
        fs.build_map(bupt, 2, 1.0, mode="monte-carlo", cell=2.0, samples=100, seed=seed, progress=False)


def _flat_chain_urdf(n_links, joint_text='<limit lower="-1" upper="1" effort="1" velocity="1"/>',
                     joint_type="revolute"):
    """A URDF whose links form one chain n_links long (flat XML: no nesting)."""
    parts = ['<robot name="chain"><link name="l0"/>']
    for i in range(1, n_links):
        parts.append(f'<link name="l{i}"/><joint name="j{i}" type="{joint_type}"><parent link="l{i - 1}"/>'
                     f'<child link="l{i}"/>{joint_text}</joint>')
    parts.append("</robot>")
    return "".join(parts)


def test_urdf_link_count_is_capped(tmp_path):
    """The URDF tree walks recurse once per link: more links than the cap are refused first."""
    cap = int(fs._core.CAPS["urdf_links"])
    p = write(tmp_path, "chain.urdf", _flat_chain_urdf(cap + 1))
    with pytest.raises(fs.InputError, match=f"{cap + 1} links, above the cap of {cap}") as e:
        fs.Robot.from_file(str(p))
    assert str(p) in str(e.value)


@pytest.mark.slow
def test_urdf_of_110000_chained_links_does_not_crash(tmp_path):
    """A flat 16 MB URDF of ~110 000 chained links overflowed the stack in the tree walk (SIGSEGV)."""
    text = _flat_chain_urdf(110_000, '<limit effort="1" velocity="1"/>')
    assert len(text) < 16e6
    p = write(tmp_path, "long.urdf", text)
    code = f"import freeswing as fs\ntry:\n fs.Robot.from_file({str(p)!r})\nexcept fs.InputError as e:\n print(e)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "links, above the cap" in r.stdout


def test_urdfdom_reason_is_in_the_message_not_on_stderr(tmp_path):
    """urdfdom tells why it refuses a file only on stderr (console_bridge): the reason, which names
    the element at fault, becomes part of the InputError, and nothing is printed."""
    text = URDF.read_text()
    i = text.index("<child link=")
    j = text.index("/>", i)
    p = write(tmp_path, "bad.urdf", text[:i] + '<child link="no_such_link"' + text[j:])
    code = f"import freeswing as fs\ntry:\n fs.Robot.from_file({str(p)!r})\nexcept fs.InputError as e:\n print(e)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert str(p) in r.stdout and "no_such_link" in r.stdout and "not a valid URDF" in r.stdout, r.stdout


def test_yaml_robot_joint_count_refused_before_the_joints_are_read(tmp_path):
    """13 joints, the 13th not even valid: the count is refused first (kMaxJoints = 12)."""
    import yaml

    doc = yaml.safe_load(bupt_text())
    doc["joints"] = doc["joints"] + doc["joints"][:5] + [{"d": "not a number"}]
    p = write(tmp_path, "13.yaml", yaml.safe_dump(doc))
    with pytest.raises(fs.InputError, match=r"field 'joints'.*13 joints; at most 12"):
        fs.Robot.from_file(str(p))


@pytest.mark.parametrize("yaml_text, field", [
    ("- {name: [a, b], box: {center: [0, 0, 9], size: [1, 1, 1]}}", r"obstacles\[0\]\.name"),
    ("- {[x]: 1}", r"obstacles\[0\]': a key must be a plain name"),
    ("- {sphere: {center: [0, 0, 1e300], radius: 1}}", r"obstacles\[0\]\.sphere\.center\[2\].*cap of 1e4 m"),
    ("- {capsule: {from: [0, 0, 9], to: [0, 0, 10], radius: 2e4}}", r"obstacles\[0\]\.capsule\.radius.*cap"),
    ("- {name: \"\\xff\", box: {center: [0, 0, 9], size: [1, 1, 1]}}\n- {name: \"\\xff\", sphere: {center: [0, 0, 9], radius: 1}}",
     r"obstacles\[1\]\.name"),
])
def test_obstacle_fields_are_checked(bupt, yaml_text, field):
    with pytest.raises(fs.InputError, match=field) as e:
        fs._core.CollisionWorld(bupt, yaml_text, "obs.yaml")
    assert "obs.yaml" in str(e.value)


def test_mesh_file_size_is_capped(bupt, tmp_path):
    """A mesh is read whole by assimp: a file above the cap is refused before it is opened."""
    big = tmp_path / "huge.stl"
    with open(big, "wb") as f:  # sparse: no disk used
        f.truncate(int(fs._core.CAPS["mesh_bytes"]) + 1)
    with pytest.raises(fs.InputError, match=r"mesh\.file.*above the cap"):
        fs._core.CollisionWorld(bupt, f"- {{mesh: {{file: {big}}}}}", str(tmp_path / "obs.yaml"))


def _bad_robot(tmp_path, value):
    text = bupt_text()
    assert "max_velocity_deg_s: 4," in text
    p = write(tmp_path, "r.yaml", text.replace("max_velocity_deg_s: 4,", f"max_velocity_deg_s: {value},", 1))
    fs.Robot.from_file(str(p))
    return p


def _bad_scenario(tmp_path, value):
    text = fs.data_path("scenarios", "paper_j2.yaml").read_text()
    assert "path_tolerance: 0.001" in text
    text = text.replace("path_tolerance: 0.001", f"path_tolerance: {value}", 1)
    text = text.replace("robot: ../robots/", f"robot: {fs.data_path('robots')}/", 1)
    p = write(tmp_path, "s.yaml", text)
    fs._core.load_scenario(str(p))
    return p


def _bad_obstacles(tmp_path, value):
    bupt = fs.Robot.from_file(str(BUPT))
    fs._core.CollisionWorld(bupt, f"- {{sphere: {{center: [0, 0, 9], radius: {value}}}}}", str(tmp_path / "obs.yaml"))


@pytest.mark.parametrize("value, why", [
    ("abc", "expected a number, got 'abc'"),
    (".nan", "must be finite"),
    ("-.inf", "must be finite"),
    ("[1, 2]", "expected a number"),
])
@pytest.mark.parametrize("read, field", [
    (_bad_robot, "joints[0] (J1).max_velocity_deg_s"),
    (_bad_scenario, "trajectory.path_tolerance"),
    (_bad_obstacles, "obstacles[0].sphere.radius"),
])
def test_one_number_reader_for_robot_scenario_and_obstacles(tmp_path, read, field, value, why):
    """The robot file, the scenario file and an obstacles list refuse a bad number in the same
    words, naming the file and the field."""
    name = {"_bad_robot": "r.yaml", "_bad_scenario": "s.yaml", "_bad_obstacles": "obs.yaml"}[read.__name__]
    with pytest.raises(fs.InputError) as e:
        read(tmp_path, value)
    assert str(e.value) == f"{tmp_path / name}: field '{field}': {why}"
