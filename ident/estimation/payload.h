#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ident/estimation/base_parameters.h"
#include "ident/estimation/joint_weighted_fit.h"
#include "ident/logs/log_preparation.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

using Vector10d = Eigen::Matrix<double, 10, 1>;
using Matrix10d = Eigen::Matrix<double, 10, 10>;

/// The 10 x 10 map from a body's parameters in the payload frame (the
/// flange: the model's tool frame on the last link, or the --payload-link's
/// frame) to the same body's parameters in the frame of the link carrying
/// it (model.payload_carrier()): a payload adds T theta to that link's
/// column of pi, so its regressor is Y_carrier T.
Matrix10d PayloadToCarrier(const RobotModel& model);

struct PayloadOptions {
  PreparationOptions preparation;
  bool weighted = true;  // WLS with per-joint noise (else OLS)
  /// Relative singular value of the column-scaled payload regressor below
  /// which a direction counts as not determined.
  double rank_tolerance = 1e-8;
  /// Also fit a physically consistent payload (log-Cholesky, Ceres).
  bool physically_consistent = false;
};

/// A physically consistent payload (positive mass, valid inertia).
struct ConsistentPayload {
  bool converged = false;
  std::string message;
  Vector10d parameters = Vector10d::Zero();  // flange frame
  double relative_error = 0.0;
};

struct PayloadResult {
  /// [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] in the flange frame, the
  /// inertia about the flange origin. Undetermined entries hold the
  /// minimum-norm value and must not be read as estimates.
  Vector10d parameters = Vector10d::Zero();
  Matrix10d covariance = Matrix10d::Zero();
  std::array<bool, 10> determined{};
  int rank = 0;
  double condition_number = 0.0;
  Eigen::Index samples = 0;
  double noise_variance_factor = 1.0;
  Eigen::VectorXd joint_sigma, residual_rms;  // per joint [N m]
  double relative_error = 0.0;  // of the torques the payload explains
  /// Two-log mode: the unloaded samples matched to the loaded ones, and
  /// the RMS difference of their positions [rad or m].
  bool two_logs = false;
  Eigen::Index unloaded_samples = 0;
  double position_mismatch_rms = 0.0;
  std::optional<ConsistentPayload> consistent;
};

/// The payload fixed to the flange, from a log of the loaded robot whose
/// own parameters are the model's: least squares on
/// \f$ \tau - Y\pi_{model} = Y_n T\,\theta \f$. With `unloaded` (a log of
/// the same trajectory without the payload, matched sample by sample on the
/// time since each log's start) the unloaded residual is subtracted, so
/// that errors of the robot model cancel to first order.
/// @throws InputError when the model has no parameters (one-log mode), the
/// logs lack torques, do not follow the same trajectory, or determine none
/// of the payload's parameters.
PayloadResult IdentifyPayload(const RobotModel& model,
                              const JointLog& loaded,
                              const JointLog* unloaded,
                              const PayloadOptions& options);

/// Mass, centre of mass and inertia about it from the 10 parameters, with
/// their standard deviations by first-order propagation of the covariance;
/// a quantity whose inputs are not all determined is marked so.
struct PayloadProperties {
  double mass = 0.0, mass_std = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_std = Eigen::Vector3d::Zero();
  /// About the centre of mass, flange axes: [Ixx, Ixy, Iyy, Ixz, Iyz, Izz].
  Eigen::Matrix<double, 6, 1> inertia = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> inertia_std = Eigen::Matrix<double, 6, 1>::Zero();
  bool mass_determined = false;
  std::array<bool, 3> com_determined{};
  std::array<bool, 6> inertia_determined{};
};
PayloadProperties DescribePayload(const Vector10d& parameters,
                                  const Matrix10d& covariance,
                                  const std::array<bool, 10>& determined);

struct DriveGainOptions {
  PreparationOptions preparation;
  bool weighted = true;
  double rank_tolerance = 1e-8;
  BaseParametersOptions base;
  /// The payload's mass [kg] (> 0), and optionally its centre of mass in
  /// the flange frame [m]: what fixes the scale of the gains.
  double known_mass = 0.0;
  std::optional<Eigen::Vector3d> known_com;
};

struct DriveGainResult {
  /// tau_j = gain_j * (the log's torque column j as read): the correction of
  /// the nominal torque constant (1 when the log holds torques).
  Eigen::VectorXd gains, gains_std;
  /// The robot's base parameters in N m units, with their std.
  BaseParameters base;
  Eigen::VectorXd beta, beta_std;
  /// The payload's parameters that were not known (flange frame), by name.
  std::vector<std::string> payload_names;
  Eigen::VectorXd payload, payload_std;
  double condition_number = 0.0;
  Eigen::Index loaded_samples = 0, unloaded_samples = 0;
  Eigen::VectorXd residual_rms;  // per joint [N m], of g u - W_b beta - ...
  double relative_error = 0.0;   // |residual| / |g u| over both logs
};

/// Joint drive gains with the robot's base parameters and the payload's
/// unknown parameters (global identification with a known payload mass,
/// Gautier and Briot): least squares on the stacked
///   unloaded: W_b beta - diag(u) g = 0,
///   loaded:   W_b beta + Y_p theta - diag(u) g = -Y_m m (- Y_h m c),
/// where u is the logged torque (or current through its nominal constant).
/// @throws InputError for a non-positive mass, logs without torques, or
/// logs that do not determine every unknown (named).
DriveGainResult IdentifyDriveGains(const RobotModel& model,
                                   const JointLog& loaded,
                                   const JointLog& unloaded,
                                   const DriveGainOptions& options);

}  // namespace ident
