# A variant of the rim-top-rolled scenario (../scenario.yaml) for the study in ../README.md ("Other
# ready poses"): the arm's ready pose rolled 120 deg about its first joint instead of 90. No table is
# shipped for it; its figures there came from a table built for it with the shipped table's recipe.
# Everything below is ../scenario.yaml but for the name, theta_in and the URDF's relative path.
# The reference scenario with the grasp point on the ring's +z_T rim point (the top of the ring, 0.35 m
# out of the solar panels' plane) instead of its +y_T rim point (in the panels' plane, beside the +y
# panel). Everything else is the reference's, line for line: tests/planner/problem/spin_mirror_test.cc
# checks that this file differs from the reference only in the lines marked "rim-top:". Why this point,
# and what it changes: README.md beside this file.
# SpinGrasp reference scenario (docs/requirements.md says what it stands for). Every value and its reason: README.md beside this file.
# Units: metres, kilograms, seconds, newtons; angles in DEGREES (keys ending in _deg), converted on load.
# Rotations are URDF roll-pitch-yaw: R = Rz(yaw) * Ry(pitch) * Rx(roll), fixed axes.
# Unknown keys are rejected at every level, so a typo stops the load instead of silently using a default.

name: rim-top-rolled-j1-120  # the variant's name
urdf: ../../reference/servicer.urdf  # rim-top: the reference's own URDF

# Initial arm configuration, one value per URDF revolute joint in chain order (arm_joint_1 .. arm_joint_7).
# Elbow up, the tool forward towards the work region at (1.34, 0, 1.27) m; no joint at a singular value
# (joints 2, 4, 6 far from 0). Revised from [0, -75, 0, -60, 0, 60, 0] (folded above the bus): the
# approach from there turned the base by 50-60 deg (README.md).
theta_in_deg: [120, -30, 0, -90, 0, 60, 0]  # rim-top-rolled: joint 1 at 120 deg, the elbow out of the orbital plane

target:
  mass: 535.0                 # [kg] bus 480 + two panels 20 each + ring 15
  # Rotational inertia about the centre of mass, Target axes [kg m^2]. z (the panel normal) is the unique
  # major axis, 17.6% above x: the flat-spin axis.
  inertia: {ixx: 115.6, iyy: 73.4, izz: 135.9, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  # The ONE placement value: the Target's centre of mass sits at (com_distance, 0, 0) in the orbital frame O
  # (+x = V-bar, towards the Target). First guess from geometry; tune here.
  com_distance: 2.6           # [m]
  # Grasp frame G in the Target frame T (origin = centre of mass): on the free rim of the ring, at its +y
  # extreme. x_G = ring tangent (-z_T), z_G = approach direction into the ring (+x_T, towards the bus).
  grasp_frame: {xyz: [-0.62, 0.0, 0.35], rpy_deg: [90, 0, 90]}  # rim-top: the +z rim point; x_G = +y_T (the tangent), z_G = +x_T
  # Collision bodies, rigidly attached to T. box: full side lengths; capsule: radius, cylinder length
  # without the caps, axis = local z.
  collision:
    - {name: target_bus, box: [1.0, 1.0, 0.8], xyz: [0, 0, 0]}
    - {name: target_panel_pos, box: [0.8, 1.1, 0.04], xyz: [0, 1.05, 0]}
    - {name: target_panel_neg, box: [0.8, 1.1, 0.04], xyz: [0, -1.05, 0]}
    - {name: target_ring, box: [0.12, 0.7, 0.7], xyz: [-0.56, 0, 0]}

phases:                       # [s]
  t0: 0.0
  approach: 10.0
  tracking: 2.5
  tracking_extension: 2.0
  stabilisation: 10.0
  tracking_ramp: 1.0          # the tracking law blends in from rest: no rate step at the boundary

gripper:
  tool_frame: tool            # URDF link (kept as a frame): z = approach axis, x = closing axis
  d_pre: 0.10                 # [m] pre-grasp distance along the approach axis
  approach_cone_deg: 75.0     # allowed angle between the tool's and the grasp frame's approach axes
  max_force: 200.0            # [N] on the held Target during stabilisation
  max_torque: 50.0            # [N m]

tolerances:
  approach_range_fraction: 0.75
  stabilisation_range_fraction: 1.0
  joint_speed_limit: 1.0      # [rad/s], on top of the URDF velocity limits
  integrator_tolerance: 1.0e-9
  pose_position: 1.0e-3       # [m]
  pose_orientation_deg: 0.5
  margin_k: 0.5
  via_points: 20
  joint_acceleration_limit: 2.0   # [rad/s^2] validator, between consecutive 100 Hz samples

costs:
  # [W^2 s] on the mean sin^2(turn / 2) of the base over the approach: keeps the base's reaction down
  # (Gamma_energy alone is blind to it) and helped convergence in the study (README.md).
  base_rotation_weight: 5000.0

# Phase 0, the Servicer manoeuvre to a mating point (used only by tables and plans that free it).
servicer_maneuver:
  observation_point: [0.0, 0.0]     # [m] x, z in O: where the Servicer waits
  duration: 200.0                   # [s] rest to rest, ending at t0
  max_speed: 0.02                   # [m/s]
  profile: quintic
  mating_point_lower: [-0.6, -0.6]  # [m] x, z box of the mating point
  mating_point_upper: [0.6, 0.6]
  via_points: 200                   # NLP samples of the manoeuvre
  check_rate_hz: 20.0               # validator
  cost_weight: 100.0                # [W^2 s / m^2] on |MP - OP|^2

# Checked pairs, by collision body name (URDF <collision name> or target.collision name):
# [a, b], [a, b, margin_m], or {pair: [a, b], margin: m, grasp_contact: true}.
collision_pairs:
  - {pair: [gripper, target_ring], grasp_contact: true}   # checked during approach, not at the grasp
  - [gripper, target_bus]
  - [gripper, target_panel_pos]
  - [gripper, target_panel_neg]
  - [arm_link_6, target_ring]
  - [arm_link_6, target_bus]
  - [arm_link_5, target_bus]
  - [arm_link_5, target_panel_pos]
  - [arm_link_5, target_panel_neg]
  - [arm_link_4, target_panel_pos]
  - [arm_link_4, target_panel_neg]
  - [arm_link_3, target_panel_pos]
  - [arm_link_3, target_panel_neg]
  - [arm_link_2, target_panel_pos]
  - [arm_link_2, target_panel_neg]
  - [gripper, servicer_bus]
  - [arm_link_5, servicer_bus]
  - [target_panel_pos, servicer_bus]
  - [target_panel_neg, servicer_bus]
  - [arm_link_3, servicer_bus]
  - [arm_link_4, servicer_bus]
  - [arm_link_6, servicer_bus]
  - [arm_link_7, servicer_bus]
  - [arm_link_3, servicer_wing_pos]
  - [arm_link_3, servicer_wing_neg]
  - [arm_link_4, servicer_wing_pos]
  - [arm_link_4, servicer_wing_neg]
  - [arm_link_5, servicer_wing_pos]
  - [arm_link_5, servicer_wing_neg]
  - [arm_link_6, servicer_wing_pos]
  - [arm_link_6, servicer_wing_neg]
  - [arm_link_7, servicer_wing_pos]
  - [arm_link_7, servicer_wing_neg]
  - [gripper, servicer_wing_pos]
  - [gripper, servicer_wing_neg]
  - [target_panel_pos, servicer_wing_pos]
  - [target_panel_pos, servicer_wing_neg]
  - [target_panel_neg, servicer_wing_pos]
  - [target_panel_neg, servicer_wing_neg]
