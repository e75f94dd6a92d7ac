#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ident {

/// Elementary rotations about the x, y and z axes [rad].
Eigen::Matrix3d Rx(double angle);
Eigen::Matrix3d Ry(double angle);
Eigen::Matrix3d Rz(double angle);

/// Homogeneous transform [R p; 0 1] as a 4x4 matrix.
Eigen::Matrix4d Homogeneous(const Eigen::Matrix3d& R, const Eigen::Vector3d& p);

/// Inverse of a homogeneous transform: [R^T  -R^T p; 0 1].
Eigen::Matrix4d InverseHomogeneous(const Eigen::Matrix4d& T);

/// Skew-symmetric matrix S(v) with S(v) w = v x w.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

/// Rotation by `angle` about the unit axis `axis` (Rodrigues' formula).
Eigen::Matrix3d AxisAngleRotation(const Eigen::Vector3d& axis, double angle);

/// Result of extracting Euler angles from a rotation matrix.
struct EulerAngles {
  Eigen::Vector3d angles = Eigen::Vector3d::Zero();
  /// True at a representation singularity (ZYZ: sin(theta) = 0; RPY:
  /// cos(pitch) = 0). Only the sum or difference of the first and last angle
  /// is defined there; the first is set to 0.
  bool singular = false;
};

/// ZYZ Euler angles (phi, theta, psi): R = Rz(phi) Ry(theta) Rz(psi).
Eigen::Matrix3d RotationFromZyz(const Eigen::Vector3d& phi_theta_psi);
/// Inverse of RotationFromZyz with theta in [0, pi].
EulerAngles ZyzFromRotation(const Eigen::Matrix3d& R);

/// Roll-pitch-yaw angles (roll, pitch, yaw) about fixed x, y, z axes:
/// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& roll_pitch_yaw);
/// Inverse of RotationFromRpy with pitch in [-pi/2, pi/2].
EulerAngles RpyFromRotation(const Eigen::Matrix3d& R);

/// T(phi) with omega = T(phi) phi_dot for ZYZ angles.
/// \f$ T = [e_z,\; R_z(\varphi) e_y,\; R_z(\varphi)R_y(\vartheta) e_z] \f$.
Eigen::Matrix3d ZyzRateMatrix(const Eigen::Vector3d& phi_theta_psi);
/// T(phi) with omega = T(phi) phi_dot for roll-pitch-yaw angles.
Eigen::Matrix3d RpyRateMatrix(const Eigen::Vector3d& roll_pitch_yaw);

/// Orientation error as a rotation vector: the axis*angle that rotates
/// R_current into R_desired, expressed in the base frame.
Eigen::Vector3d OrientationError(const Eigen::Matrix3d& R_desired,
                                 const Eigen::Matrix3d& R_current);

}  // namespace ident
