"""Stage 3, the DWWIKP map (docs/dwwikp.md): the workspace of the degraded arm with J2 locked,
every cell's inverse-kinematics performance index at the attitude the end-effector had at
failure. 1 m cells keep it quick."""
import numpy as np

import freeswing as fs

robot = fs.Robot.from_file(fs.data_path("robots", "ssrms_bupt.yaml"))
q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
m = fs.build_map(robot, "J2", np.radians(92), robot.fk(q), options=fs.MapOptions(mode="fixed-attitude", cell=1.0))
reachable = np.isfinite(m.ikpi)
print(f"map {m.ikpi.shape}: {reachable.sum()} reachable cells, IKPI {np.nanmin(m.ikpi):.2f}..{np.nanmax(m.ikpi):.2f}")
assert reachable.any()
