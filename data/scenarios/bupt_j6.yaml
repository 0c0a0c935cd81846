# ssrms_bupt with J6 free-swinging; configuration at failure as in paper_j2.yaml.
name: bupt_j6
description: ssrms_bupt with J6 free-swinging, paper pose, IK branch with J6 at -70 deg.
robot: ../robots/ssrms_bupt.yaml
failed_joint: J6
# Configuration at failure: the pose of the other bupt scenarios, on the IK branch with J6 at
# -70 deg (freeswing.ik_locked(robot, 6, -70 deg, pose)). With this pose kept, J6 can only lie in
# [-104.5, -66.5] or [66.5, 104.5] deg, and J5 moves carry J6 toward -90 deg (its largest
# inertia about J5): from the old -87.3 deg only [-113.6, -87.3] was reachable; from -70 deg
# pd-shooting settles J6 anywhere in about [-88, -70] deg (J5 -69.95 -> -33.15 deg for -85 deg).
# The J5 move to the study's angle (-74 deg) brings the end link (L7) into the second boom (L4)
# at t = 1.87 s: that motion is refused, and J3 braked in motion treats it (docs/collision.md).
q_at_failure_deg: [111.368307823, 119.400047963, 50.020471401, 106.205407631, -69.952382880, -70.000000000, -132.773972881]
dq_at_failure_deg_s: [0, 0, 0, 0, 0, 0, 0]
seed: 1
lock_angle:
  step_deg: 1
  # The paper's (100, 9, 0.85) leave set B empty with J6 locked (best over set A: w ~ 20-50,
  # kappa ~ 25-40, s ~ 0.25; see `freeswing lock-angle`), so they are relaxed here.
  thresholds: {manipulability: 25, condition_number: 40, min_singular_value: 0.2}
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
    # A goal reachable by the degraded arm on its branch (the paper's goal is not, with J6 locked),
    # chosen with the treatment's own map; its straight line crosses unreachable cells.
    - {name: far_goal, goal: [4.25, 0.25, -6.25]}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
