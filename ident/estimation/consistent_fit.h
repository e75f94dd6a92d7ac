#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ident/estimation/base_parameters.h"
#include "ident/model/robot_model.h"

namespace ceres {
class CostFunction;
}

namespace ident {

/// The log-Cholesky parametrisation of one link (Rucker and Wensing 2022):
/// theta = (alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3) gives the upper
/// triangular U = e^alpha [e^d1 s12 s13 t1; 0 e^d2 s23 t2; 0 0 e^d3 t3;
/// 0 0 0 1] and the pseudo-inertia J = U U^T = [Sigma h; h^T m], which is
/// positive definite for every theta: a positive mass and an inertia that
/// satisfies the triangle inequalities. Returns the 10 standard parameters
/// (m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz) with I = tr(Sigma) 1 - Sigma.
template <typename T>
void LinkFromLogCholesky(const T* theta, T* link);

/// theta of a link whose pseudo-inertia is positive definite.
/// @pre IsPhysicallyValid with a strictly positive definite J.
Eigen::Matrix<double, 10, 1> LogCholeskyFromLink(
    const Eigen::Matrix<double, 10, 1>& link);

struct ConsistentFitOptions {
  /// Weight of sum (pi - pi_nominal)^2 beside the data term (0: none).
  double prior_weight = 0.0;
  /// Uncertainty by a seeded block bootstrap over the log: this many refits
  /// on blocks of `bootstrap_block` samples drawn with replacement (0: none).
  int bootstrap = 0;
  int bootstrap_block = 100;
  std::uint32_t bootstrap_seed = 1;
  int max_iterations = 3000;
};

struct ConsistentFit {
  bool converged = false;
  std::string message;
  DynamicParameters parameters;  // every link physically valid
  Eigen::VectorXd beta;          // K pi: its base projection
  int iterations = 0;
};

/// The full standard parameters pi, every link parametrised by its
/// log-Cholesky factor (drive parameters free), that minimise
/// |R K pi - z|^2 (+ prior_weight |pi - pi_nominal|^2), by Ceres
/// (Levenberg-Marquardt, then if needed dogleg with a vanishing proximal
/// term; automatic derivatives): R and z are a QR reduction of the
/// (weighted) data, so |R beta - z|^2 is |W_b beta - tau|^2 up to a
/// constant. Ceres starts from the minimiser of a convex barrier problem
/// (damped Newton on data - eps sum log det J_i, eps -> 0) begun at `start`
/// (when valid) or at unit-mass links.
ConsistentFit FitConsistently(const RobotModel& model,
                              const BaseParameters& base,
                              const Eigen::MatrixXd& R,
                              const Eigen::VectorXd& z,
                              const std::optional<DynamicParameters>& start,
                              const std::optional<DynamicParameters>& nominal,
                              const ConsistentFitOptions& options);

/// An equivalent of `parameters` (the same base parameters, so the same
/// torques at every state) in which every link i is `known.col(i)` plus a
/// physically valid body with a positive mass: what a model file that keeps
/// the inertials of the bodies merged into a link (`known`: a sensor, a
/// held finger) must write for the link's own body. `parameters` itself
/// when its links already are; else a consistent fit of its base
/// parameters with each link's own body parametrised from `known` up.
/// Empty when there is none: the fit misses a base parameter by more than
/// its `tolerance` (and 1e-9 of their norm), e.g. a small fraction of its
/// std, so that the equivalent cannot be told from the estimate.
std::optional<DynamicParameters> EquivalentAboveKnownParts(
    const RobotModel& model,
    const BaseParameters& base,
    const DynamicParameters& parameters,
    const Eigen::Matrix<double, 10, Eigen::Dynamic>& known,
    const Eigen::VectorXd& tolerance);

struct ConsistentBodyFit {
  bool converged = false;
  std::string message;
  Eigen::Matrix<double, 10, 1> link = Eigen::Matrix<double, 10, 1>::Zero();
};

/// One body's 10 parameters, physically consistent (log-Cholesky), that
/// minimise |R link - z|^2 (R: 10 columns, e.g. a payload's reduced
/// regressor): the barrier minimiser from `start` (made consistent if it is
/// not), then Levenberg-Marquardt. A prior of 1e-9 of the data's curvature
/// towards the start holds directions the data leave free.
ConsistentBodyFit FitConsistentBody(const Eigen::MatrixXd& R,
                                    const Eigen::VectorXd& z,
                                    const Eigen::Matrix<double, 10, 1>& start);

/// The data cost of FitConsistently (residuals R K pi(theta) - z) over the
/// blocks [theta_1, ..., theta_n, drive], exposed for the gradient checks.
ceres::CostFunction* NewConsistentDataCost(const RobotModel& model,
                                           const BaseParameters& base,
                                           const Eigen::MatrixXd& R,
                                           const Eigen::VectorXd& z);

/// sqrt(w) (pi(theta) - pi_ref) of one link (the prior and the proximal
/// term of FitConsistently), exposed for the gradient checks.
ceres::CostFunction* NewLinkPriorCost(
    const Eigen::Matrix<double, 10, 1>& reference, double weight);

}  // namespace ident
