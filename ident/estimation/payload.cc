#include "ident/estimation/payload.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/consistent_fit.h"
#include "ident/estimation/internal/payload_rows.h"
#include "ident/logs/log_checks.h"
#include "ident/support/error.h"

namespace ident {

using internal::CollectRows;
using internal::KeptSamples;
using internal::kPayloadColumns;
using internal::Names;
using internal::RequireTorques;
using internal::StructurallyDetermined;

Matrix10d PayloadToCarrier(const RobotModel& model) {
  // Parameters transform linearly; the carrier's frame seen from the
  // payload frame is its placement's inverse.
  const Eigen::Isometry3d X_FL = model.payload_frame().inverse();
  Matrix10d T;
  for (int k = 0; k < 10; ++k) {
    T.col(k) = LinkParametersInFrame(Vector10d::Unit(k), X_FL);
  }
  return T;
}

namespace {

// The unloaded log's rows at the loaded samples' times (linear
// interpolation between kept samples of one segment no further apart than
// 2.5 of its usual steps); false where it has none.
class TimeMatcher {
 public:
  TimeMatcher(const KeptSamples& samples, int n) : s_(samples), n_(n) {
    std::vector<double> steps;
    for (size_t k = 1; k < s_.t.size(); ++k) {
      if (s_.segment[k] == s_.segment[k - 1]) {
        steps.push_back(s_.t[k] - s_.t[k - 1]);
      }
    }
    if (!steps.empty()) {
      std::nth_element(
          steps.begin(), steps.begin() + steps.size() / 2, steps.end());
      max_step_ = 2.5 * steps[steps.size() / 2];
    }
  }

  bool At(double t,
          Eigen::Ref<Eigen::MatrixXd> rows,
          Eigen::Ref<Eigen::VectorXd> q) const {
    const auto after = std::upper_bound(s_.t.begin(), s_.t.end(), t);
    if (after == s_.t.begin()) return false;
    const size_t i = static_cast<size_t>(after - s_.t.begin()) - 1;
    double w = 0.0;
    size_t j = i;
    if (s_.t[i] != t) {
      if (i + 1 >= s_.t.size() || s_.segment[i + 1] != s_.segment[i] ||
          s_.t[i + 1] - s_.t[i] > max_step_) {
        return false;
      }
      j = i + 1;
      w = (t - s_.t[i]) / (s_.t[j] - s_.t[i]);
    }
    const Eigen::Index a = static_cast<Eigen::Index>(i);
    const Eigen::Index b = static_cast<Eigen::Index>(j);
    rows = (1.0 - w) * s_.rows.middleRows(a * n_, n_) +
           w * s_.rows.middleRows(b * n_, n_);
    q = (1.0 - w) * s_.q.row(a).transpose() + w * s_.q.row(b).transpose();
    return true;
  }

 private:
  const KeptSamples& s_;
  int n_;
  double max_step_ = 0.0;
};

}  // namespace

PayloadResult IdentifyPayload(const RobotModel& model,
                              const JointLog& loaded,
                              const JointLog* unloaded,
                              const PayloadOptions& options) {
  const int n = model.num_joints();
  RequireTorques(loaded, "payload log", n);
  IDENT_THROW_UNLESS(unloaded || model.parameters(),
                     "--payload: expected a model with the robot's "
                     "parameters (e.g. one written by --export-model), or "
                     "--unloaded LOG; got a model without parameters");
  if (unloaded) RequireTorques(*unloaded, "--unloaded log", n);
  if (unloaded) {
    CheckLogs(model, {&loaded, unloaded}, {"payload log", "--unloaded log"},
              !options.preparation.derive_rates);
  } else {
    CheckLogs(model, {&loaded}, {"payload log"},
              !options.preparation.derive_rates);
  }
  const Matrix10d T = PayloadToCarrier(model);
  const Eigen::VectorXd pi =
      model.parameters() ? model.ToVector(*model.parameters())
                         : Eigen::VectorXd::Zero(model.num_parameters());
  // Rows [Y_n T | tau - Y pi]: the payload's regressor and the torques the
  // robot's model leaves unexplained.
  auto payload_rows = [&](const JointLog& log,
                          Eigen::Index s,
                          const Eigen::MatrixXd& Y,
                          Eigen::MatrixXd* block) {
    block->leftCols(10) = Y.middleCols(10 * model.payload_carrier(), 10) * T;
    block->col(10) = log.tau.row(s).transpose() - Y * pi;
  };
  const KeptSamples L =
      CollectRows(model,
                  loaded,
                  PrepareSegments(loaded, options.preparation),
                  11,
                  payload_rows);
  PayloadResult result;
  JointWeightedFit fit(n, kPayloadColumns);
  const Eigen::Index N = static_cast<Eigen::Index>(L.t.size());
  if (!unloaded) {
    fit.AddRows(L.rows.leftCols(10), L.rows.col(10));
    result.samples = N;
  } else {
    // The same trajectory without the payload: subtract its unexplained
    // torques sample by sample.
    const KeptSamples U =
        CollectRows(model,
                    *unloaded,
                    PrepareSegments(*unloaded, options.preparation),
                    11,
                    payload_rows);
    const TimeMatcher match(U, n);
    Eigen::MatrixXd A(N * n, 10);
    Eigen::VectorXd b(N * n);
    Eigen::MatrixXd rows(n, 11);
    Eigen::VectorXd q(n);
    Eigen::Index used = 0;
    double mismatch = 0.0;
    const Eigen::RowVectorXd mean_q = L.q.colwise().mean();
    double motion = 0.0;
    for (Eigen::Index s = 0; s < N; ++s) {
      if (!match.At(L.t[s], rows, q)) continue;
      A.middleRows(used * n, n) = L.rows.block(s * n, 0, n, 10);
      b.segment(used * n, n) = L.rows.block(s * n, 10, n, 1) - rows.col(10);
      mismatch += (L.q.row(s).transpose() - q).squaredNorm();
      motion += (L.q.row(s) - mean_q).squaredNorm();
      ++used;
    }
    IDENT_THROW_UNLESS(2 * used >= N,
                       "--unloaded: expected a log of the same trajectory, "
                       "covering the loaded one (times since each log's "
                       "start), got a match for ",
                       used,
                       " of its ",
                       N,
                       " samples");
    result.position_mismatch_rms =
        std::sqrt(mismatch / static_cast<double>(used));
    const double motion_rms = std::sqrt(motion / static_cast<double>(used));
    IDENT_THROW_UNLESS(
        result.position_mismatch_rms <= 0.1 * motion_rms,
        "--unloaded: expected a log of the same trajectory, got positions ",
        "that differ from the loaded log's by ",
        result.position_mismatch_rms,
        " RMS (",
        100.0 * result.position_mismatch_rms / std::max(motion_rms, 1e-300),
        " % of the motion; at most 10 %)");
    fit.AddRows(A.topRows(used * n), b.head(used * n));
    result.two_logs = true;
    result.samples = used;
    result.unloaded_samples = static_cast<Eigen::Index>(U.t.size());
  }
  result.noise_variance_factor = L.noise_variance_factor;
  const JointWeightedSolution s = fit.Solve(
      options.weighted, options.rank_tolerance, result.noise_variance_factor);
  IDENT_THROW_UNLESS(s.termination_type != TerminationType::kNonFinite,
                     "--payload: the estimate is not usable: ",
                     s.message);
  // The log must determine what the arm's structure can: a wrist that
  // does not move leaves the payload's inertia free.
  const std::array<bool, 10> possible = StructurallyDetermined(model, T);
  std::vector<int> missing, any;
  for (int k = 0; k < 10; ++k) {
    if (possible[k] && !s.determined[k]) missing.push_back(k);
    if (possible[k]) any.push_back(k);
  }
  IDENT_THROW_UNLESS(!any.empty(),
                     "--payload: the model's last link has no effect on the "
                     "joint torques; no payload parameter can be identified");
  IDENT_THROW_UNLESS(missing.empty(),
                     "--payload: expected a log that determines the payload's ",
                     Names(any, LinkParameterNames()),
                     "; it leaves ",
                     Names(missing, LinkParameterNames()),
                     " undetermined (does the log move the payload in "
                     "enough directions?)");
  result.parameters = s.x;
  result.covariance = s.covariance;
  for (int k = 0; k < 10; ++k) result.determined[k] = s.determined[k];
  result.rank = s.rank;
  result.condition_number = s.condition_number;
  result.joint_sigma = s.joint_sigma;
  result.residual_rms = s.residual_rms;
  result.relative_error = s.relative_error;
  if (options.physically_consistent) {
    const ConsistentBodyFit body = FitConsistentBody(s.R, s.z, s.x);
    ConsistentPayload c;
    c.converged = body.converged;
    c.message = body.message;
    c.parameters = body.link;
    const double z2 = s.z.squaredNorm();
    c.relative_error =
        z2 > 0 ? (s.R * body.link - s.z).norm() / std::sqrt(z2) : 0.0;
    result.consistent = c;
  }
  return result;
}

PayloadProperties DescribePayload(const Vector10d& p,
                                  const Matrix10d& covariance,
                                  const std::array<bool, 10>& determined) {
  // [m, c, I_com(6)] as a function of the 10 parameters:
  // c = h / m, I_com = I_O + S(h) S(h) / m (parallel axis).
  auto properties = [](const Vector10d& x) {
    Eigen::Matrix<double, 10, 1> out;
    const double m = x(0);
    const Eigen::Vector3d h = x.segment<3>(1);
    Eigen::Matrix3d S;
    // clang-format off
    S <<      0, -h.z(),  h.y(),
          h.z(),      0, -h.x(),
         -h.y(),  h.x(),      0;
    // clang-format on
    const Eigen::Matrix3d I = InertiaAboutOrigin(x) + S * S / m;
    out << m, h / m, I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
    return out;
  };
  PayloadProperties out;
  const Vector10d value = properties(p);
  // Central differences, steps relative to each parameter's std (or scale).
  Matrix10d J;
  for (int k = 0; k < 10; ++k) {
    const double h =
        1e-4 * std::max(std::sqrt(std::max(covariance(k, k), 0.0)),
                        1e-6 * std::max(1.0, std::abs(p(k))));
    Vector10d plus = p, minus = p;
    plus(k) += h;
    minus(k) -= h;
    J.col(k) = (properties(plus) - properties(minus)) / (2.0 * h);
  }
  const Vector10d std = (J * covariance * J.transpose())
                            .diagonal()
                            .cwiseMax(0.0)
                            .cwiseSqrt();
  out.mass = value(0);
  out.mass_std = std(0);
  out.com = value.segment<3>(1);
  out.com_std = std.segment<3>(1);
  out.inertia = value.tail<6>();
  out.inertia_std = std.tail<6>();
  out.mass_determined = determined[0];
  for (int k = 0; k < 3; ++k) {
    out.com_determined[k] = determined[0] && determined[1 + k];
  }
  // I_com(k) needs m, h and the inertia entry k.
  const bool mass_and_moment =
      determined[0] && determined[1] && determined[2] && determined[3];
  for (int k = 0; k < 6; ++k) {
    out.inertia_determined[k] = mass_and_moment && determined[4 + k];
  }
  return out;
}

}  // namespace ident
