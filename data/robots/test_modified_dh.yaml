# A small arm in modified (Craig) DH with a base and tool frame, used by the tests to exercise
# the modified convention and non-identity base/tool transforms. Not a real arm.
name: test_modified_dh
convention: modified
base: {xyz: [0.1, -0.2, 0.3], rpy_deg: [10, -20, 30]}
tool: {xyz: [0.0, 0.05, 0.2], rpy_deg: [0, 90, 0]}
joints:
  - {offset_deg: 5, d: 0.4, a: 0.0, alpha_deg: 0, limits_deg: [-170, 170], mass: 3, com: [0, 0, 0.1], inertia: [0.02, 0.03, 0.01]}
  - {offset_deg: -90, d: 0.0, a: 0.1, alpha_deg: -90, limits_deg: [-120, 120], mass: 4, com: [0.2, 0, 0], inertia: [0.01, 0.05, 0.05, 0.001, 0, 0]}
  - {offset_deg: 0, d: 0.0, a: 0.6, alpha_deg: 0, limits_deg: [-150, 150], mass: 2.5, com: [0.25, 0.01, 0], inertia: [0.005, 0.04, 0.04]}
  - {offset_deg: 0, d: 0.5, a: 0.05, alpha_deg: 90, limits_deg: [-180, 180], mass: 1.5, com: [0, -0.1, 0], inertia: [0.01, 0.002, 0.01]}
  - {offset_deg: 0, d: 0.0, a: 0.0, alpha_deg: -90, limits_deg: [-120, 120], mass: 1.0, com: [0, 0, 0.02], inertia: [0.002, 0.002, 0.001]}
  - {offset_deg: 0, d: 0.1, a: 0.0, alpha_deg: 90, limits_deg: [-180, 180], mass: 0.5, com: [0, 0, 0.05], inertia: [0.001, 0.001, 0.0005]}
