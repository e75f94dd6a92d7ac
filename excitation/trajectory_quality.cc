#include "excitation/trajectory_quality.h"

#include "ident/least_squares.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "ident/dynamics.h"
#include "ident/error.h"
#include "ident/regressor.h"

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
  // Base regressor over evenly spaced states, unit-norm columns.
  const Eigen::Index states = std::min<Eigen::Index>(N, max_states);
  Eigen::MatrixXd Q(states, n), Qd(states, n), Qdd(states, n);
  for (Eigen::Index s = 0; s < states; ++s) {
    const Eigen::Index k = states > 1 ? s * (N - 1) / (states - 1) : 0;
    Q.row(s) = trajectory.q.row(k);
    Qd.row(s) = trajectory.qd.row(k);
    Qdd.row(s) = trajectory.qdd.row(k);
  }
  Eigen::MatrixXd W = BaseRegressor(base, ObservationMatrix(model, Q, Qd, Qdd));
  for (Eigen::Index c = 0; c < W.cols(); ++c) {
    const double norm = W.col(c).norm();
    if (norm > 0) W.col(c) /= norm;
  }
  // R of W (blocked QR) has W's column space and singular values at a
  // fraction of the size: the rank test and the SVD run on it.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(W);
  const Eigen::Index k = std::min(W.rows(), W.cols());
  const Eigen::MatrixXd R =
      qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  // The rank test identify applies: fewer rows than base parameters, or
  // columns in the null space, leave parameters undetermined, whatever the
  // singular values of a wide matrix say.
  StreamingLeastSquares rank_test(static_cast<int>(W.cols()));
  rank_test.AddRows(R, Eigen::VectorXd::Zero(R.rows()));
  quality.undetermined = rank_test.Solve(1e-8).undetermined;
  const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(R).singularValues();
  quality.condition_number =
      quality.undetermined.empty() && W.rows() >= W.cols() &&
              sv(sv.size() - 1) > 0
          ? sv(0) / sv(sv.size() - 1)
          : kInf;
  quality.log_det = 0.0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    quality.log_det += 2.0 * std::log(sv(i)) - std::log(double(W.rows()));
  }
  return quality;
}

}  // namespace ident
