<?xml version="1.0" encoding="utf-8"?>
<!-- SPDX-License-Identifier: MIT
     Strider's DRACO3 model: 27 revolute joints (25 actuated), 39.153 kg, collision primitives only (no meshes).
     Figures (masses, CoM offsets, inertias, joint frames, axes, limits, collision primitives, frames) are taken from
     the public DRACO3 model of shbang91/rpc (robot_model/draco/draco_latest_collisions.urdf, commit c1c6bd6,
     MIT licence, (c) 2023 Seung Hyeon Bang) and the knee limits from shbang91/draco3_nodelet axon parameter files.
     Changes against that model: no visuals; frame-only links carry 1e-12 kg m^2 inertia instead of 0; the knee
     torque limit follows the hardware actuator (see knee_fe_jd); knee_fe_jp is passive (effort 0).
     Joint order here follows the project's joint table (control/core/robot_dims.hpp); loaders match by name. -->
<robot name="draco3">
  <!-- Floating base: the torso. -->
  <link name="torso_link">
    <inertial>
      <origin xyz="-0.031658 -3.865e-05 0.12519" rpy="0 0 0"/>
      <mass value="7.856"/>
      <inertia ixx="0.17851735" ixy="-1.8968e-05" ixz="0.028376527" iyy="0.181767801" iyz="-5.0398e-05" izz="0.03714731"/>
    </inertial>
    <collision>
      <origin xyz="-0.005 0 0.08375" rpy="0 0 0"/>
      <geometry><box size="0.122 0.191 0.3575"/></geometry>
    </collision>
  </link>
  <joint name="torso_com" type="fixed">
    <parent link="torso_link"/>
    <child link="torso_com_link"/>
    <origin xyz="-0.031658 -3.865e-05 0.12519" rpy="0 0 0"/>
  </joint>
  <link name="torso_com_link">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <joint name="torso_imu_frame" type="fixed">
    <parent link="torso_link"/>
    <child link="torso_imu"/>
    <origin xyz="0 0 -0.09" rpy="3.14159 0 3.14159"/>
  </joint>
  <link name="torso_imu">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>

  <!-- ================= Left leg ================= -->
  <joint name="l_hip_ie" type="revolute">
    <parent link="torso_link"/>
    <child link="l_hip_ie_link"/>
    <origin xyz="0 0.06 -0.0893782" rpy="0.523599 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.872665" upper="0.872665" velocity="8.1" effort="44"/>
  </joint>
  <link name="l_hip_ie_link">
    <inertial>
      <origin xyz="-0.00363703 0.00531284 -0.0260463" rpy="0 0 0"/>
      <mass value="0.162"/>
      <inertia ixx="0.00013677063" ixy="-1.207781e-05" ixz="1.869536e-05" iyy="0.0002293943" iyz="2.613639e-05" izz="0.00019636211"/>
    </inertial>
  </link>
  <joint name="l_hip_aa" type="revolute">
    <parent link="l_hip_ie_link"/>
    <child link="l_hip_aa_link"/>
    <origin xyz="0 0 -0.07" rpy="-0.523599 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.261799" upper="0.785398" velocity="5.1" effort="56"/>
  </joint>
  <link name="l_hip_aa_link">
    <inertial>
      <origin xyz="-0.000880455 0.00182239 -0.00110234" rpy="0 0 0"/>
      <mass value="0.912"/>
      <inertia ixx="0.00087008327" ixy="3.628214e-05" ixz="1.289916e-05" iyy="0.00086569602" iyz="2.699886e-05" izz="0.00102381075"/>
    </inertial>
  </link>
  <joint name="l_hip_fe" type="revolute">
    <parent link="l_hip_aa_link"/>
    <child link="l_hip_fe_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.52716" upper="0.523599" velocity="36.7" effort="59.6"/>
  </joint>
  <link name="l_hip_fe_link">
    <inertial>
      <origin xyz="0.00193727 -0.00408989 -0.1636" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.06102151" ixy="-4.7486e-05" ixz="0.000578602" iyy="0.067907577" iyz="0.003610535" izz="0.014521809"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 -0.087" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.025 0 -0.206" rpy="0 0.13 0"/>
      <geometry><cylinder radius="0.049" length="0.243"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.324" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_knee_fe_jp" type="revolute">
    <parent link="l_hip_fe_link"/>
    <child link="l_knee_fe_lp"/>
    <origin xyz="0 0 -0.324231" rpy="0 0 0"/>
    <!-- Passive half of the rolling knee: follows knee_fe_jd 1:1 (q_jp = q_jd); no actuator, effort 0. -->
    <axis xyz="0 1 0"/>
    <limit lower="-0.0872665" upper="1.52716" velocity="13.35" effort="0"/>
  </joint>
  <link name="l_knee_fe_lp">
    <inertial>
      <origin xyz="-7.68312e-09 0.0147631 -0.0260394" rpy="0 0 0"/>
      <mass value="0.211"/>
      <inertia ixx="0.00077897283" ixy="2.8e-10" ixz="2.8e-10" iyy="0.00044780329" iyz="3.84258e-06" izz="0.00048480585"/>
    </inertial>
  </link>
  <joint name="l_knee_adj" type="fixed">
    <parent link="l_knee_fe_lp"/>
    <child link="l_knee_adj_link"/>
    <origin xyz="0 0 -0.0557693" rpy="0 0 0"/>
  </joint>
  <link name="l_knee_adj_link">
    <inertial>
      <origin xyz="0.00907506 -0.006495 -0.017049" rpy="0 0 0"/>
      <mass value="0.156"/>
      <inertia ixx="0.0004612405" ixy="2.074097e-05" ixz="-2.260628e-05" iyy="0.0002523969" iyz="3.606734e-05" izz="0.00034240347"/>
    </inertial>
  </link>
  <joint name="l_knee_fe_jd" type="revolute">
    <parent link="l_knee_fe_lp"/>
    <child link="l_knee_fe_ld"/>
    <origin xyz="0.0 0.0 -0.1117386" rpy="0 0 0"/>
    <!-- Driven half of the rolling knee. Effort from the hardware knee actuator: 81.7 N m on the total
         knee angle (2 q_jd) with tau_knee = tau_jd / 2 gives |tau_jd| <= 163.4 N m (axon L/R_Knee_FE limits). -->
    <axis xyz="0 1 0"/>
    <limit lower="-0.0872665" upper="1.52716" velocity="13.35" effort="163.4"/>
  </joint>
  <link name="l_knee_fe_ld">
    <inertial>
      <origin xyz="0.00588785 0.0041898 -0.0805522" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.00998675806" ixy="-0.00026473832" ixz="4.035627e-05" iyy="0.0112913889" iyz="0.00072540626" izz="0.00405498067"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.046 0.006 -0.095" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.023 0.006 -0.162" rpy="0 0.2904 0"/>
      <geometry><cylinder radius="0.055" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_fe" type="revolute">
    <parent link="l_knee_fe_ld"/>
    <child link="l_ankle_fe_link"/>
    <origin xyz="0 0.00599 -0.248231" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.0472" velocity="8.1" effort="44"/>
  </joint>
  <link name="l_ankle_fe_link">
    <inertial>
      <origin xyz="-0.000143954 0.0286126 -0.000732972" rpy="0 0 0"/>
      <mass value="0.172"/>
      <inertia ixx="8.352192e-05" ixy="-9.751e-08" ixz="2.33379e-06" iyy="5.443219e-05" iyz="6.8506e-07" izz="9.529953e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_ie" type="revolute">
    <parent link="l_ankle_fe_link"/>
    <child link="l_ankle_ie_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" velocity="11.1" effort="30"/>
  </joint>
  <link name="l_ankle_ie_link">
    <inertial>
      <origin xyz="-0.00051 -0.012552 -0.054344" rpy="0 0 0"/>
      <mass value="0.5917"/>
      <inertia ixx="0.001153713" ixy="1.229e-06" ixz="6.473e-06" iyy="0.001721464" iyz="0.00013494" izz="0.000988325"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0832995" rpy="0 0 0"/>
      <geometry><box size="0.22 0.1 0.009"/></geometry>
    </collision>
  </link>
  <joint name="l_foot_contact_frame" type="fixed">
    <parent link="l_ankle_ie_link"/>
    <child link="l_foot_contact"/>
    <origin xyz="0 0 -0.0877995" rpy="0 0 0"/>
  </joint>
  <link name="l_foot_contact">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>

  <!-- ================= Right leg ================= -->
  <joint name="r_hip_ie" type="revolute">
    <parent link="torso_link"/>
    <child link="r_hip_ie_link"/>
    <origin xyz="0 -0.06 -0.0893782" rpy="-0.523599 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.872665" upper="0.872665" velocity="8.1" effort="44"/>
  </joint>
  <link name="r_hip_ie_link">
    <inertial>
      <origin xyz="-0.00363703 -0.00531284 -0.0260652" rpy="0 0 0"/>
      <mass value="0.162"/>
      <inertia ixx="0.00013677063" ixy="1.207781e-05" ixz="1.869536e-05" iyy="0.0002293943" iyz="-2.613639e-05" izz="0.00019636211"/>
    </inertial>
  </link>
  <joint name="r_hip_aa" type="revolute">
    <parent link="r_hip_ie_link"/>
    <child link="r_hip_aa_link"/>
    <origin xyz="0 0 -0.07" rpy="0.523599 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398" upper="0.261799" velocity="5.1" effort="56"/>
  </joint>
  <link name="r_hip_aa_link">
    <inertial>
      <origin xyz="-0.000880446 -0.00180849 -0.00110234" rpy="0 0 0"/>
      <mass value="0.912"/>
      <inertia ixx="0.00087008327" ixy="-3.628214e-05" ixz="1.289916e-05" iyy="0.00086569602" iyz="-2.699886e-05" izz="0.00102381075"/>
    </inertial>
  </link>
  <joint name="r_hip_fe" type="revolute">
    <parent link="r_hip_aa_link"/>
    <child link="r_hip_fe_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.52716" upper="0.523599" velocity="36.7" effort="59.6"/>
  </joint>
  <link name="r_hip_fe_link">
    <inertial>
      <origin xyz="0.00193727 0.00408989 -0.1636" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.06102151" ixy="4.7486e-05" ixz="0.000578602" iyy="0.067907577" iyz="-0.003610535" izz="0.014521809"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 -0.087" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.025 0 -0.206" rpy="0 0.13 0"/>
      <geometry><cylinder radius="0.049" length="0.243"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.324" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_knee_fe_jp" type="revolute">
    <parent link="r_hip_fe_link"/>
    <child link="r_knee_fe_lp"/>
    <origin xyz="0 0 -0.324231" rpy="0 0 0"/>
    <!-- Passive half of the rolling knee: follows knee_fe_jd 1:1 (q_jp = q_jd); no actuator, effort 0. -->
    <axis xyz="0 1 0"/>
    <limit lower="-0.0872665" upper="1.52716" velocity="13.35" effort="0"/>
  </joint>
  <link name="r_knee_fe_lp">
    <inertial>
      <origin xyz="4.68497e-09 -0.0147631 -0.0260394" rpy="0 0 0"/>
      <mass value="0.211"/>
      <inertia ixx="0.00077897283" ixy="2.8e-10" ixz="-2.8e-10" iyy="0.00044780329" iyz="-3.84258e-06" izz="0.00048480585"/>
    </inertial>
  </link>
  <joint name="r_knee_adj" type="fixed">
    <parent link="r_knee_fe_lp"/>
    <child link="r_knee_adj_link"/>
    <origin xyz="0 0 -0.0557693" rpy="0 0 0"/>
  </joint>
  <link name="r_knee_adj_link">
    <inertial>
      <origin xyz="0.00907522 0.00649535 -0.0170486" rpy="0 0 0"/>
      <mass value="0.156"/>
      <inertia ixx="0.0004612405" ixy="-2.074097e-05" ixz="-2.260628e-05" iyy="0.0002523969" iyz="-3.606734e-05" izz="0.00034240347"/>
    </inertial>
  </link>
  <joint name="r_knee_fe_jd" type="revolute">
    <parent link="r_knee_fe_lp"/>
    <child link="r_knee_fe_ld"/>
    <origin xyz="0 0 -0.1117386" rpy="0 0 0"/>
    <!-- Driven half of the rolling knee. Effort from the hardware knee actuator: 81.7 N m on the total
         knee angle (2 q_jd) with tau_knee = tau_jd / 2 gives |tau_jd| <= 163.4 N m (axon L/R_Knee_FE limits). -->
    <axis xyz="0 1 0"/>
    <limit lower="-0.0872665" upper="1.52716" velocity="13.35" effort="163.4"/>
  </joint>
  <link name="r_knee_fe_ld">
    <inertial>
      <origin xyz="0.00590237 -0.00420298 -0.0805676" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.00998675806" ixy="0.00026473832" ixz="4.035627e-05" iyy="0.0112913889" iyz="-0.00072540626" izz="0.00405498067"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.046 -0.006 -0.095" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.023 -0.006 -0.162" rpy="0 0.2904 0"/>
      <geometry><cylinder radius="0.055" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_fe" type="revolute">
    <parent link="r_knee_fe_ld"/>
    <child link="r_ankle_fe_link"/>
    <origin xyz="0 -0.006 -0.248231" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.0472" velocity="8.1" effort="44"/>
  </joint>
  <link name="r_ankle_fe_link">
    <inertial>
      <origin xyz="-0.00026965 -0.0286127 -0.000732675" rpy="0 0 0"/>
      <mass value="0.172"/>
      <inertia ixx="8.352192e-05" ixy="9.751e-08" ixz="2.33379e-06" iyy="5.443219e-05" iyz="-6.8506e-07" izz="9.529953e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_ie" type="revolute">
    <parent link="r_ankle_fe_link"/>
    <child link="r_ankle_ie_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" velocity="11.1" effort="30"/>
  </joint>
  <link name="r_ankle_ie_link">
    <inertial>
      <origin xyz="-0.00051 0.012552 -0.054344" rpy="0 0 0"/>
      <mass value="0.5917"/>
      <inertia ixx="0.001153713" ixy="-1.229e-06" ixz="6.473e-06" iyy="0.001721464" iyz="-0.00013494" izz="0.000988325"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0832995" rpy="0 0 0"/>
      <geometry><box size="0.22 0.1 0.009"/></geometry>
    </collision>
  </link>
  <joint name="r_foot_contact_frame" type="fixed">
    <parent link="r_ankle_ie_link"/>
    <child link="r_foot_contact"/>
    <origin xyz="0 0 -0.0877995" rpy="0 0 0"/>
  </joint>
  <link name="r_foot_contact">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>

  <!-- ================= Left arm ================= -->
  <joint name="l_shoulder_fe" type="revolute">
    <parent link="torso_link"/>
    <child link="l_shoulder_fe_link"/>
    <origin xyz="-0.05 0.156 0.2625" rpy="0.523599 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.26893" upper="0.698132" velocity="47" effort="18"/>
  </joint>
  <link name="l_shoulder_fe_link">
    <inertial>
      <origin xyz="-0.0825089 -0.0272215 0" rpy="0 0 0"/>
      <mass value="1.02127"/>
      <inertia ixx="0.003" ixy="0.000188" ixz="-0.0001077" iyy="0.002" iyz="-4.214e-07" izz="0.002"/>
    </inertial>
  </link>
  <joint name="l_shoulder_aa" type="revolute">
    <parent link="l_shoulder_fe_link"/>
    <child link="l_shoulder_aa_link"/>
    <origin xyz="0 0 0" rpy="-0.523599 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="2.0944" velocity="47" effort="18"/>
  </joint>
  <link name="l_shoulder_aa_link">
    <inertial>
      <origin xyz="0.0189446 0.000135529 0.00688183" rpy="0 0 0"/>
      <mass value="0.880498"/>
      <inertia ixx="0.00104194" ixy="5.17675e-06" ixz="-0.000110264" iyy="0.00190054" iyz="6.87354e-06" izz="0.00224159"/>
    </inertial>
  </link>
  <joint name="l_shoulder_ie" type="revolute">
    <parent link="l_shoulder_aa_link"/>
    <child link="l_shoulder_ie_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.55" upper="1.55" velocity="47" effort="18"/>
  </joint>
  <link name="l_shoulder_ie_link">
    <inertial>
      <origin xyz="-0.00404627 0.029987 -0.137257" rpy="0 0 0"/>
      <mass value="1.21235"/>
      <inertia ixx="0.00490878" ixy="4.35994e-05" ixz="-6.63613e-05" iyy="0.00459797" iyz="3.61794e-05" izz="0.00207282"/>
    </inertial>
    <collision>
      <origin xyz="0 0.03 -0.11" rpy="0 0 0"/>
      <geometry><sphere radius="0.064"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.008 -0.18" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow_fe" type="revolute">
    <parent link="l_shoulder_ie_link"/>
    <child link="l_elbow_fe_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.0872665" velocity="59.2" effort="10"/>
  </joint>
  <link name="l_elbow_fe_link">
    <inertial>
      <origin xyz="-0.0190443 0 -0.0633779" rpy="0 0 0"/>
      <mass value="0.990031"/>
      <inertia ixx="0.00220347" ixy="-2.91162e-08" ixz="-0.000310918" iyy="0.00297439" iyz="2.27665e-07" izz="0.0021045"/>
    </inertial>
    <collision>
      <origin xyz="-0.017 0 -0.083" rpy="0 0 0"/>
      <geometry><sphere radius="0.076"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_ps" type="revolute">
    <parent link="l_elbow_fe_link"/>
    <child link="l_wrist_ps_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.571" upper="1.571" velocity="71" effort="12"/>
  </joint>
  <link name="l_wrist_ps_link">
    <inertial>
      <origin xyz="0.000229308 0.0158433 -0.154" rpy="0 0 0"/>
      <mass value="0.64434"/>
      <inertia ixx="0.001" ixy="1.05504e-05" ixz="-5.41208e-06" iyy="0.001" iyz="4.65277e-05" izz="0.001"/>
    </inertial>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_wrist_ps_link"/>
    <child link="l_wrist_pitch_link"/>
    <origin xyz="0 0 -0.1578" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" velocity="76" effort="8.8"/>
  </joint>
  <link name="l_wrist_pitch_link">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <joint name="l_wrist_mount" type="fixed">
    <parent link="l_wrist_pitch_link"/>
    <child link="l_sake_gripper_link"/>
    <origin xyz="0 0 0" rpy="0 0 1.57079"/>
  </joint>
  <link name="l_sake_gripper_link">
    <inertial>
      <origin xyz="5.4498e-05 0.000382544 -0.061" rpy="0 0 0"/>
      <mass value="0.498"/>
      <inertia ixx="0.00091" ixy="2.81199e-09" ixz="2.07385e-07" iyy="0.0004228" iyz="-5.81044e-06" izz="0.00091"/>
    </inertial>
    <collision>
      <origin xyz="0 0.006 -0.0975" rpy="0 0 0"/>
      <geometry><box size="0.06 0.11 0.223"/></geometry>
    </collision>
  </link>
  <joint name="l_camera_frame" type="fixed">
    <parent link="l_sake_gripper_link"/>
    <child link="l_camera"/>
    <origin xyz="-0.05535 0 -0.073" rpy="0 3.14 0"/>
  </joint>
  <link name="l_camera">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <joint name="l_hand_contact_frame" type="fixed">
    <parent link="l_sake_gripper_link"/>
    <child link="l_hand_contact"/>
    <origin xyz="0 0 -0.150052" rpy="0 0 0"/>
  </joint>
  <link name="l_hand_contact">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>

  <!-- ================= Right arm ================= -->
  <joint name="r_shoulder_fe" type="revolute">
    <parent link="torso_link"/>
    <child link="r_shoulder_fe_link"/>
    <origin xyz="-0.05 -0.156 0.2625" rpy="-0.523599 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.26893" upper="0.698132" velocity="47" effort="18"/>
  </joint>
  <link name="r_shoulder_fe_link">
    <inertial>
      <origin xyz="-0.0825089 0.0272215 6.40505e-05" rpy="0 0 0"/>
      <mass value="1.02127"/>
      <inertia ixx="0.003" ixy="-0.000198378" ixz="3.31293e-05" iyy="0.002" iyz="-3.00004e-06" izz="0.002"/>
    </inertial>
  </link>
  <joint name="r_shoulder_aa" type="revolute">
    <parent link="r_shoulder_fe_link"/>
    <child link="r_shoulder_aa_link"/>
    <origin xyz="0 0 0" rpy="0.523599 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.0944" upper="0" velocity="47" effort="18"/>
  </joint>
  <link name="r_shoulder_aa_link">
    <inertial>
      <origin xyz="0.0189446 0.000135529 0.00688183" rpy="0 0 0"/>
      <mass value="0.880498"/>
      <inertia ixx="0.00104194" ixy="5.17675e-06" ixz="-0.000110264" iyy="0.00190054" iyz="6.87354e-06" izz="0.00224159"/>
    </inertial>
  </link>
  <joint name="r_shoulder_ie" type="revolute">
    <parent link="r_shoulder_aa_link"/>
    <child link="r_shoulder_ie_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" velocity="47" effort="18"/>
  </joint>
  <link name="r_shoulder_ie_link">
    <inertial>
      <origin xyz="-0.00404627 -0.029987 -0.137257" rpy="0 0 0"/>
      <mass value="1.21235"/>
      <inertia ixx="0.00490973" ixy="-4.37742e-05" ixz="-6.62765e-05" iyy="0.00459809" iyz="-3.39569e-05" izz="0.002074"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.03 -0.11" rpy="0 0 0"/>
      <geometry><sphere radius="0.064"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.008 -0.18" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow_fe" type="revolute">
    <parent link="r_shoulder_ie_link"/>
    <child link="r_elbow_fe_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.0872665" velocity="59.2" effort="10"/>
  </joint>
  <link name="r_elbow_fe_link">
    <inertial>
      <origin xyz="-0.0190415 1.75896e-05 -0.0633849" rpy="0 0 0"/>
      <mass value="0.990031"/>
      <inertia ixx="0.00220407" ixy="-2.9063e-08" ixz="-0.000310786" iyy="0.00297478" iyz="2.27528e-07" izz="0.00210481"/>
    </inertial>
    <collision>
      <origin xyz="-0.017 0 -0.083" rpy="0 0 0"/>
      <geometry><sphere radius="0.076"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_ps" type="revolute">
    <parent link="r_elbow_fe_link"/>
    <child link="r_wrist_ps_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.571" upper="1.571" velocity="71" effort="12"/>
  </joint>
  <link name="r_wrist_ps_link">
    <inertial>
      <origin xyz="0.000229308 0.0158433 -0.154481" rpy="0 0 0"/>
      <mass value="0.64434"/>
      <inertia ixx="0.001" ixy="5.23851e-06" ixz="-4.22277e-06" iyy="0.001" iyz="3.40912e-05" izz="0.001"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_ps_link"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 -0.1578" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" velocity="76" effort="8.8"/>
  </joint>
  <link name="r_wrist_pitch_link">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <joint name="r_wrist_mount" type="fixed">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_sake_gripper_link"/>
    <origin xyz="0 0 0" rpy="0 0 -1.57079"/>
  </joint>
  <link name="r_sake_gripper_link">
    <inertial>
      <origin xyz="5.4498e-05 0.000382544 -0.061" rpy="0 0 0"/>
      <mass value="0.498"/>
      <inertia ixx="0.00091" ixy="2.81199e-09" ixz="2.07385e-07" iyy="0.0004228" iyz="-5.81044e-06" izz="0.00091"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.006 -0.0975" rpy="0 0 0"/>
      <geometry><box size="0.06 0.11 0.223"/></geometry>
    </collision>
  </link>
  <joint name="r_camera_frame" type="fixed">
    <parent link="r_sake_gripper_link"/>
    <child link="r_camera"/>
    <origin xyz="-0.05535 0 -0.073" rpy="0 3.14 0"/>
  </joint>
  <link name="r_camera">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <joint name="r_hand_contact_frame" type="fixed">
    <parent link="r_sake_gripper_link"/>
    <child link="r_hand_contact"/>
    <origin xyz="0 0 -0.150052" rpy="0 0 0"/>
  </joint>
  <link name="r_hand_contact">
    <!-- frame only: negligible mass, positive-definite inertia so every loader accepts it -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>

  <!-- ================= Neck ================= -->
  <joint name="neck_pitch" type="revolute">
    <parent link="torso_link"/>
    <child link="neck_pitch_link"/>
    <origin xyz="-0.0025 0 0.352" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="1.309" velocity="76" effort="8.8"/>
  </joint>
  <link name="neck_pitch_link">
    <inertial>
      <origin xyz="0.0133603 -0.00105814 0.050" rpy="0 0 0"/>
      <mass value="1.39498"/>
      <inertia ixx="0.0026526" ixy="-2.37226e-05" ixz="-0.000179286" iyy="0.0021817" iyz="-0.0001085488" izz="0.00312442"/>
    </inertial>
  </link>
</robot>
