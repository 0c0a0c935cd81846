"""An independent numpy model of a standard-DH robot file (ssrms_bupt, canadarm2), written from
the file's numbers, for the tests' physics checks."""
import numpy as np


def dh_mass_matrix(joints, q):
    """Joint-space inertia of a standard-DH chain, from the file's numbers: sum over links of
    m Jv^T Jv + Jw^T R I R^T Jw (COM and inertia about it in the link's own frame i)."""
    n = len(joints)
    T = np.eye(4)
    origins, axes, frames = [T[:3, 3].copy()], [T[:3, 2].copy()], []
    for j, th in zip(joints, q):
        th, al = th + np.radians(j.get("offset_deg", 0)), np.radians(j["alpha_deg"])
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        T = T @ np.array([[ct, -st * ca, st * sa, j["a"] * ct], [st, ct * ca, -ct * sa, j["a"] * st],
                          [0, sa, ca, j["d"]], [0, 0, 0, 1]])
        frames.append(T.copy())
        origins.append(T[:3, 3].copy()), axes.append(T[:3, 2].copy())
    M = np.zeros((n, n))
    for i, j in enumerate(joints):
        R, p = frames[i][:3, :3], frames[i][:3, 3]
        c = p + R @ np.asarray(j["com"], float)
        Jv, Jw = np.zeros((3, n)), np.zeros((3, n))
        for m in range(i + 1):
            Jw[:, m] = axes[m]
            Jv[:, m] = np.cross(axes[m], c - origins[m])
        I = R @ np.diag(j["inertia"]) @ R.T
        M += j["mass"] * Jv.T @ Jv + Jw.T @ I @ Jw
    return M
