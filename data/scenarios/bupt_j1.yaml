# ssrms_bupt with J1 free-swinging; configuration at failure as in paper_j2.yaml.
name: bupt_j1
description: ssrms_bupt with J1 free-swinging, at the paper end-effector pose (IK branch with J2 at 60 deg, the former paper_j2 configuration).
robot: ../robots/ssrms_bupt.yaml
failed_joint: J1
# Adjustment: J1 cannot be moved by J2 in orbit. Nothing in the 2-DOF model depends on J1's
# angle (fixed base, no gravity torque about a vertical J1), so J1's momentum changes by friction
# alone and it comes to rest at q1 + p1/mu whatever J2 does (here at rest: where it failed).
# Rest to rest adjust_passive refuses any other target with that explanation; braked in motion a
# healthy joint shifts it, and the pipeline locks J1 within the band the healthy joints can brake
# it at that way (docs/dynamics.md, "Cyclic joints in treat").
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
  u_min: 1.0
  reduce: true
  tasks:
    # A goal reachable by the degraded arm on its branch (the paper's goal is not, with J1 locked),
    # chosen with the treatment's own map; its straight line crosses unreachable cells.
    # On this branch map start and goal are joined only through cells that meet at edges and
    # corners (not even merely reachable cells share faces along the way), so the default
    # (conservative) planner answers infeasible (exit 3) and says that with
    # planning.corner_cutting: true (the paper's geometry) a path of ~8.7 m exists, whose
    # trajectory then follows it within 0.001 m (tests/python/pipeline/test_treat.py).
    - {name: far_goal, goal: [8.25, 4.25, 2.75]}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
