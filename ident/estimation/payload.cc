#include "ident/estimation/payload.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/consistent_fit.h"
#include "ident/support/error.h"

namespace ident {
namespace {

constexpr int kPayloadColumns = 10;

// The kept rows of one prepared segment, `cols` columns: fill(s, Y, block)
// writes the n x cols block of full-rate sample s of the segment's log
// `log` from its regressor Y.
// A segment with a parallel filter (decimation, torque cut-off) is
// low-passed over all its rows before the kept ones are taken, so that
// linear relations between the columns still hold.
template <typename Fill>
Eigen::MatrixXd SegmentRows(const RobotModel& model,
                            const PreparedLog& segment,
                            int cols,
                            const Fill& fill) {
  const int n = model.num_joints();
  // Scratch memory for each of the two threads that write samples.
  RegressorWorkspace ws[2] = {RegressorWorkspace(model),
                              RegressorWorkspace(model)};
  Eigen::MatrixXd Y[2], block[2];
  for (int t = 0; t < 2; ++t) {
    Y[t].resize(n, model.num_parameters());
    block[t].resize(n, cols);
  }
  return ParallelFilteredRows(
      segment, n, cols,
      [&](Eigen::Index s, Eigen::Ref<Eigen::MatrixXd> rows, int t) {
        ComputeRegressor(model,
                         segment.log.q.row(s).transpose(),
                         segment.log.qd.row(s).transpose(),
                         segment.log.qdd.row(s).transpose(),
                         &ws[t],
                         Y[t]);
        IDENT_THROW_UNLESS(Y[t].allFinite(),
                           "log: sample at t = ",
                           segment.log.t(s),
                           " s: expected states whose regressor is finite, ",
                           "got an overflow (|q|, |qd| or |qdd| too large)");
        fill(segment.log, s, Y[t], &block[t]);
        rows = block[t];
      });
}

// Kept samples of a prepared log, in time order: the time since the log's
// first sample, the positions, the rows, and the segment each belongs to.
struct KeptSamples {
  std::vector<double> t;
  std::vector<int> segment;
  Eigen::MatrixXd q;     // samples x n
  Eigen::MatrixXd rows;  // samples n x cols, sample-major
  double noise_variance_factor = 1.0;
};

template <typename Fill>
KeptSamples CollectRows(const RobotModel& model,
                        const JointLog& log,
                        const PreparedSegments& prepared,
                        int cols,
                        const Fill& fill) {
  const int n = model.num_joints();
  KeptSamples out;
  const Eigen::Index total = prepared.num_kept();
  out.q.resize(total, n);
  out.rows.resize(total * n, cols);
  Eigen::Index next = 0;
  double factor_sum = 0.0;
  const double t0 = log.num_samples() > 0 ? log.t(0) : 0.0;
  for (size_t k = 0; k < prepared.segments.size(); ++k) {
    const PreparedLog& segment = prepared.segments[k];
    const Eigen::Index kept = static_cast<Eigen::Index>(segment.kept.size());
    out.rows.middleRows(next * n, kept * n) =
        SegmentRows(model, segment, cols, fill);
    for (Eigen::Index c = 0; c < kept; ++c) {
      const Eigen::Index s = segment.kept[c];
      out.t.push_back(segment.log.t(s) - t0);
      out.segment.push_back(static_cast<int>(k));
      out.q.row(next + c) = segment.log.q.row(s);
    }
    factor_sum += segment.noise_variance_factor * static_cast<double>(kept);
    next += kept;
  }
  out.noise_variance_factor =
      total > 0 ? factor_sum / static_cast<double>(total) : 1.0;
  return out;
}

void RequireTorques(const JointLog& log, const char* which, int n) {
  IDENT_THROW_UNLESS(log.has_torque,
                     which,
                     ": expected torque columns tau1..tau",
                     n,
                     ", got none");
}

// Which of the payload's parameters the structure of the arm lets any
// motion determine: the payload regressor Y_n T at random states within
// the joint limits (seeded).
std::array<bool, 10> StructurallyDetermined(const RobotModel& model,
                                            const Matrix10d& T) {
  const int n = model.num_joints();
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointWeightedFit fit(n, kPayloadColumns);
  RegressorWorkspace ws(model);
  Eigen::MatrixXd Y(n, model.num_parameters());
  Eigen::VectorXd q(n), qd(n), qdd(n);
  const int states = std::max(60, 200 / n);
  Eigen::MatrixXd A(n, kPayloadColumns);
  for (int s = 0; s < states; ++s) {
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model.joint(j).limits;
      const double lo = std::isfinite(l.q_min) ? l.q_min : -M_PI;
      const double hi = std::isfinite(l.q_max) ? l.q_max : M_PI;
      q(j) = lo + (hi - lo) * unit(rng);
      qd(j) = normal(rng);
      qdd(j) = normal(rng);
    }
    ComputeRegressor(model, q, qd, qdd, &ws, Y);
    A = Y.middleCols(10 * (n - 1), 10) * T;
    fit.AddRows(A, Eigen::VectorXd::Zero(n));
  }
  const JointWeightedSolution s = fit.Solve(false, 1e-8);
  std::array<bool, 10> determined{};
  for (int k = 0; k < 10; ++k) determined[k] = s.determined[k];
  return determined;
}

std::string PayloadParameterName(int k) { return LinkParameterNames()[k]; }

}  // namespace

Matrix10d PayloadToLastLink(const RobotModel& model) {
  // Parameters transform linearly; the last link's frame seen from the
  // flange is tool^-1.
  const Eigen::Isometry3d X_FL = model.tool().inverse();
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

std::string Names(const std::vector<int>& indices,
                  const std::vector<std::string>& names) {
  std::string out;
  for (const int k : indices) out += (out.empty() ? "" : ", ") + names[k];
  return out;
}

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
  const Matrix10d T = PayloadToLastLink(model);
  const Eigen::VectorXd pi =
      model.parameters() ? model.ToVector(*model.parameters())
                         : Eigen::VectorXd::Zero(model.num_parameters());
  // Rows [Y_n T | tau - Y pi]: the payload's regressor and the torques the
  // robot's model leaves unexplained.
  auto payload_rows = [&](const JointLog& log,
                          Eigen::Index s,
                          const Eigen::MatrixXd& Y,
                          Eigen::MatrixXd* block) {
    block->leftCols(10) = Y.middleCols(10 * (n - 1), 10) * T;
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

DriveGainResult IdentifyDriveGains(const RobotModel& model,
                                   const JointLog& loaded,
                                   const JointLog& unloaded,
                                   const DriveGainOptions& options) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(std::isfinite(options.known_mass) &&
                         options.known_mass > 0,
                     "--known-payload-mass: expected a positive mass [kg], "
                     "got ",
                     options.known_mass);
  RequireTorques(loaded, "drive-gain log", n);
  RequireTorques(unloaded, "--unloaded log", n);
  DriveGainResult result;
  result.base = ComputeBaseParameters(model, options.base);
  const BaseParameters& base = result.base;
  const int r = base.rank;
  const Matrix10d T = PayloadToLastLink(model);
  // Known: the mass, and with it the first moment m c when the centre of
  // mass is given; unknown: what else the arm's structure can determine.
  Vector10d known_values = Vector10d::Zero();
  std::vector<int> known = {0}, unknown;
  known_values(0) = options.known_mass;
  if (options.known_com) {
    IDENT_THROW_UNLESS(options.known_com->allFinite(),
                       "--known-payload-com: expected finite x,y,z [m]");
    for (int k = 0; k < 3; ++k) {
      known.push_back(1 + k);
      known_values(1 + k) = options.known_mass * (*options.known_com)(k);
    }
  }
  const std::array<bool, 10> possible = StructurallyDetermined(model, T);
  for (int k = 0; k < 10; ++k) {
    if (std::find(known.begin(), known.end(), k) == known.end() &&
        possible[k]) {
      unknown.push_back(k);
      result.payload_names.push_back(PayloadParameterName(k));
    }
  }
  const int kp = static_cast<int>(unknown.size());
  const int P = r + kp + n;
  // Rows [W_b | Y_p(unknown) | -diag(u) | -Y_p(known) known_values]; the
  // payload's columns are zero in the unloaded log.
  auto rows = [&](bool with_payload) {
    return [&, with_payload](const JointLog& log,
                             Eigen::Index s,
                             const Eigen::MatrixXd& Y,
                             Eigen::MatrixXd* block) {
      block->setZero();
      for (int k = 0; k < r; ++k) block->col(k) = Y.col(base.independent[k]);
      for (int j = 0; j < n; ++j) (*block)(j, r + kp + j) = -log.tau(s, j);
      if (!with_payload) return;
      const Eigen::MatrixXd Yp = Y.middleCols(10 * (n - 1), 10) * T;
      for (int k = 0; k < kp; ++k) block->col(r + k) = Yp.col(unknown[k]);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
      for (const int k : known) rhs -= Yp.col(k) * known_values(k);
      block->col(P) = rhs;
    };
  };
  const KeptSamples L =
      CollectRows(model,
                  loaded,
                  PrepareSegments(loaded, options.preparation),
                  P + 1,
                  rows(true));
  const KeptSamples U =
      CollectRows(model,
                  unloaded,
                  PrepareSegments(unloaded, options.preparation),
                  P + 1,
                  rows(false));
  JointWeightedFit fit(n, P);
  fit.AddRows(L.rows.leftCols(P), L.rows.col(P));
  fit.AddRows(U.rows.leftCols(P), U.rows.col(P));
  result.loaded_samples = static_cast<Eigen::Index>(L.t.size());
  result.unloaded_samples = static_cast<Eigen::Index>(U.t.size());
  const double total =
      static_cast<double>(result.loaded_samples + result.unloaded_samples);
  const double factor =
      (L.noise_variance_factor * result.loaded_samples +
       U.noise_variance_factor * result.unloaded_samples) /
      std::max(total, 1.0);
  const JointWeightedSolution s =
      fit.Solve(options.weighted, options.rank_tolerance, factor);
  IDENT_THROW_UNLESS(s.termination_type != TerminationType::kNonFinite,
                     "--known-payload-mass: the estimate is not usable: ",
                     s.message);
  std::vector<std::string> names;
  for (int k = 0; k < r; ++k) {
    names.push_back("base parameter " +
                    base.standard_names[base.independent[k]]);
  }
  for (int k = 0; k < kp; ++k) names.push_back("payload " + result.payload_names[k]);
  for (int j = 0; j < n; ++j) {
    names.push_back(internal::StrCat("gain of joint ", j + 1));
  }
  std::vector<int> missing;
  for (int k = 0; k < P; ++k) {
    if (!s.determined[k]) missing.push_back(k);
  }
  IDENT_THROW_UNLESS(missing.empty(),
                     "--known-payload-mass: expected loaded and unloaded logs "
                     "that determine the gains with the dynamic parameters; "
                     "they leave ",
                     missing.size() > 6
                         ? internal::StrCat(missing.size(), " unknowns, e.g. ",
                                            Names({missing.begin(),
                                                   missing.begin() + 6},
                                                  names))
                         : Names(missing, names),
                     " undetermined (do all joints move, the loaded log "
                     "moving the payload?)");
  // The linear solve has the logged torque u in its regressor, and noise
  // there biases the gains towards zero (errors in the variables). So,
  // from it, Gauss-Newton on the output error: u_j = h_j (a_j x + c_j)
  // with h_j = 1 / g_j, a_j the row of [W_b | Y_p], c_j the known part.
  //
  // Joint j's rows are D_j = [a c u] times small matrices, so one QR of
  // each D_j (factor F_j) serves every iteration: the linearised residual
  // is D_j (E_j delta - e_j), with E_j = [h_j I, x e_j^T; 0, e_j^T; 0, 0]
  // and e_j = (-h_j x, -h_j, 1), whose norm is |F_j (E_j delta - e_j)|.
  const int m = r + kp;
  std::vector<StreamingLeastSquares> factors(n, StreamingLeastSquares(m + 1));
  {
    const Eigen::Index block = 4096;
    for (const KeptSamples* samples : {&L, &U}) {
      const Eigen::Index N = samples->rows.rows() / n;
      Eigen::MatrixXd D(std::min(block, std::max<Eigen::Index>(N, 1)), m + 2);
      for (int j = 0; j < n; ++j) {
        for (Eigen::Index first = 0; first < N; first += D.rows()) {
          const Eigen::Index count = std::min(D.rows(), N - first);
          for (Eigen::Index k = 0; k < count; ++k) {
            const auto full = samples->rows.row((first + k) * n + j);
            D.row(k).head(m) = full.head(m);
            D(k, m) = -full(P);
            D(k, m + 1) = -full(m + j);
          }
          factors[j].AddRows(D.topRows(count).leftCols(m + 1),
                             D.topRows(count).col(m + 1));
        }
      }
    }
  }
  const double samples_total = static_cast<double>(total);
  Eigen::VectorXd x = s.x.head(m);
  Eigen::VectorXd h = s.x.tail(n).cwiseInverse();
  LeastSquaresSolution step;
  Eigen::VectorXd residual_squares(n);
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero((m + 2) * n, P);
    Eigen::VectorXd g((m + 2) * n);
    for (int j = 0; j < n; ++j) {
      Eigen::MatrixXd E = Eigen::MatrixXd::Zero(m + 2, P);
      E.topLeftCorner(m, m).diagonal().setConstant(h(j));
      E.block(0, m + j, m, 1) = x;
      E(m, m + j) = 1.0;
      Eigen::VectorXd e(m + 2);
      e << -h(j) * x, -h(j), 1.0;
      const Eigen::MatrixXd& F = factors[j].factor();
      const Eigen::VectorXd residual = F * e;
      residual_squares(j) = residual.squaredNorm();
      // Weighted by the joint's noise at this point (Gautier's WLS).
      const double sigma = std::sqrt(residual_squares(j) / samples_total);
      const double w =
          options.weighted && sigma > 0 ? 1.0 / sigma : 1.0;
      G.middleRows((m + 2) * j, m + 2) = w * F * E;
      g.segment((m + 2) * j, m + 2) = w * residual;
    }
    StreamingLeastSquares linearised(P);
    linearised.AddRows(G, g, static_cast<Eigen::Index>(samples_total) * n);
    step = linearised.Solve(options.rank_tolerance);
    IDENT_THROW_UNLESS(step.termination_type == TerminationType::kConverged,
                       "--known-payload-mass: the estimate is not usable: ",
                       step.message);
    x += step.x.head(m);
    h += step.x.tail(n);
    const Eigen::VectorXd sd =
        (step.residual_variance * step.inverse_normal_matrix.diagonal())
            .cwiseSqrt();
    // Done when the step is far below the estimate's own uncertainty.
    if ((step.x.array().abs() / (sd.array() + 1e-300)).maxCoeff() < 1e-6) {
      break;
    }
  }
  const Eigen::VectorXd std =
      (factor * step.residual_variance *
       step.inverse_normal_matrix.diagonal().cwiseMax(0.0))
          .cwiseSqrt();
  result.beta = x.head(r);
  result.beta_std = std.head(r);
  result.payload = x.segment(r, kp);
  result.payload_std = std.segment(r, kp);
  result.gains = h.cwiseInverse();
  // g = 1 / h: sigma_g = sigma_h / h^2.
  result.gains_std = std.tail(n).cwiseQuotient(h.cwiseProduct(h));
  result.condition_number = step.condition_number;
  // Residuals of the logged torque, in N m through the gains.
  result.residual_rms =
      (residual_squares / samples_total).cwiseSqrt().cwiseProduct(result.gains);
  return result;
}

}  // namespace ident
