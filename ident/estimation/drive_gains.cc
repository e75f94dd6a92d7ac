// The drive gains (tau = k u per joint) with the robot's base parameters,
// from a log with a known payload and one without it.
#include <algorithm>
#include <cmath>

#include "ident/estimation/internal/payload_rows.h"
#include "ident/logs/log_checks.h"
#include "ident/estimation/payload.h"
#include "ident/support/error.h"

namespace ident {

using internal::CollectRows;
using internal::KeptSamples;
using internal::Names;
using internal::PayloadParameterName;
using internal::RequireTorques;
using internal::StructurallyDetermined;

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
  CheckLogs(model, {&loaded, &unloaded}, {"drive-gain log", "--unloaded log"},
            !options.preparation.derive_rates);
  DriveGainResult result;
  result.base = ComputeBaseParameters(model, options.base);
  const BaseParameters& base = result.base;
  const int r = base.rank;
  const Matrix10d T = PayloadToCarrier(model);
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
      const Eigen::MatrixXd Yp =
          Y.middleCols(10 * model.payload_carrier(), 10) * T;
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
  Eigen::VectorXd u_squares = Eigen::VectorXd::Zero(n);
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
            u_squares(j) += D(k, m + 1) * D(k, m + 1);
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
  const double variance =
      step.residual_sum_of_squares /
      CorrelatedResidualDof(samples_total * n, P, factor);
  const Eigen::VectorXd std =
      (factor * variance * step.inverse_normal_matrix.diagonal().cwiseMax(0.0))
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
  const Eigen::ArrayXd g2 = result.gains.array().square();
  const double u_norm = (g2 * u_squares.array()).sum();
  result.relative_error =
      u_norm > 0 ? std::sqrt((g2 * residual_squares.array()).sum() / u_norm)
                 : 0.0;
  return result;
}

}  // namespace ident
