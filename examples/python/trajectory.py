"""Stage 5, the joint trajectory (docs/planning.md): a joint path of the arm with J2 braked, timed
within every joint's speed and acceleration limits (the robot file's)."""
import numpy as np

import freeswing as fs

robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
P = np.radians([[115.6, 76, 45.6, 105.4, -76.4, -82.1, -176.1], [110.0, 76, 50, 100, -70, -80, -170]])
G = robot.fk(P[-1])
tr = fs.joint_path_trajectory(robot, "J2", P, G[:3, 3], G[:3, :3], dt=0.1)
print(f"ok {tr.ok}: {tr.duration:.2f} s")
# The limits are law: speeds by finite differences of the written positions.
q = np.asarray(tr.q)
v = np.abs(np.diff(q, axis=0)) / np.diff(tr.t)[:, None]
assert tr.ok and (v <= np.asarray(robot.max_velocity) * (1 + 1e-6)).all()
