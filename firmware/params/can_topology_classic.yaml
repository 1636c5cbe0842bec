# SPDX-License-Identifier: MIT
# The same layout on classic CAN at 1 Mbit/s. Worst-case 55 + 10 n bits per frame makes one joint (command + reply)
# 270 us, so a limb bus needs 1620 us per 1000 us cycle (162 %): strider-fw refuses this file at 1 kHz (exit 2).
# At 1 kHz classic CAN fits two joints per bus (54 %); three per bus fit at 800 Hz (65 %). PROTOCOL.md §6.
command_timeout_ms: 20
imu: {bus: can4, id: 0x180, rate_range_rad_s: 34.9, accel_range_m_s2: 156.9}
profiles:   # driver register sets, ACTUATOR units (knee: total angle 2 q_jd, torque tau_jd / 2)
  # name          q [rad]         qd [rad/s]   kp [N m/rad]  kd [N m s/rad]  tau [N m]     timeout damping kd
  - {name: hip_ie,      q: [-1.2, 1.2], qd: [-12, 12], kp: [0, 1000], kd: [0, 25], tau: [-50, 50], damping_kd: 3}
  - {name: hip_aa,      q: [-1.2, 1.2], qd: [-8, 8],   kp: [0, 1000], kd: [0, 25], tau: [-60, 60], damping_kd: 5}
  - {name: hip_fe,      q: [-2.0, 1.0], qd: [-45, 45], kp: [0, 1000], kd: [0, 25], tau: [-65, 65], damping_kd: 5}
  - {name: knee,        q: [-0.6, 3.6], qd: [-32, 32], kp: [0, 500],  kd: [0, 10], tau: [-85, 85], damping_kd: 2}
  - {name: ankle_fe,    q: [-2.0, 1.5], qd: [-12, 12], kp: [0, 1000], kd: [0, 25], tau: [-50, 50], damping_kd: 4}
  - {name: ankle_ie,    q: [-0.9, 0.9], qd: [-15, 15], kp: [0, 500],  kd: [0, 10], tau: [-35, 35], damping_kd: 2}
  - {name: shoulder_fe, q: [-2.6, 1.0], qd: [-55, 55], kp: [0, 500],  kd: [0, 10], tau: [-20, 20], damping_kd: 2}
  - {name: shoulder_aa, q: [-2.5, 2.5], qd: [-55, 55], kp: [0, 500],  kd: [0, 10], tau: [-20, 20], damping_kd: 2}
  - {name: shoulder_ie, q: [-1.9, 1.9], qd: [-55, 55], kp: [0, 500],  kd: [0, 10], tau: [-20, 20], damping_kd: 1.5}
  - {name: elbow_fe,    q: [-2.4, 0.4], qd: [-70, 70], kp: [0, 250],  kd: [0, 5],  tau: [-12, 12], damping_kd: 1.2}
  - {name: wrist_ps,    q: [-1.9, 1.9], qd: [-80, 80], kp: [0, 100],  kd: [0, 2],  tau: [-14, 14], damping_kd: 0.5}
  - {name: wrist_pitch, q: [-1.9, 1.9], qd: [-85, 85], kp: [0, 100],  kd: [0, 2],  tau: [-10, 10], damping_kd: 0.3}
  - {name: neck_pitch,  q: [-0.9, 1.7], qd: [-85, 85], kp: [0, 100],  kd: [0, 2],  tau: [-10, 10], damping_kd: 0.5}
buses:      # command id = id, reply id = 0x100 + id (unique per bus); joints by URDF name
  - interface: can0   # left leg
    bitrate: 1000000
    fd: false
    joints:
      - {name: l_hip_ie,      id: 1, profile: hip_ie}
      - {name: l_hip_aa,      id: 2, profile: hip_aa}
      - {name: l_hip_fe,      id: 3, profile: hip_fe}
      - {name: l_knee_fe_jd,  id: 4, profile: knee, ratio: 2}   # one actuator measures 2 q_jd
      - {name: l_ankle_fe,    id: 5, profile: ankle_fe}
      - {name: l_ankle_ie,    id: 6, profile: ankle_ie}
  - interface: can1   # right leg
    bitrate: 1000000
    fd: false
    joints:
      - {name: r_hip_ie,      id: 1, profile: hip_ie}
      - {name: r_hip_aa,      id: 2, profile: hip_aa}
      - {name: r_hip_fe,      id: 3, profile: hip_fe}
      - {name: r_knee_fe_jd,  id: 4, profile: knee, ratio: 2}   # one actuator measures 2 q_jd
      - {name: r_ankle_fe,    id: 5, profile: ankle_fe}
      - {name: r_ankle_ie,    id: 6, profile: ankle_ie}
  - interface: can2   # left arm
    bitrate: 1000000
    fd: false
    joints:
      - {name: l_shoulder_fe, id: 1, profile: shoulder_fe}
      - {name: l_shoulder_aa, id: 2, profile: shoulder_aa}
      - {name: l_shoulder_ie, id: 3, profile: shoulder_ie}
      - {name: l_elbow_fe,    id: 4, profile: elbow_fe}
      - {name: l_wrist_ps,    id: 5, profile: wrist_ps}
      - {name: l_wrist_pitch, id: 6, profile: wrist_pitch}
  - interface: can3   # right arm
    bitrate: 1000000
    fd: false
    joints:
      - {name: r_shoulder_fe, id: 1, profile: shoulder_fe}
      - {name: r_shoulder_aa, id: 2, profile: shoulder_aa}
      - {name: r_shoulder_ie, id: 3, profile: shoulder_ie}
      - {name: r_elbow_fe,    id: 4, profile: elbow_fe}
      - {name: r_wrist_ps,    id: 5, profile: wrist_ps}
      - {name: r_wrist_pitch, id: 6, profile: wrist_pitch}
  - interface: can4   # neck + torso IMU
    bitrate: 1000000
    fd: false
    joints:
      - {name: neck_pitch,       id: 1, profile: neck_pitch}
