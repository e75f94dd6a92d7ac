#pragma once

#include <Eigen/Core>
#include <vector>

#include "ident/estimation/base_parameters.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// How well a trajectory excites a model, and how close it comes to the
/// limits.
struct TrajectoryQuality {
  /// Of the base regressor stacked over the samples, columns scaled to unit
  /// norm (so that the parameters' units do not matter).
  double condition_number = 0.0;
  /// log det of W_b^T W_b / rows with the same scaling (D-optimality).
  double log_det = 0.0;
  /// Smallest distance to each limit over the samples (negative: broken);
  /// the torque margin needs the model's nominal parameters (else +inf).
  double q_margin = 0.0, qd_margin = 0.0, qdd_margin = 0.0, tau_margin = 0.0;
  Eigen::Index samples = 0;
  /// Base parameters the trajectory cannot determine, by index (rank test
  /// of identify, on the same column-scaled regressor); the condition
  /// number is then infinite.
  std::vector<int> undetermined;
};

/// Evaluates the states of a trajectory (rows of q, qd, qdd); at most
/// `max_states` evenly spaced rows enter the regressor.
/// @throws InputError if the trajectory lacks qd or qdd.
TrajectoryQuality EvaluateTrajectory(const RobotModel& model,
                                     const BaseParameters& base,
                                     const JointLog& trajectory,
                                     int max_states = 2000);

}  // namespace ident
