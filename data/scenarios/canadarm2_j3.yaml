# The real SSRMS (canadarm2, Nguyen & Hughes 1994) with J3 (shoulder pitch) free-swinging.
name: canadarm2_j3
description: Canadarm2 with the shoulder pitch joint (J3) free-swinging.
robot: ../robots/canadarm2.yaml
failed_joint: J3
q_at_failure_deg: [10, -30, 20, -60, 40, 20, -10]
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
  mode: fixed-attitude
  cell: 0.75
planning:
  planner: astar-ikpi
  compare_with: [astar]
  r: 5
  u_min: 1.2
  reduce: true
  tasks:
    - {name: reach_in, goal: [8.0, -4.0, 3.0]}
trajectory: {ds: 0.02, dt: 0.1, path_tolerance: 0.001}
