# The fault-tolerance atlas of the paper task: ssrms_bupt moving its end-effector to the paper's
# goal [4.50, 2.40, 0.30] m. paper_task.csv holds 20 states evenly spaced in time along the joint
# trajectory that `freeswing treat` computes for the task paper_goal of scenarios/paper_j2.yaml
# (made by tools/make_mission.py), with the joint rates at each state.
#   freeswing atlas data/missions/paper_task.yaml --out paper_task.parquet
# For every state and every joint J1..J7: the lock-angle study (as `freeswing lock-angle`), the
# adjustment (as `freeswing adjust`), and whether the goal can still be reached afterwards.
name: paper_task
robot: ../robots/ssrms_bupt.yaml
mission: paper_task.csv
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
  r: 5
  u_min: 1.2
  reduce: true
  tasks:
    - {name: paper_goal, goal: [4.50, 2.40, 0.30]}
