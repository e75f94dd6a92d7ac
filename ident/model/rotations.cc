#include "ident/model/rotations.h"

#include <cmath>

namespace ident {
namespace {
// Below this |sin(theta)| (ZYZ) or |cos(pitch)| (RPY) the first and last
// angles are no longer separable to better than ~1e-6 rad.
constexpr double kEulerSingularity = 1e-9;
}  // namespace

Eigen::Matrix3d Rx(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d R;
  // clang-format off
  R << 1, 0,  0,
       0, c, -s,
       0, s,  c;
  // clang-format on
  return R;
}

Eigen::Matrix3d Ry(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d R;
  // clang-format off
  R <<  c, 0, s,
        0, 1, 0,
       -s, 0, c;
  // clang-format on
  return R;
}

Eigen::Matrix3d Rz(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d R;
  // clang-format off
  R << c, -s, 0,
       s,  c, 0,
       0,  0, 1;
  // clang-format on
  return R;
}

Eigen::Matrix4d Homogeneous(const Eigen::Matrix3d& R,
                            const Eigen::Vector3d& p) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p;
  return T;
}

Eigen::Matrix4d InverseHomogeneous(const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d Rt = T.topLeftCorner<3, 3>().transpose();
  return Homogeneous(Rt, -Rt * T.topRightCorner<3, 1>());
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  // clang-format off
  S <<     0, -v.z(),  v.y(),
       v.z(),      0, -v.x(),
      -v.y(),  v.x(),      0;
  // clang-format on
  return S;
}

Eigen::Matrix3d AxisAngleRotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

Eigen::Matrix3d RotationFromZyz(const Eigen::Vector3d& a) {
  return Rz(a(0)) * Ry(a(1)) * Rz(a(2));
}

EulerAngles ZyzFromRotation(const Eigen::Matrix3d& R) {
  EulerAngles out;
  const double sin_theta = std::hypot(R(0, 2), R(1, 2));
  const double theta = std::atan2(sin_theta, R(2, 2));
  if (sin_theta < kEulerSingularity) {
    // theta = 0: R = Rz(phi + psi); theta = pi: R = Rz(phi) Ry(pi) Rz(psi)
    // depends on psi - phi only. Either way set phi = 0.
    out.singular = true;
    out.angles << 0.0, theta, std::atan2(R(1, 0), R(1, 1));
    return out;
  }
  out.angles << std::atan2(R(1, 2), R(0, 2)), theta,
      std::atan2(R(2, 1), -R(2, 0));
  return out;
}

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& a) {
  return Rz(a(2)) * Ry(a(1)) * Rx(a(0));
}

EulerAngles RpyFromRotation(const Eigen::Matrix3d& R) {
  EulerAngles out;
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  if (cos_pitch < kEulerSingularity) {
    // pitch = +-pi/2: only roll -+ yaw is defined; set yaw = 0.
    out.singular = true;
    const double roll = pitch > 0 ? std::atan2(R(0, 1), R(1, 1))
                                  : std::atan2(-R(0, 1), R(1, 1));
    out.angles << roll, pitch, 0.0;
    return out;
  }
  out.angles << std::atan2(R(2, 1), R(2, 2)), pitch,
      std::atan2(R(1, 0), R(0, 0));
  return out;
}

Eigen::Matrix3d ZyzRateMatrix(const Eigen::Vector3d& a) {
  const double cp = std::cos(a(0)), sp = std::sin(a(0));
  const double ct = std::cos(a(1)), st = std::sin(a(1));
  Eigen::Matrix3d T;
  // clang-format off
  T << 0, -sp, cp * st,
       0,  cp, sp * st,
       1,   0,      ct;
  // clang-format on
  return T;
}

Eigen::Matrix3d RpyRateMatrix(const Eigen::Vector3d& a) {
  const double cp = std::cos(a(1)), sp = std::sin(a(1));
  const double cy = std::cos(a(2)), sy = std::sin(a(2));
  Eigen::Matrix3d T;
  // clang-format off
  T << cy * cp, -sy, 0,
       sy * cp,  cy, 0,
           -sp,   0, 1;
  // clang-format on
  return T;
}

Eigen::Vector3d OrientationError(const Eigen::Matrix3d& R_desired,
                                 const Eigen::Matrix3d& R_current) {
  const Eigen::AngleAxisd error(R_desired * R_current.transpose());
  return error.angle() * error.axis();
}

}  // namespace ident
