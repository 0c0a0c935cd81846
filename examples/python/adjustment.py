"""Stage 2, the underactuated adjustment (docs/dynamics.md): J1 drives the free-swinging J2 to
the lock angle through the dynamic coupling, the brake catches it, then the healthy joints move to
the chosen configuration. 10 ms steps keep it quick."""
import numpy as np

import freeswing as fs

robot = fs.Robot.from_file(fs.data_path("robots", "ssrms_bupt.yaml"))
q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
dq = np.radians([0, 4, 0, 0, 0, 0, 0])  # J2 turning at 4 deg/s when it failed
r = fs.adjust(robot, "J2", q, np.radians(95), fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.01)), dq=dq)
print(f"{r.active_joint} drove J2 to {np.degrees(r.passive.passive_final):.2f} deg; braked after "
      f"{r.passive.passive_settle_time:.1f} s; status {r.status}")
assert r.passive.settled and abs(np.degrees(r.passive.passive_final) - 95) < 1.0
