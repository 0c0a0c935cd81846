"""Robot loading, kinematics and degraded indices through the Python API, checked against
numpy computations written here (SVD, determinants, finite differences)."""
import json
import subprocess
import sys

import numpy as np
import pytest

import freeswing as fs
from conftest import random_q

PAPER_Q_DEG = [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61]


def test_api_shapes(bupt):
    assert bupt.n == 7
    assert bupt.joint_names == [f"J{i}" for i in range(1, 8)]
    Q = random_q(bupt, 5)
    assert bupt.fk(Q[0]).shape == (4, 4)
    assert bupt.fk(Q).shape == (5, 4, 4)
    assert bupt.positions(Q).shape == (5, 3)
    assert bupt.jacobian(Q[0]).shape == (6, 7)
    assert bupt.jacobian(Q).shape == (5, 6, 7)
    assert bupt.mass_matrix(Q[0]).shape == (7, 7)
    d = fs.degraded_indices(bupt, Q, failed_joint=2)
    assert list(d.to_dict()) == ["manipulability", "condition_number", "min_singular_value"]
    assert all(v.shape == (5,) for v in d.to_dict().values())
    assert all(getattr(d, k) is v for k, v in d.to_dict().items())  # the fields themselves, not copies
    np.testing.assert_allclose(bupt.positions(Q), bupt.fk(Q)[:, :3, 3], atol=0)


def test_paper_locked_configuration(bupt):
    """ssrms.md: at the paper's optimal configuration with J2 failed, w ≈ 149, κ ≈ 6.8,
    s ≈ 0.925, end-effector ≈ (5.10, 2.75, -0.14) m — it passes the paper's thresholds."""
    q = np.radians(PAPER_Q_DEG)
    d = fs.degraded_indices(bupt, q[None], failed_joint="J2")
    assert d.manipulability[0] == pytest.approx(149, abs=0.5)
    assert d.condition_number[0] == pytest.approx(6.8, abs=0.05)
    assert d.min_singular_value[0] == pytest.approx(0.925, abs=0.001)
    np.testing.assert_allclose(bupt.fk(q)[:3, 3], [5.10, 2.75, -0.14], atol=0.005)


@pytest.mark.parametrize("fj", [1, 2, 4, 7])
def test_indices_against_numpy_svd(bupt, fj):
    Q = random_q(bupt, 200, seed=fj)
    d = fs.degraded_indices(bupt, Q, failed_joint=fj)
    J = bupt.jacobian(Q)
    Jf = np.delete(J, fj - 1, axis=2)
    s = np.linalg.svd(Jf, compute_uv=False)
    np.testing.assert_allclose(d.manipulability, s.prod(axis=1), rtol=1e-9)
    np.testing.assert_allclose(d.min_singular_value, s[:, -1], rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(d.condition_number, s[:, 0] / s[:, -1], rtol=1e-8)
    # Same as sqrt(det(J_f J_fᵀ)) with the column zeroed (docs/method.md §2), where that is well-conditioned.
    Jz = J.copy()
    Jz[:, :, fj - 1] = 0
    det = np.sqrt(np.abs(np.linalg.det(Jz @ np.swapaxes(Jz, 1, 2))))
    np.testing.assert_allclose(d.manipulability, det, rtol=1e-6)


def test_fewer_than_six_columns_is_not_zero(bupt):
    """With two joints locked (5 columns) det(JJᵀ) = 0, but the product of the 5 singular values is not."""
    Q = random_q(bupt, 20, seed=3)
    d = fs.degraded_indices(bupt, Q, failed_joint=[2, 5])
    s = np.linalg.svd(np.delete(bupt.jacobian(Q), [1, 4], axis=2), compute_uv=False)
    assert s.shape[1] == 5
    np.testing.assert_allclose(d.manipulability, s.prod(axis=1), rtol=1e-9)
    assert np.all(d.manipulability > 0)


def test_characteristic_length_scales_linear_rows(bupt):
    Q = random_q(bupt, 50, seed=4)
    L = 5.0
    d = fs.degraded_indices(bupt, Q, failed_joint=2, characteristic_length=L)
    J = np.delete(bupt.jacobian(Q), 1, axis=2)
    J[:, :3, :] /= L
    s = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(d.condition_number, s[:, 0] / s[:, -1], rtol=1e-8)


def test_jacobian_finite_differences(canadarm2_urdf):
    r = canadarm2_urdf
    q = random_q(r, 1, seed=9)[0]
    J = r.jacobian(q)
    h = 1e-6
    for i in range(r.n):
        e = np.zeros(r.n)
        e[i] = h
        v = (r.fk(q + e)[:3, 3] - r.fk(q - e)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, i], v, atol=1e-6)


def test_dh_and_urdf_canadarm2_agree(canadarm2, canadarm2_urdf):
    Q = random_q(canadarm2, 100, seed=5)
    np.testing.assert_allclose(canadarm2.fk(Q), canadarm2_urdf.fk(Q), atol=1e-9)
    for q in Q[:5]:
        np.testing.assert_allclose(canadarm2.mass_matrix(q), canadarm2_urdf.mass_matrix(q),
                                   rtol=1e-9, atol=1e-6)
    # Reach about 17 m (ssrms.md)
    assert 16.0 < np.linalg.norm(canadarm2.positions(Q), axis=1).max() < 18.5


def test_mass_matrix_symmetric_positive_definite(bupt):
    for q in random_q(bupt, 10, seed=6):
        M = bupt.mass_matrix(q)
        np.testing.assert_allclose(M, M.T, atol=1e-9)
        assert np.linalg.eigvalsh(M).min() > 0


def test_batched_results_do_not_depend_on_thread_count(bupt):
    Q = random_q(bupt, 5000, seed=7)
    old = fs.num_threads()
    try:
        fs.set_num_threads(1)
        a = fs.degraded_indices(bupt, Q, 2), bupt.jacobian(Q), bupt.fk(Q)
        fs.set_num_threads(2)
        b = fs.degraded_indices(bupt, Q, 2), bupt.jacobian(Q), bupt.fk(Q)
    finally:
        fs.set_num_threads(old)
    for k in fs.dwwikp.INDEX_KEYS:
        assert np.array_equal(getattr(a[0], k), getattr(b[0], k))
    assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])


# ---- errors name the bad argument or field -------------------------------------------------

@pytest.mark.parametrize("bad, word", [
    (np.zeros(6), "q"), (np.zeros((3, 6)), "q"), (np.zeros((2, 2, 7)), "q"),
    (np.array([0, 0, np.nan, 0, 0, 0, 0.0]), "NaN"), ("abc", "q"),
])
def test_bad_q_raises_value_error(bupt, bad, word):
    with pytest.raises(ValueError, match=word):
        bupt.fk(bad)


@pytest.mark.parametrize("fj", [0, 8, "J9", "elbow", -1, 2.5])
def test_bad_failed_joint(bupt, fj):
    with pytest.raises(ValueError, match="failed_joint"):
        fs.degraded_indices(bupt, np.zeros((1, 7)), failed_joint=fj)


def test_inf_in_batch_names_row(bupt):
    Q = np.zeros((4, 7))
    Q[2, 3] = np.inf
    with pytest.raises(fs.InputError, match=r"row 2.*J4"):
        bupt.positions(Q)


BASE = """name: t
joints:
  - {offset_deg: 0, d: 0.5, a: 0, alpha_deg: 90, mass: 1, com: [0,0,0], inertia: [1,1,1]}
  - {offset_deg: 0, d: 0, a: 1, alpha_deg: 0, mass: 1, com: [0,0,0], inertia: [1,1,1]}
"""


@pytest.mark.parametrize("old, new, field", [
    ("d: 0.5", "d: abc", "d"),
    ("d: 0.5, ", "", "d"),
    ("mass: 1,", "mass: -1,", "mass"),
    ("inertia: [1,1,1]}\n  - ", "inertia: [1,1,5]}\n  - ", "triangle"),
    ("alpha_deg: 90", "alpha_deg: 90, alfa: 1", "alfa"),
    ("alpha_deg: 90", "alpha_deg: 90, limits_deg: [10, -10]", "limits_deg"),
    ("name: t", "name: t\nconvention: weird", "convention"),
    ("d: 0.5", "d: .nan", "d"),
    ("joints:", "joint:", "joint"),
])
def test_malformed_yaml_names_field(tmp_path, old, new, field):
    p = tmp_path / "r.yaml"
    text = BASE.replace(old, new, 1)
    assert text != BASE
    p.write_text(text)
    with pytest.raises(ValueError, match=field):
        fs.Robot.from_file(str(p))


def test_missing_and_unparsable_files(tmp_path):
    with pytest.raises(ValueError, match="cannot open"):
        fs.Robot.from_file(str(tmp_path / "nope.yaml"))
    p = tmp_path / "bad.yaml"
    p.write_text("joints: [unclosed")
    with pytest.raises(ValueError, match="YAML"):
        fs.Robot.from_file(str(p))
    u = tmp_path / "bad.urdf"
    u.write_text("<robot name='x'><link name='a'/><joint name='j' type='prismatic'><parent link='a'/>"
                 "<child link='b'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint><link name='b'/></robot>")
    with pytest.raises(ValueError, match="revolute"):
        fs.Robot.from_file(str(u))
    with pytest.raises(ValueError, match="file type"):
        fs.Robot.from_file(str(tmp_path / "robot.txt"))


def test_urdf_tree_needs_a_tip_when_it_has_several(tmp_path):
    u = tmp_path / "tree.urdf"
    j = lambda n, c: (f"<joint name='{n}' type='revolute'><parent link='a'/><child link='{c}'/>"
                      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>")
    u.write_text("<robot name='x'><link name='a'/><link name='b'/><link name='c'/>" + j("j1", "b") + j("j2", "c") + "</robot>")
    with pytest.raises(ValueError, match=r"several tips below base link 'a': 'b' \(1 joints\), 'c' \(1 joints\)"):
        fs.Robot.from_file(str(u))
    assert fs.Robot.from_file(str(u), tip_link="c").joint_labels == ["j2"]


def test_cli_info_and_demo(tmp_path):
    out = tmp_path / "info.json"
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "info", "--robot",
                        str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
                        "--q-deg", *map(str, PAPER_Q_DEG), "--json", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["condition_number"] == pytest.approx(6.78, abs=0.01)
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "info", "--robot",
                        str(fs.data_path("robots", "ssrms_bupt.yaml")), "--q-deg", "1", "2"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "q-deg" in r.stderr and "Traceback" not in r.stderr
