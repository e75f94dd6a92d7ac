#include "ident/model/dh.h"

#include "ident/model/rotations.h"

namespace ident {
namespace {

Eigen::Isometry3d Translation(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

Eigen::Isometry3d Rotation(const Eigen::Matrix3d& R) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  return X;
}

}  // namespace

Joint JointFromDh(DhConvention convention,
                  JointType type,
                  const DhRow& row,
                  const std::string& name) {
  Joint j;
  j.name = name;
  j.type = type;
  j.axis = Eigen::Vector3d::UnitZ();
  j.dh = row;
  const Eigen::Isometry3d Tz_d = Translation(row.d * Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d Rz_theta = Rotation(Rz(row.theta));
  const Eigen::Isometry3d distal =
      Translation(row.a * Eigen::Vector3d::UnitX()) * Rotation(Rx(row.alpha));
  const Eigen::Isometry3d proximal =
      Rotation(Rx(row.alpha)) * Translation(row.a * Eigen::Vector3d::UnitX());
  if (convention == DhConvention::kStandard) {
    // H = Rz(theta) Tz(d) Tx(a) Rx(alpha): the motion comes first, link frame
    // i sits after the distal Tx(a) Rx(alpha).
    if (type == JointType::kRevolute) {
      j.offset = row.theta;
      j.link_offset = Tz_d * distal;
    } else {
      j.offset = row.d;
      j.placement = Rz_theta;
      j.link_offset = distal;
    }
  } else {
    // H = Rx(alpha) Tx(a) Rz(theta) Tz(d): the link frame is the joint frame.
    // Rz and Tz commute, so the fixed factor moves before the motion.
    if (type == JointType::kRevolute) {
      j.offset = row.theta;
      j.placement = proximal * Tz_d;
    } else {
      j.offset = row.d;
      j.placement = proximal * Rz_theta;
    }
  }
  return j;
}

Eigen::Matrix4d DhTransform(DhConvention convention,
                            JointType type,
                            const DhRow& row,
                            double q) {
  const double theta = row.theta + (type == JointType::kRevolute ? q : 0.0);
  const double d = row.d + (type == JointType::kPrismatic ? q : 0.0);
  const Eigen::Matrix4d rot_z = Homogeneous(Rz(theta), Eigen::Vector3d::Zero());
  const Eigen::Matrix4d trans_z =
      Homogeneous(Eigen::Matrix3d::Identity(), d * Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d trans_x = Homogeneous(Eigen::Matrix3d::Identity(),
                                              row.a * Eigen::Vector3d::UnitX());
  const Eigen::Matrix4d rot_x =
      Homogeneous(Rx(row.alpha), Eigen::Vector3d::Zero());
  if (convention == DhConvention::kStandard) {
    return rot_z * trans_z * trans_x * rot_x;
  }
  return rot_x * trans_x * rot_z * trans_z;
}

}  // namespace ident
