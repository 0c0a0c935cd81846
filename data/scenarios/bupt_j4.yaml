# ssrms_bupt with J4 free-swinging; configuration at failure as in paper_j2.yaml.
name: bupt_j4
description: ssrms_bupt with J4 free-swinging, at the paper end-effector pose (IK branch with J2 at 60 deg, the former paper_j2 configuration).
robot: ../robots/ssrms_bupt.yaml
failed_joint: J4
q_at_failure_deg: [116.564965, 60.000000, 44.653440, 105.429059, -76.508486, -87.304642, 168.683867]
dq_at_failure_deg_s: [0, 0, 0, 0, 0, 0, 0]
seed: 1
lock_angle:
  step_deg: 1
  # The paper's (100, 9, 0.85) leave set B empty with J4 locked (best over set A: w ~ 20-50,
  # kappa ~ 25-40, s ~ 0.25; see `freeswing lock-angle`), so they are relaxed here.
  thresholds: {manipulability: 10, condition_number: 40, min_singular_value: 0.2}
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
    # A goal reachable by the degraded arm on its branch (the paper's goal is not, with J4 locked),
    # chosen with the treatment's own map; its straight line crosses unreachable cells.
    # With J4 (the elbow) locked, the workspace at this attitude is a thin shell, one cell thick at
    # 0.5 m: its traversable cells form one sheet connected through edges and corners, but no face
    # path joins start and goal. The default (conservative) planner therefore answers infeasible
    # (exit 3) and says that with planning.corner_cutting: true (the paper's geometry) a path of
    # ~29 m exists, whose trajectory then follows it within 0.001 m (tests/python/pipeline/test_treat.py).
    - {name: far_goal, goal: [-2.75, -5.25, -4.25]}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
