#include "ident/dynamics/kinematics.h"

#include <Eigen/LU>
#include <cmath>

#include "ident/support/error.h"

namespace ident {
namespace {
// |det T(phi)| below this: the Euler rates are not defined.
constexpr double kRateMatrixSingularity = 1e-9;
}  // namespace

ForwardKinematicsResult ForwardKinematics(
    const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(
      q.size() == n, "q: expected ", n, " values, got ", q.size());
  IDENT_THROW_UNLESS(q.allFinite(), "q: expected finite values");
  ForwardKinematicsResult fk;
  fk.joint_transforms.resize(n);
  fk.link_poses.resize(n);
  fk.axes.resize(n);
  fk.axis_points.resize(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = model.joint(i);
    const int p = model.parent(i);
    const Eigen::Isometry3d T =
        p < 0 ? Eigen::Isometry3d::Identity() : fk.link_poses[p];
    // The axis does not move with its own joint: read it before the motion.
    const Eigen::Isometry3d joint_frame = T * j.placement;
    fk.axes[i] = joint_frame.linear() * j.axis;
    fk.axis_points[i] = joint_frame.translation();
    fk.joint_transforms[i] = model.JointTransform(i, q(i));
    fk.link_poses[i] = T * fk.joint_transforms[i];
  }
  fk.end_effector = fk.link_poses[n - 1] * model.tool();
  return fk;
}

Eigen::MatrixXd LinkJacobian(const ForwardKinematicsResult& fk,
                             const RobotModel& model,
                             int link,
                             const Eigen::Vector3d& point_in_base) {
  const int n = model.num_joints();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n);
  for (int i : model.support(link)) {
    const Eigen::Vector3d& z = fk.axes[i];
    if (model.joint(i).type == JointType::kRevolute) {
      J.block<3, 1>(0, i) = z.cross(point_in_base - fk.axis_points[i]);
      J.block<3, 1>(3, i) = z;
    } else {
      J.block<3, 1>(0, i) = z;
    }
  }
  return J;
}

Eigen::MatrixXd GeometricJacobian(const RobotModel& model,
                                  const Eigen::Ref<const Eigen::VectorXd>& q) {
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  return LinkJacobian(
      fk, model, model.num_joints() - 1, fk.end_effector.translation());
}

TaskJacobian TaskSpaceJacobian(const RobotModel& model,
                               const ForwardKinematicsResult& fk,
                               const Eigen::MatrixXd& J) {
  const int n = model.num_joints();
  bool planar = true;
  const Eigen::Vector3d u = fk.axes[0];
  for (int i = 0; i < n; ++i) {
    planar = planar && model.joint(i).type == JointType::kRevolute &&
             fk.axes[i].cross(u).norm() < 1e-9;
  }
  TaskJacobian out;
  if (planar) {
    // In-plane basis (e1, e2) with e1 x e2 = u; the base x, y when u = z.
    Eigen::Vector3d e1 =
        Eigen::Vector3d::UnitX() - u * u.x();  // x projected into the plane
    if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitY() - u * u.y();
    e1.normalize();
    const Eigen::Vector3d e2 = u.cross(e1);
    const int rows = std::min(n, 3);
    out.J.resize(rows, n);
    out.J.row(0) = e1.transpose() * J.topRows<3>();
    if (rows > 1) out.J.row(1) = e2.transpose() * J.topRows<3>();
    if (rows > 2) out.J.row(2) = u.transpose() * J.bottomRows<3>();
    out.space = rows == 2 ? "planar (x, y)" : "planar (x, y, phi)";
  } else if (n <= 3) {
    out.J = J.topRows<3>();
    out.space = "position";
  } else {
    out.J = J;
    out.space = "pose";
  }
  return out;
}

AnalyticJacobianResult AnalyticJacobian(
    const RobotModel& model,
    const Eigen::Ref<const Eigen::VectorXd>& q,
    EulerConvention convention) {
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  const Eigen::MatrixXd J = LinkJacobian(
      fk, model, model.num_joints() - 1, fk.end_effector.translation());
  AnalyticJacobianResult out;
  const Eigen::Matrix3d R = fk.end_effector.linear();
  out.phi = convention == EulerConvention::kZyz ? ZyzFromRotation(R)
                                                : RpyFromRotation(R);
  const Eigen::Matrix3d T = convention == EulerConvention::kZyz
                                ? ZyzRateMatrix(out.phi.angles)
                                : RpyRateMatrix(out.phi.angles);
  out.T_A.setIdentity();
  out.T_A.bottomRightCorner<3, 3>() = T;
  out.J_A = Eigen::MatrixXd::Zero(6, model.num_joints());
  out.valid = std::abs(T.determinant()) > kRateMatrixSingularity;
  if (out.valid) {
    out.J_A.topRows<3>() = J.topRows<3>();
    out.J_A.bottomRows<3>() = T.partialPivLu().solve(J.bottomRows<3>());
  }
  return out;
}

}  // namespace ident
