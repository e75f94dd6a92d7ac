#include "excitation/rest_to_rest_move.h"

#include <algorithm>
#include <cmath>

namespace ident {

JointLog QuinticMove(const Eigen::VectorXd& from,
                     const Eigen::VectorXd& to,
                     double duration,
                     double rate,
                     bool include_end) {
  const Eigen::Index n = from.size();
  const Eigen::Index steps = std::llround(duration * rate);
  const Eigen::Index N = steps + (include_end ? 1 : 0);
  const Eigen::VectorXd d = to - from;
  JointLog log = JointLog::Trajectory(N, n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double s = static_cast<double>(k) / static_cast<double>(steps);
    const double s2 = s * s, s3 = s2 * s;
    log.t(k) = k / rate;
    log.q.row(k) =
        (from + d * (10 * s3 - 15 * s3 * s + 6 * s3 * s2)).transpose();
    log.qd.row(k) = (d * (30 * s2 - 60 * s3 + 30 * s2 * s2) / duration)
                        .transpose();
    log.qdd.row(k) =
        (d * (60 * s - 180 * s2 + 120 * s3) / (duration * duration))
            .transpose();
  }
  return log;
}

double QuinticDuration(const RobotModel& model,
                       const Eigen::VectorXd& from,
                       const Eigen::VectorXd& to,
                       double rate,
                       double fraction) {
  double T = 0.0;
  for (int i = 0; i < model.num_joints(); ++i) {
    const double d = std::abs(to(i) - from(i));
    if (d == 0) continue;
    const JointLimits& l = model.joint(i).limits;
    if (std::isfinite(l.qd_max)) {
      T = std::max(T, 1.875 * d / (fraction * l.qd_max));
    }
    if (std::isfinite(l.qdd_max)) {
      T = std::max(T, std::sqrt(10 / std::sqrt(3.0) * d /
                                (fraction * l.qdd_max)));
    }
  }
  // At least two steps, so that the move has an inside.
  return T == 0.0 ? 0.0 : std::max(2.0, std::ceil(T * rate - 1e-9)) / rate;
}

}  // namespace ident
