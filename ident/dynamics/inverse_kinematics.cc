#include "ident/dynamics/inverse_kinematics.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "ident/dynamics/kinematics.h"
#include "ident/model/rotations.h"
#include "ident/support/error.h"
#include "ident/support/internal/dense_svd.h"

namespace ident {

TwoLinkIkResult TwoLinkInverseKinematics(double a1,
                                         double a2,
                                         double x,
                                         double y) {
  TwoLinkIkResult out;
  out.c2 = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
  if (!(std::abs(out.c2) <= 1.0)) return out;
  out.reachable = true;
  const double s2 = std::sqrt(1.0 - out.c2 * out.c2);
  for (const double sign : {1.0, -1.0}) {
    const double theta2 = std::atan2(sign * s2, out.c2);
    const double theta1 =
        std::atan2(y, x) - std::atan2(a2 * std::sin(theta2), a1 + a2 * out.c2);
    (sign > 0 ? out.elbow_down : out.elbow_up) << theta1, theta2;
  }
  return out;
}

namespace {

// Task error and Jacobian rows for the chosen task.
void TaskErrorAndJacobian(const RobotModel& model,
                          const Eigen::VectorXd& q,
                          const Eigen::Isometry3d& target,
                          IkTask task,
                          Eigen::VectorXd* e,
                          Eigen::MatrixXd* J_task) {
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  const Eigen::MatrixXd J = LinkJacobian(
      fk, model, model.num_joints() - 1, fk.end_effector.translation());
  const Eigen::Vector3d dp =
      target.translation() - fk.end_effector.translation();
  const Eigen::Vector3d dr =
      OrientationError(target.linear(), fk.end_effector.linear());
  switch (task) {
    case IkTask::kPose:
      e->resize(6);
      *e << dp, dr;
      *J_task = J;
      break;
    case IkTask::kPosition:
      *e = dp;
      *J_task = J.topRows<3>();
      break;
    case IkTask::kPlanarPose:
      e->resize(3);
      *e << dp.x(), dp.y(), dr.z();
      J_task->resize(3, model.num_joints());
      J_task->row(0) = J.row(0);
      J_task->row(1) = J.row(1);
      J_task->row(2) = J.row(5);
      break;
  }
}

}  // namespace

IkResult SolveInverseKinematics(const RobotModel& model,
                                const Eigen::Isometry3d& target,
                                const Eigen::Ref<const Eigen::VectorXd>& q0,
                                const IkOptions& options) {
  IDENT_THROW_UNLESS(q0.size() == model.num_joints(),
                     "q0: expected ",
                     model.num_joints(),
                     " values, got ",
                     q0.size());
  IkResult out;
  out.q = q0;
  Eigen::VectorXd e, e_trial;
  Eigen::MatrixXd J, J_trial;
  TaskErrorAndJacobian(model, out.q, target, options.task, &e, &J);
  out.error = e.norm();
  // Damped least squares with Levenberg-Marquardt control of the damping:
  // a step that does not reduce the error is refused and the damping raised,
  // so that the solver neither diverges near singularities nor crawls far
  // from them.
  double lambda = options.damping;
  for (out.iterations = 0; out.iterations < options.max_iterations;
       ++out.iterations) {
    if (out.error <= options.tolerance) break;
    Eigen::VectorXd dq;
    if (options.method == IkMethod::kDampedLeastSquares) {
      const Eigen::MatrixXd A =
          J * J.transpose() +
          lambda * lambda * Eigen::MatrixXd::Identity(J.rows(), J.rows());
      dq = J.transpose() * A.ldlt().solve(e);
    } else {
      // J^-1 (pseudo-inverse for a non-square task) times K e dt.
      dq = J.completeOrthogonalDecomposition().solve(options.gain * e);
    }
    if (!dq.allFinite()) break;
    const Eigen::VectorXd q_trial = out.q + dq;
    TaskErrorAndJacobian(
        model, q_trial, target, options.task, &e_trial, &J_trial);
    const double error_trial = e_trial.norm();
    if (options.method == IkMethod::kDampedLeastSquares &&
        !(error_trial < out.error)) {
      lambda = std::min(10.0 * lambda, 1e6);
      continue;
    }
    lambda = std::max(0.3 * lambda, 1e-9);
    out.q = q_trial;
    e.swap(e_trial);
    J.swap(J_trial);
    out.error = error_trial;
  }
  out.converged = out.error <= options.tolerance;
  const Eigen::VectorXd sv = SingularValues(J);
  // Rank below min(task rows, n) at the final configuration.
  out.singular =
      sv.size() == 0 || sv(sv.size() - 1) < options.singular_value_threshold;
  if (out.converged) {
    out.message = "converged";
  } else {
    out.message =
        internal::StrCat("not converged after ",
                         out.iterations,
                         " iterations: error ",
                         out.error,
                         out.singular ? " (singular configuration)" : "");
  }
  return out;
}

}  // namespace ident
