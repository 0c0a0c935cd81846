# KUKA LBR iiwa 14 R820 (a third-party arm for the tests and benchmarks), from its published
# standard DH parameters: a spherical shoulder (J1-J3) and a spherical wrist (J5-J7), 0.42 m upper
# arm, 0.40 m forearm. Limits from the datasheet. Dynamics: nominal link masses spread along
# each link (test values, not the manufacturer's).
name: kuka_iiwa14
convention: standard
joints:
  - {offset_deg: 0, d: 0.36, a: 0.0, alpha_deg: -90, limits_deg: [-170, 170], max_velocity_deg_s: 85, mass: 4.0, com: [0, 0.03, 0.12], inertia: [0.1, 0.09, 0.02]}
  - {offset_deg: 0, d: 0.0, a: 0.0, alpha_deg: 90, limits_deg: [-120, 120], max_velocity_deg_s: 85, mass: 4.0, com: [0, 0.06, 0.016], inertia: [0.05, 0.018, 0.044]}
  - {offset_deg: 0, d: 0.42, a: 0.0, alpha_deg: 90, limits_deg: [-170, 170], max_velocity_deg_s: 100, mass: 3.0, com: [0, 0.03, -0.13], inertia: [0.08, 0.075, 0.01]}
  - {offset_deg: 0, d: 0.0, a: 0.0, alpha_deg: -90, limits_deg: [-120, 120], max_velocity_deg_s: 75, mass: 2.7, com: [0, 0.067, 0.034], inertia: [0.03, 0.01, 0.029]}
  - {offset_deg: 0, d: 0.4, a: 0.0, alpha_deg: -90, limits_deg: [-170, 170], max_velocity_deg_s: 130, mass: 1.7, com: [0, 0.021, -0.076], inertia: [0.02, 0.018, 0.005]}
  - {offset_deg: 0, d: 0.0, a: 0.0, alpha_deg: 90, limits_deg: [-120, 120], max_velocity_deg_s: 135, mass: 1.8, com: [0, 0.0006, 0.0004], inertia: [0.005, 0.0036, 0.0047]}
  - {offset_deg: 0, d: 0.126, a: 0.0, alpha_deg: 0, limits_deg: [-175, 175], max_velocity_deg_s: 135, mass: 0.3, com: [0, 0, 0.02], inertia: [0.001, 0.001, 0.001]}
