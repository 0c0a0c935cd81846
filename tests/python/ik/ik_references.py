"""Independent references shared by the locked-IK tests: EAIK's exact solutions (pip `eaik`, an
analytic solver of its own) and the numpy pose residual the Newton searches step on (robot.fk and
robot.jacobian only, no freeswing IK)."""
import numpy as np
from eaik.IK_HP import HPRobot


def eaik_exact(robot, joint0, angle, T):
    """EAIK's exact solutions (not least-squares; joint ranges not applied) for the H-P model of
    robot at q = 0, joint0 (0-based) fixed at angle, end-effector pose T."""
    F = robot.joint_frames(np.zeros(robot.n))
    o = F[:, :3, 3]
    e = HPRobot(F[: robot.n, :3, 2], np.vstack([o[0], np.diff(o, axis=0)]),
                fixed_axes=[(joint0, angle)])
    assert e.hasKnownDecomposition()
    Te = T.copy()
    Te[:3, :3] = T[:3, :3] @ F[robot.n, :3, :3].T
    s = e.IK(Te)
    return np.array(s.Q).reshape(-1, robot.n)[~np.asarray(s.is_LS, bool)]


def newton_residual(robot, Q, T, free):
    """At the configurations Q (N, n): the Jacobian's free columns (N, 6, len(free)) and the pose
    residual (N, 6), the position T - FK and the rotation's vee of R_t R^T (small-angle error)."""
    F = robot.fk(Q)
    J = robot.jacobian(Q)[:, :, free]
    ep = T[:3, 3] - F[:, :3, 3]
    Re = np.einsum("ij,nkj->nik", T[:3, :3], F[:, :3, :3])  # R_t R^T
    w = 0.5 * np.stack([Re[:, 2, 1] - Re[:, 1, 2], Re[:, 0, 2] - Re[:, 2, 0], Re[:, 1, 0] - Re[:, 0, 1]], axis=1)
    return J, np.concatenate([ep, w], axis=1)
