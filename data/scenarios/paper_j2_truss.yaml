# The paper's case (paper_j2.yaml: SSRMS-type arm, J2 free-swinging, the same failure) beside a
# station truss: a 0.6 x 0.6 x 6 m beam stands across the straight line from the pose at failure
# to the goal [5.75, 0.25, -3.25] m. The arm's end link would strike it on the straight line
# (link L7 and obstacle 'truss'); on the map the cells whose branch configuration collides are
# unreachable (the map's collision layer), the improved A* goes around the beam, and the
# trajectory along the planned path is certified collision-free (docs/collision.md).
# The goal lies on the IK branch of the configuration the treatment now chooses (the nearest to
# the arm once J2 is braked); the former goal [6.25, -0.25, -3.25] was reachable only on the branch
# the former IKPI-first choice drove the arm to (J1 -56 deg, a 12 m end-effector swing).
name: paper_j2_truss
description: Paper scenario beside a truss - the straight line to the goal strikes the beam, the planned path goes around it.
robot: ../robots/ssrms_bupt.yaml
failed_joint: J2
q_at_failure_deg: [115.624920541, 76.000000000, 45.641606240, 105.431264912, -76.433979715, -82.051102988, -176.106940347]
dq_at_failure_deg_s: [0, 4, 0, 0, 0, 0, 0]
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
  # The IK branch the arm is on after stage 2 (the path follower cannot change branch).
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
    - {name: around_truss, goal: [5.75, 0.25, -3.25]}
obstacles:
  - {name: truss, box: {center: [5.68, 1.25, -1.70], size: [0.6, 0.6, 6.0]}}
collision: {self: true, clearance: 0.0}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
