// SPDX-License-Identifier: MIT
// Frame letters used in spatial names (Drake notation): X_AB is the pose of frame B in frame A, p_AB the position of
// B's origin in A, R_AB the rotation, v_A / w_A a linear / angular velocity expressed in A.
#pragma once

// W  world (inertial): z up, gravity -z, ground plane z = 0.
// B  floating base = torso_link frame (URDF root).
// C  centre of mass (translation only; axes parallel to W).
// F  a foot sole frame (l/r_foot_contact: centre of the sole, z along the leg, at the bottom of the foot box).
// S  a contact (footstep) frame: origin at the sole centre, z = surface normal, x = step heading.
// I  IMU frame (torso_imu).
// H  a hand frame (l/r_hand_contact).
// O  an obstacle frame (centre of the shape, axes parallel to W).
// J  a joint frame; P its parent body frame.
//
// Generalised coordinates follow Pinocchio's free-flyer convention:
//   q = [p_WB (3), quat_WB as (x, y, z, w), joint angles (kNumJoints)]
//   v = [v_B: velocity of B's origin expressed in B (3), w_B: angular velocity of B expressed in B (3), joint rates]
