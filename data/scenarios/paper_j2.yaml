# The paper's case (Chen et al. 2018, §5): SSRMS-type arm (ssrms_bupt), J2 free-swinging.
# The paper does not give the configuration at failure. We take one with the same end-effector
# pose as the paper's optimal locked configuration
#   [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61] deg
# on the same IK branch (freeswing.ik_locked(robot, 2, 76 deg, pose), the solution nearest the
# paper's), with J2 at 76 deg and turning at +4 deg/s (its speed limit) when it failed.
# Why J2 is moving: at this pose J2 = 88..94 deg lies near a MINIMUM of J1's effective inertia
# M_aa - M_ap^2/M_pp (J2 ~ 90 deg brings the booms closest to J1's axis), and a rest-to-rest move
# of J1 always carries J2 toward LARGER inertia, i.e. away from ~90 deg (docs/dynamics.md). With
# J2 coasting toward the target (friction alone would stop it at 76 + 5 s x 4 deg/s = 96 deg),
# J1's move trims where J2 comes to rest. Within J1's own limits (4 deg/s, 2 deg/s^2) pd-shooting
# can bring J2 to rest only within [93.4, 102] deg from this state, so of the angles tied on
# volume (86..97 deg) the treatment locks J2 at 94 deg, the reachable one whose configuration is
# nearest the arm once J2 is braked (J1 +12.8 deg, at rest after 5.2 s; J2 braked after 29.5 s).
# With J2 at rest at failure only [52, 76] deg is reachable. The adjustment uses the defaults: pd-shooting, omega_n 0.75 rad/s, zeta 1, friction
# M_pp / 5 s (120 N m s/rad here).
name: paper_j2
description: Paper scenario - J2 of the SSRMS-type arm swings freely; goal [4.50, 2.40, 0.30] m.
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
    # A goal across J1's axis, where the joints change fast from cell to cell: on the branch map
    # of the arm after the treatment (the paper configuration's own IK branch) its straight line
    # (6.8 m) is reachable and followed; with J2 at rest at failure (locked then at 75 deg,
    # another map) it crosses cells that branch does not reach, and astar-ikpi goes around
    # (7.2 m, 3 waypoints). Two of the straight line's cells at 94 deg were refused by the former
    # branch-map step bound (a 25.6 deg change to a corner neighbour 0.87 m away, judged as if it
    # were one cell away). The former goal [0.25, 0.25, -2.75] was reachable only on the branch
    # the former IKPI-first choice drove the arm to (J1 -56 deg).
    - {name: detour, goal: [-0.25, 1.25, 3.75]}
trajectory: {ds: 0.01, dt: 0.05, path_tolerance: 0.001}
