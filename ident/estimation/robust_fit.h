#pragma once

#include <Eigen/Core>
#include <string>

namespace ceres {
class CostFunction;
}

namespace ident {

/// Losses on the per-sample, per-joint torque residuals, in units of the
/// joint's noise scale s_j, with the usual 95 %-efficiency tuning constants:
/// Huber c = 1.345, Cauchy c = 2.385, Tukey's biweight c = 4.685.
enum class RobustLoss { kNone, kHuber, kCauchy, kTukey };

const char* RobustLossName(RobustLoss loss);
double RobustLossTuning(RobustLoss loss);

struct RobustFit {
  bool converged = false;
  std::string message;
  Eigen::VectorXd beta, beta_std;
  /// Noise scale per joint the residuals were divided by.
  Eigen::VectorXd scale;
  /// Rows (sample, joint) whose |residual| / s_j ended beyond c: where the
  /// loss no longer counts the residual in full.
  Eigen::Index down_weighted = 0, rows = 0;
  int iterations = 0;
};

/// Minimises sum_i rho(((W beta - tau)_i / s_j(i))^2) over beta by Ceres
/// (Levenberg-Marquardt, dense QR) from `beta0`, for rows sample-major (row i
/// is joint i mod n). `scale` per joint, or empty: 1.4826 MAD of the
/// residuals at beta0 (a robust estimate of the noise). The std of beta is
/// from Ceres' covariance at the solution, (J^T J)^-1 with the loss applied,
/// taken for the column-scaled parameters so that it does not depend on
/// their units.
RobustFit FitRobustly(const Eigen::MatrixXd& W,
                      const Eigen::VectorXd& tau,
                      int num_joints,
                      const Eigen::VectorXd& beta0,
                      RobustLoss loss,
                      const Eigen::VectorXd& scale = {});

/// The residual (w^T beta - tau) / s of one row, with its analytic Jacobian
/// w^T / s: what FitRobustly hands Ceres, exposed for the gradient checks.
ceres::CostFunction* NewTorqueRowResidual(const Eigen::VectorXd& w,
                                          double tau,
                                          double scale);

}  // namespace ident
