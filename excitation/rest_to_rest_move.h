#pragma once

#include <Eigen/Core>

#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The quintic q(s) = from + (to - from)(10 s^3 - 15 s^4 + 6 s^5), s = t / T:
/// at rest at both ends (qd = qdd = 0), its speed peaks at 1.875 |d| / T
/// and its acceleration at 10/sqrt(3) |d| / T^2, d = to - from.
/// Rows at t = 0, 1/rate, ..., T (the last one only with include_end).
/// @pre duration is a whole number of samples at rate.
JointLog QuinticMove(const Eigen::VectorXd& from,
                     const Eigen::VectorXd& to,
                     double duration,
                     double rate,
                     bool include_end);

/// The shortest duration, a whole number of samples at `rate`, in which
/// the quintic from `from` to `to` keeps every joint within `fraction` of
/// its velocity and acceleration limits (0 when from == to).
double QuinticDuration(const RobotModel& model,
                       const Eigen::VectorXd& from,
                       const Eigen::VectorXd& to,
                       double rate,
                       double fraction);

}  // namespace ident
