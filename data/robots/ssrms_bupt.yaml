# SSRMS-type 7-DOF arm of the paper scenario (5 m booms), roll–yaw–pitch–pitch–pitch–yaw–roll.
# Source: ../shared/robots/ssrms.md. Kinematics: standard DH. Dynamics: Jia, Yuan, Chen et al.,
# Int. J. Aerospace Engineering 2019, art. 2679152, Table 2 (uniform rods of radius 0.05 m),
# each COM and inertia restated in that link's own DH frame i, inertia about the COM.
# Collision: capsules of radius 0.2 m on the two booms (L3, L4) and the end link (L7), between
# consecutive DH frame origins; the short joint-offset links carry none (joint housings on the
# joint axes: a capsule there would cut its neighbours in ordinary wrist configurations).
# Joint limits ±180° (the paper's Monte Carlo range). Speed/acceleration limits are this
# project's choice for trajectory timing (the real SSRMS joint speed is 4°/s).
name: ssrms_bupt
convention: standard
joints:
  - {offset_deg: 0, d: 0.5, a: 0.0, alpha_deg: 90, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 42.5, com: [0, -0.25, 0], inertia: [0.8854, 0.0531, 0.8854]}
  - {offset_deg: 0, d: 0.5, a: 0.0, alpha_deg: 90, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 42.5, com: [0, -0.25, 0], inertia: [0.8854, 0.0531, 0.8854]}
  - {offset_deg: 0, d: 0.0, a: 5.0, alpha_deg: 0, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 70.0, com: [-2.5, 0, 0], inertia: [0.0875, 145.8333, 145.8333], collision: {radius: 0.2}}
  - {offset_deg: 0, d: 0.0, a: 5.0, alpha_deg: 0, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 70.0, com: [-2.5, 0, 0], inertia: [0.0875, 145.8333, 145.8333], collision: {radius: 0.2}}
  - {offset_deg: 0, d: 0.5, a: 0.0, alpha_deg: 90, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 42.5, com: [0, -0.25, 0], inertia: [0.8854, 0.0531, 0.8854]}
  - {offset_deg: 0, d: 0.5, a: 0.0, alpha_deg: 90, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 42.5, com: [0, -0.25, 0], inertia: [0.8854, 0.0531, 0.8854]}
  - {offset_deg: 0, d: 0.6, a: 0.0, alpha_deg: 0, limits_deg: [-180, 180],
     max_velocity_deg_s: 4, max_acceleration_deg_s2: 2,
     mass: 42.5, com: [0, 0, -0.3], inertia: [1.2750, 1.2750, 0.0531], collision: {radius: 0.2}}
