# The real SSRMS (canadarm2, Nguyen & Hughes 1994) with J3 (shoulder pitch) free-swinging.
name: canadarm2_j3
description: Canadarm2 with the shoulder pitch joint (J3) free-swinging.
robot: ../robots/canadarm2.yaml
failed_joint: J3
# Configuration at failure: the pose of [10, -30, 20, -60, 40, 20, -10] deg, on the IK branch with
# J3 at 40 deg (freeswing.ik_locked(robot, 3, 40 deg, pose)). From J3 = 20 deg on the original
# branch a J2 move can only carry J3 up to ~34 deg (toward larger inertia about J2); from 40 deg on
# this branch it carries J3 down to anywhere in [-13.7, 40] deg, which holds the middle of its
# range: pd-shooting settles J3 at 0 deg with J2 moving -29.8 -> -146.5 deg (limits +-270).
q_at_failure_deg: [-22.994777795, -29.840938795, 40.000000000, -58.849295014, 24.675684796, 21.327769333, 20.469985595]
seed: 1
lock_angle:
  step_deg: 1
  thresholds: {manipulability: 100, condition_number: 20, min_singular_value: 0.5}
  samples: 50000
  seeds: 3
  cell: 0.75
adjustment:
  controller: pd-shooting
map:
  mode: fixed-attitude-branch
  cell: 0.75
planning:
  planner: astar-ikpi
  compare_with: [astar]
  r: 5
  u_min: 1.2
  reduce: true
  tasks:
    # Reachable on the arm's branch after the treatment; the straight line crosses unreachable cells.
    - {name: reach_over, goal: [10.88, 2.62, 3.38]}
trajectory: {ds: 0.02, dt: 0.1, path_tolerance: 0.001}
