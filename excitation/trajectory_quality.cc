#include "excitation/trajectory_quality.h"

#include "ident/estimation/least_squares.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/regressor.h"
#include "ident/support/error.h"

namespace ident {

TrajectoryQuality EvaluateTrajectory(const RobotModel& model,
                                     const BaseParameters& base,
                                     const JointLog& trajectory,
                                     int max_states) {
  const int n = model.num_joints();
  const Eigen::Index N = trajectory.num_samples();
  IDENT_THROW_UNLESS(trajectory.has_velocity && trajectory.has_acceleration,
                     "trajectory: expected qd and qdd columns, got positions "
                     "only");
  IDENT_THROW_UNLESS(N > 0, "trajectory: expected samples, got none");
  TrajectoryQuality quality;
  quality.samples = N;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  quality.q_margin = quality.qd_margin = quality.qdd_margin =
      quality.tau_margin = kInf;
  const std::optional<DynamicParameters>& nominal = model.parameters();
  InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd tau(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.joint(i).limits;
      const double q = trajectory.q(k, i);
      quality.q_margin = std::min({quality.q_margin, q - l.q_min, l.q_max - q});
      quality.qd_margin =
          std::min(quality.qd_margin, l.qd_max - std::abs(trajectory.qd(k, i)));
      quality.qdd_margin = std::min(quality.qdd_margin,
                                    l.qdd_max - std::abs(trajectory.qdd(k, i)));
    }
    if (nominal) {
      InverseDynamics(model,
                      *nominal,
                      trajectory.q.row(k).transpose(),
                      trajectory.qd.row(k).transpose(),
                      trajectory.qdd.row(k).transpose(),
                      &ws,
                      tau);
      for (int i = 0; i < n; ++i) {
        quality.tau_margin =
            std::min(quality.tau_margin,
                     model.joint(i).limits.tau_max - std::abs(tau(i)));
      }
    }
  }
  // Base regressor over evenly spaced states: at most max_states, and on
  // long chains at most max(14 000, 4 P) rows (as many as 2 000 states of a
  // 7-joint arm), which already pin the condition number down.
  const Eigen::Index P = base.rank;
  const Eigen::Index row_budget = std::max<Eigen::Index>(14000, 4 * P);
  const Eigen::Index states = std::min<Eigen::Index>(
      {N, max_states, std::max<Eigen::Index>(1, (row_budget + n - 1) / n)});
  // Streamed into one QR, a block of states at a time, so that memory holds
  // a block and the (P+1)^2 factor, never the whole regressor.
  StreamingLeastSquares accumulator(static_cast<int>(P));
  const Eigen::Index block =
      std::max<Eigen::Index>(1, std::max<Eigen::Index>(4 * P, 4096) / n);
  for (Eigen::Index first = 0; first < states; first += block) {
    const Eigen::Index count = std::min(block, states - first);
    Eigen::MatrixXd Q(count, n), Qd(count, n), Qdd(count, n);
    for (Eigen::Index s = 0; s < count; ++s) {
      const Eigen::Index state = first + s;
      const Eigen::Index k = states > 1 ? state * (N - 1) / (states - 1) : 0;
      Q.row(s) = trajectory.q.row(k);
      Qd.row(s) = trajectory.qd.row(k);
      Qdd.row(s) = trajectory.qdd.row(k);
    }
    const Eigen::MatrixXd W =
        BaseRegressor(base, ObservationMatrix(model, Q, Qd, Qdd));
    accumulator.AddRows(W, Eigen::VectorXd::Zero(W.rows()));
  }
  // The rank test identify applies, on the same column-scaled regressor:
  // fewer rows than base parameters, or columns in the null space, leave
  // parameters undetermined, whatever the singular values of a wide matrix
  // say.
  const LeastSquaresSolution rank_test = accumulator.Solve(1e-8);
  quality.undetermined = rank_test.undetermined;
  const Eigen::Index rows = rank_test.num_rows;
  quality.condition_number =
      quality.undetermined.empty() ? rank_test.condition_number : kInf;
  quality.log_det = 0.0;
  const Eigen::VectorXd& sv = rank_test.singular_values;
  for (Eigen::Index i = 0; i < std::min(rows, P); ++i) {
    quality.log_det += 2.0 * std::log(sv(i)) - std::log(double(rows));
  }
  return quality;
}

}  // namespace ident
