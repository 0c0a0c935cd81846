# The paper's case (Chen et al. 2018, §5): SSRMS-type arm (ssrms_bupt), J2 free-swinging.
# The paper does not give the configuration at failure. We take the one that has the same
# end-effector pose as the paper's optimal locked configuration
#   [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61] deg
# but with J2 at 60 deg (found by continuation of the 6-DOF IK from J2 = 92 deg down to 60 deg),
# so the lock-angle study has to rediscover an angle near the paper's 92 deg for this pose.
name: paper_j2
description: Paper scenario - J2 of the SSRMS-type arm swings freely; goal [4.50, 2.40, 0.30] m.
robot: ../robots/ssrms_bupt.yaml
failed_joint: J2
q_at_failure_deg: [116.564965, 60.000000, 44.653440, 105.429059, -76.508486, -87.304642, 168.683867]
dq_at_failure_deg_s: [0, 0, 0, 0, 0, 0, 0]
seed: 1
lock_angle:
  step_deg: 1
  thresholds: {manipulability: 100, condition_number: 9, min_singular_value: 0.85}
  # 400 000 samples per angle, not the paper's 50 000: with 50 000 the volume curve is flat
  # within noise from 60 to 120 deg and the choice is decided by noise (docs/lock_angle.md).
  samples: 400000
  seeds: 2
  cell: 0.5
adjustment:
  controller: pd-shooting
map:
  mode: fixed-attitude
  cell: 0.5
planning:
  planner: astar-ikpi
  compare_with: [astar]
  r: 5
  u_min: 1.2
  reduce: true
  tasks:
    - {name: paper_goal, goal: [4.50, 2.40, 0.30]}
    # A goal on the far side whose straight line crosses unreachable cells (5 on the paper's
    # map data/maps/paper_j2_map.npz) and whose traditional A* path passes cells below U_min.
    - {name: detour, goal: [-3.75, -2.25, -6.75]}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
