"""Stage 1, the lock-angle study (docs/lock_angle.md): where to brake a free-swinging J2 of the
paper's arm so that the degraded arm keeps the most workspace. Test-sized: 5 000 samples per
angle, 10 deg steps over 80-110 deg."""
import numpy as np

import freeswing as fs

robot = fs.Robot.from_file(fs.data_path("robots", "ssrms_bupt.yaml"))
q_at_failure = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
opts = fs.LockAngleOptions(samples=5000, seeds=1, step=np.radians(10), range=np.radians((80, 110)))  # radians
res = fs.lock_angle_study(robot, "J2", q=q_at_failure, options=opts)
print(f"lock J2 at {res.best_angle_deg:.0f} deg: set A {res.set_a_count}, B {res.set_b_count}, C {res.set_c_count}")
best = res.candidates[res.best]
print(f"workspace volume there {best.volume:.1f} m^3")
# The chosen configuration keeps the end-effector pose the arm had when J2 failed.
q_best = np.radians(res.best_configuration_deg)
assert np.allclose(robot.fk(q_best), robot.fk(q_at_failure), atol=1e-9)
