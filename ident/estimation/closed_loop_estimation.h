#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "ident/estimation/base_parameters.h"
#include "ident/estimation/identification.h"
#include "ident/logs/log_preparation.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The controller a closed-loop log was recorded under, as `simulate
/// --closed-loop` models it: tau = ID(nominal; q_d, qd_d, qdd_d) +
/// Kp (q_d - q) + Kd (qd_d - qd), held over each reference row.
struct ClosedLoopController {
  JointLog reference;        // the rows tracked: t, q, qd, qdd
  DynamicParameters nominal;  // the computed-torque model
  Eigen::VectorXd kp, kd;    // empty: simulate's defaults
  /// RK4 steps per reference row; 0: as many as keep each step within
  /// 2 ms (one at 1 kHz), which is as accurate as the log and far cheaper
  /// than simulate's default of 4.
  int substeps = 0;
};

enum class ClosedLoopMethod {
  kTls,    // total least squares on the weighted [W_b tau]
  kIv,     // instrumental variables from the simulated closed loop
  kDidim,  // direct and inverse dynamic identification
};

struct ClosedLoopOptions {
  ClosedLoopMethod method = ClosedLoopMethod::kIv;
  PreparationOptions preparation;
  BaseParametersOptions base;
  /// Required by IV and DIDIM.
  std::optional<ClosedLoopController> controller;
  int max_iterations = 20;
  /// Converged when no base parameter moves by more than this many of its
  /// standard deviations in an iteration.
  double step_tolerance = 1e-2;
  double rank_tolerance = 1e-8;
};

struct ClosedLoopResult {
  BaseParameters base;
  Eigen::VectorXd beta, beta_std;
  int iterations = 0;
  bool converged = false;
  /// IV, DIDIM: the WLS estimate could not be simulated (M(q) not positive
  /// definite), so the iteration began at the controller's model.
  bool started_from_nominal = false;
  /// IV: iterations whose estimate could not be simulated, so that their
  /// instruments came from a point between it and the controller's model.
  int damped_instruments = 0;
  std::string message;
  std::string std_source;  // how beta_std was obtained
  Eigen::Index samples = 0;
  double condition_number = 0.0;  // of the weighted W_b (unit columns)
  double noise_variance_factor = 1.0;
  /// IV, DIDIM: the median over the base parameters of their Newey-West
  /// variance over the one for uncorrelated residuals.
  double residual_correlation_factor = 1.0;
  Eigen::VectorXd joint_sigma;   // per joint noise used for the weights
  Eigen::VectorXd residual_rms;  // tau - W_b beta, measured states
  double relative_error = 0.0;
  /// Up to 1000 evenly spaced samples for the plots.
  Eigen::VectorXd plot_t;
  Eigen::MatrixXd plot_measured, plot_predicted;
};

/// Base parameters from a log by an estimator meant for closed-loop data,
/// all weighted per joint as WLS is:
/// - TLS: the smallest right singular vector of [W_b tau], with the
///   first-order covariance of Van Huffel and Vandewalle;
/// - IV (Janot, Vandanjon, Gautier 2014): the instruments are W_b at the
///   states of the closed loop simulated with the previous estimate,
///   beta = (Z^T W_b)^-1 Z^T tau, iterated from WLS;
/// - DIDIM (Gautier, Janot, Vandanjon 2013): Gauss-Newton on the simulated
///   torque, whose Jacobian is W_b at the simulated states: the measured
///   tau regressed on them, iterated from WLS with a backtracking step.
/// IV and DIDIM report the sandwich covariance with the Newey-West
/// long-run covariance of their scores (residuals of closed-loop logs with
/// derived rates are correlated in time).
/// @throws InputError when the log lacks torques, a controller is needed
/// and missing, or the reference does not cover the log.
ClosedLoopResult IdentifyClosedLoop(const RobotModel& model,
                                    const JointLog& log,
                                    const ClosedLoopOptions& options);

/// The result in the form of Identify's, for the report.
IdentificationResult ToIdentificationResult(const ClosedLoopResult& result,
                                            ClosedLoopMethod method);

/// Full standard parameters whose base projection is beta (the minimum-norm
/// solution of K pi = beta): the same dynamics for every state.
DynamicParameters ParametersFromBase(const RobotModel& model,
                                     const BaseParameters& base,
                                     const Eigen::VectorXd& beta);

}  // namespace ident
