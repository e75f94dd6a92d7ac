#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/estimation/base_parameters.h"
#include "ident/model/robot_model.h"

namespace ceres {
class CostFunction;
}

namespace ident {

/// Per-joint friction curves fitted jointly with the other base parameters:
/// - Stribeck: (fc + (fs - fc) exp(-(|v|/vs)^delta)) sign(v) + fv v, with
///   parameters (fc, fs, log vs, log delta, fv) so that vs, delta > 0;
/// - sigmoid: phi1 / (1 + e^(-phi2 (v + phi3))) - phi1 / (1 + e^(-phi2 phi3))
///   + fv v, parameters (phi1, phi2, phi3, fv).
/// v is the joint velocity (the model's motor u_k . qd without coupling).
enum class FrictionModel { kLinear, kStribeck, kSigmoid };

const char* FrictionModelName(FrictionModel model);
int FrictionParameterCount(FrictionModel model);
std::vector<std::string> FrictionParameterNames(FrictionModel model);

/// f(v) and, when `gradient` is not null, df/dparameters.
double FrictionTorque(FrictionModel model,
                      const double* parameters,
                      double v,
                      double* gradient);

struct FrictionFit {
  bool converged = false;
  std::string message;
  /// The base parameters other than the linear fv_j, fc_j (which the curves
  /// replace), their indices among the base parameters, values and std.
  std::vector<int> kept;
  Eigen::VectorXd beta, beta_std;
  /// Per joint (rows) the curve's parameters and their std (Ceres
  /// covariance at the solution; log vs and log delta as fitted).
  Eigen::MatrixXd friction, friction_std;
  Eigen::VectorXd residual_rms;
  double relative_error = 0.0;
  int iterations = 0;
};

/// Fits the curves and the remaining base parameters to tau = W_b beta +
/// f(qd) by Ceres (Levenberg-Marquardt, analytic derivatives), rows
/// sample-major, each joint's residuals divided by `sigma` (its noise),
/// from the linear estimate `beta_linear`.
/// @throws InputError if the model has no Coulomb friction, or a joint's fv
/// or fc is not a base parameter by itself (coupled drives).
FrictionFit FitNonlinearFriction(const RobotModel& model,
                                 const BaseParameters& base,
                                 const Eigen::MatrixXd& W,
                                 const Eigen::VectorXd& tau,
                                 const Eigen::MatrixXd& qd,
                                 const Eigen::VectorXd& beta_linear,
                                 const Eigen::VectorXd& sigma,
                                 FrictionModel friction);

/// One row's residual (w . beta + f(v; phi) - tau) / sigma over the blocks
/// [beta, phi], exposed for the gradient checks.
ceres::CostFunction* NewFrictionRowResidual(const Eigen::VectorXd& w,
                                            double v,
                                            double tau,
                                            double sigma,
                                            FrictionModel friction);

}  // namespace ident
