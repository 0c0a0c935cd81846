"""`freeswing lock-angle` refuses a lock that leaves the arm no 6-DOF end-effector pose, as treat
does (scenario.cpp's redundancy_refusal), before any sampling: the rank of the remaining joints'
Jacobian is checked here independently, by finite differences of FK."""
import numpy as np

import freeswing as fs
from freeswing.cli import main
from third_party_arms import synthetic_7dof_urdf


def fd_jacobian_rank(robot, q, locked, h=1e-6):
    """Rank of the 6 × 6 Jacobian of the joints other than `locked` (central differences of FK:
    position and the rotation's axis-angle increment)."""
    cols = []
    for i in range(robot.n):
        if i == locked:
            continue
        dq = np.zeros(robot.n)
        dq[i] = h
        Tp, Tm = robot.fk(q + dq), robot.fk(q - dq)
        dR = Tp[:3, :3] @ Tm[:3, :3].T
        w = 0.5 * np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]])
        cols.append(np.r_[(Tp[:3, 3] - Tm[:3, 3]), w] / (2 * h))
    s = np.linalg.svd(np.array(cols).T, compute_uv=False)
    return int(np.sum(s > 1e-6 * s[0]))


def test_locked_elbow_of_a_spherical_wrist_arm_is_refused(tmp_path, capsys):
    urdf = tmp_path / "srs7.urdf"
    urdf.write_text(synthetic_7dof_urdf([170, 120, 170, 120, 170, 120, 175]))
    robot = fs.Robot.from_file(str(urdf))
    rng = np.random.default_rng(0)
    # J4 locked: the shoulder and the wrist are spherical, so the wrist centre stays at one
    # distance from the shoulder: rank 5 everywhere (checked by finite differences); J3 locked: 6.
    assert all(fd_jacobian_rank(robot, q, 3) == 5 for q in rng.uniform(-1, 1, (5, 7)))
    assert fd_jacobian_rank(robot, rng.uniform(-1, 1, 7), 2) == 6
    assert "rank < 6" in fs._core.redundancy_refusal(robot, "J4")
    assert fs._core.redundancy_refusal(robot, "J3") == ""
    q = ["10", "30", "0", "60", "0", "40", "0"]
    code = main(["lock-angle", "--robot", str(urdf), "--failed-joint", "J4", "--q-deg", *q, "--samples", "2000"])
    err = capsys.readouterr().err
    assert code == 3
    assert "cannot move the end-effector in all 6 directions" in err and "with j4 locked" in err.lower()
