<?xml version="1.0"?>
<!--
  SpinGrasp reference Servicer: a 1.2 m, 200 kg bus with two 15 kg solar wings, carrying a 7-DOF S-R-S
  arm (joint axes z y z y z y z, like the DLR/KUKA lightweight arm, scaled to 1.8 m reach from the
  shoulder) and a parallel gripper.
  Values and reasons: README.md beside this file.

  Conventions
  - SI units; URDF angles in radians (the scenario YAML uses degrees).
  - Body frame = joint frame (URDF). The arm is mounted on the bus's +x face (towards the Target); the first
    joint's origin turns the arm frame by +90 deg about y, so arm_joint_1 and the stretched arm point along +x
    of the bus.
  - Collision geometry: every <collision> has a `name` (the collision body name used by the scenario's pair
    list). <box> is a box (full side lengths). EVERY <cylinder> IS A CAPSULE: `length` is the cylinder part
    without the hemispherical caps, `radius` is the radius of cylinder and caps, axis = local z.
  - Inertias: uniform solid cylinders (links), a uniform box (gripper) and a thin-walled box (bus) about
    the centre of mass.
  - Tool frame `tool`: z = approach axis (out of the gripper), x = closing axis.
-->
<robot name="spingrasp_servicer">

  <link name="servicer_bus">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200.0"/>
      <!-- A 1.2 m box whose 200 kg sit in its walls, panels and wall-mounted equipment (thin-walled box:
           5/18 m a^2 = 80 kg m^2), not a solid block (48): the base's reaction to the arm scales with it. -->
      <inertia ixx="80.0" ixy="0" ixz="0" iyy="80.0" iyz="0" izz="80.0"/>
    </inertial>
    <collision name="servicer_bus">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.2 1.2 1.2"/></geometry>
    </collision>
  </link>

  <!-- Solar wings along +-z of the bus (in the orbital plane, edge-on to the Target at +x), rigid on
       their yokes for the manoeuvre: each a 1.0 m x 3.0 m panel of 15 kg (5 kg/m^2 with hinges and
       yoke), from 0.65 m to 3.65 m off the bus centre. They raise the Servicer's inertia about x and y,
       the axes the arm's swing turns the bus about, to about 240 kg m^2 (README.md: the base-turn
       study). Fixed joints: the loader merges them into the bus body. -->
  <joint name="servicer_wing_pos_mount" type="fixed">
    <parent link="servicer_bus"/>
    <child link="servicer_wing_pos"/>
    <origin xyz="0 0 2.15" rpy="0 0 0"/>
  </joint>
  <link name="servicer_wing_pos">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="15.0"/>
      <!-- thin uniform plate 1.0 (x) x 0.03 (y) x 3.0 (z) m: m/12 (b^2 + c^2) -->
      <inertia ixx="11.2511" ixy="0" ixz="0" iyy="12.5" iyz="0" izz="1.2511"/>
    </inertial>
    <collision name="servicer_wing_pos">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.03 3.0"/></geometry>
    </collision>
  </link>
  <joint name="servicer_wing_neg_mount" type="fixed">
    <parent link="servicer_bus"/>
    <child link="servicer_wing_neg"/>
    <origin xyz="0 0 -2.15" rpy="0 0 0"/>
  </joint>
  <link name="servicer_wing_neg">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="15.0"/>
      <inertia ixx="11.2511" ixy="0" ixz="0" iyy="12.5" iyz="0" izz="1.2511"/>
    </inertial>
    <collision name="servicer_wing_neg">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.03 3.0"/></geometry>
    </collision>
  </link>

  <!-- Shoulder roll: on the centre of the +x face, axis along +x of the bus. -->
  <joint name="arm_joint_1" type="revolute">
    <parent link="servicer_bus"/>
    <child link="arm_link_1"/>
    <origin xyz="0.6 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm_link_1">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.0546" ixy="0" ixz="0" iyy="0.0546" iyz="0" izz="0.0192"/>
    </inertial>
    <collision name="arm_link_1">
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
    </collision>
  </link>

  <!-- Shoulder pitch: the shoulder centre, 0.3 m in front of the bus face. -->
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_link_1"/>
    <child link="arm_link_2"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm_link_2">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="6.5"/>
      <inertia ixx="0.09463" ixy="0" ixz="0" iyy="0.09463" iyz="0" izz="0.01593"/>
    </inertial>
    <collision name="arm_link_2">
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.4"/></geometry>
    </collision>
  </link>

  <!-- Upper-arm roll, half way along the 0.8 m upper arm. -->
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_link_2"/>
    <child link="arm_link_3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="120" velocity="1.0"/>
  </joint>
  <link name="arm_link_3">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="6.5"/>
      <inertia ixx="0.09463" ixy="0" ixz="0" iyy="0.09463" iyz="0" izz="0.01593"/>
    </inertial>
    <collision name="arm_link_3">
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.4"/></geometry>
    </collision>
  </link>

  <!-- Elbow, 0.8 m from the shoulder centre. -->
  <joint name="arm_joint_4" type="revolute">
    <parent link="arm_link_3"/>
    <child link="arm_link_4"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="120" velocity="1.0"/>
  </joint>
  <link name="arm_link_4">
    <inertial>
      <origin xyz="0 0 0.1875" rpy="0 0 0"/>
      <mass value="5.5"/>
      <inertia ixx="0.0694" ixy="0" ixz="0" iyy="0.0694" iyz="0" izz="0.0099"/>
    </inertial>
    <collision name="arm_link_4">
      <origin xyz="0 0 0.1875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.375"/></geometry>
    </collision>
  </link>

  <!-- Forearm roll, half way along the 0.75 m forearm. -->
  <joint name="arm_joint_5" type="revolute">
    <parent link="arm_link_4"/>
    <child link="arm_link_5"/>
    <origin xyz="0 0 0.375" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="60" velocity="1.0"/>
  </joint>
  <link name="arm_link_5">
    <inertial>
      <origin xyz="0 0 0.1875" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.06309" ixy="0" ixz="0" iyy="0.06309" iyz="0" izz="0.009"/>
    </inertial>
    <collision name="arm_link_5">
      <origin xyz="0 0 0.1875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.375"/></geometry>
    </collision>
  </link>

  <!-- Wrist pitch: the wrist centre, 0.75 m from the elbow. -->
  <joint name="arm_joint_6" type="revolute">
    <parent link="arm_link_5"/>
    <child link="arm_link_6"/>
    <origin xyz="0 0 0.375" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="60" velocity="1.0"/>
  </joint>
  <link name="arm_link_6">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.00477" ixy="0" ixz="0" iyy="0.00477" iyz="0" izz="0.00634"/>
    </inertial>
    <collision name="arm_link_6">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
    </collision>
  </link>

  <!-- Flange roll. -->
  <joint name="arm_joint_7" type="revolute">
    <parent link="arm_link_6"/>
    <child link="arm_link_7"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="40" velocity="1.0"/>
  </joint>
  <link name="arm_link_7">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.00125" iyz="0" izz="0.001875"/>
    </inertial>
    <collision name="arm_link_7">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
    </collision>
  </link>

  <!-- Gripper: fixed to the flange (merged into arm_link_7 by the loader). x = closing axis. -->
  <joint name="gripper_mount" type="fixed">
    <parent link="arm_link_7"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.0122" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.0178"/>
    </inertial>
    <collision name="gripper">
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.16 0.10 0.12"/></geometry>
    </collision>
  </link>

  <!-- Tool frame at the gripper's tip, between the jaws: 0.25 m from the wrist centre, 1.8 m from the
       shoulder centre with the arm stretched. -->
  <joint name="tool_mount" type="fixed">
    <parent link="gripper"/>
    <child link="tool"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>

</robot>
