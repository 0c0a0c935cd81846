"""Stage 4, fault-tolerant planning (docs/planning.md): a path on the packaged map of the paper's
case from the end-effector at failure to the paper's goal, keeping the IKPI above u_min."""
import numpy as np

import freeswing as fs
from freeswing.voxelmap import VoxelMap

vmap = VoxelMap.load(fs.data_path("maps", "paper_j2_map.npz"))
start, goal = [5.10, 2.75, -0.14], [4.5, 2.4, 0.3]
res = fs.plan(vmap, start, goal, planner="astar-ikpi", r=5, u_min=1.2, reduce=True, seed=0)
print(f"found {res.found}: {len(res.waypoints)} waypoints, {res.length_m:.2f} m, min IKPI {res.min_ikpi:.2f}")
assert res.found and res.length_m >= np.linalg.norm(np.subtract(goal, start)) - 1e-9
