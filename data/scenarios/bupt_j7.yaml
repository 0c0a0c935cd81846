# ssrms_bupt with J7 free-swinging; configuration at failure as in paper_j2.yaml.
name: bupt_j7
description: ssrms_bupt with J7 free-swinging, at the paper end-effector pose (IK branch with J2 at 60 deg, the former paper_j2 configuration).
robot: ../robots/ssrms_bupt.yaml
failed_joint: J7
# Adjustment: J7 cannot be moved by J6. The last link is axisymmetric about J7 (COM on the axis,
# Ixx = Iyy), so nothing depends on J7's angle and it is not coupled to J6 at all: it comes to
# rest where friction stops it. Rest to rest adjust_passive refuses any other target with that
# explanation; braked in motion (J2 still moving) it is shifted, and the pipeline locks J7 within
# the band the healthy joints can brake it at that way (docs/dynamics.md, "Cyclic joints in treat").
q_at_failure_deg: [116.564965, 60.000000, 44.653440, 105.429059, -76.508486, -87.304642, 168.683867]
dq_at_failure_deg_s: [0, 0, 0, 0, 0, 0, 0]
seed: 1
lock_angle:
  step_deg: 1
  thresholds: {manipulability: 100, condition_number: 9, min_singular_value: 0.85}
  samples: 50000
  seeds: 3
  cell: 0.5
adjustment:
  controller: pd-shooting
map:
  mode: fixed-attitude-branch
  cell: 0.5
planning:
  planner: astar-ikpi
  compare_with: [astar]
  r: 5
  u_min: 1.2
  reduce: true
  tasks:
    - {name: paper_goal, goal: [4.50, 2.40, 0.30]}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
