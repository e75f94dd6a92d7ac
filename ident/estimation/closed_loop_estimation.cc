#include "ident/estimation/closed_loop_estimation.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <functional>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/internal/newey_west.h"
#include "ident/estimation/joint_weighted_fit.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/support/error.h"
#include "ident/support/internal/dense_svd.h"

namespace ident {
namespace {

using internal::CorrelatedResidualStd;

// A controller's command is held over its period T: the torque logged at
// t_k acts on [t_k, t_k + T), while rates derived by symmetric filters and
// differences describe the motion centred on t_k (logged rates are those
// at t_k, under the torque logged there: no lag). The torque that motion
// felt is the logged one T / 2 earlier, by linear interpolation: on a
// PUMA loop logged at its 100 Hz rate, fitting the torque as logged
// biased a noise-free IV estimate (median error 2.9 % against 0.83 %,
// ControllerRateIv in tests/closed_loop_estimation_test.cc).
double HeldTorqueLag(const ClosedLoopController& controller) {
  const JointLog& ref = controller.reference;
  return ref.num_samples() >= 2 ? 0.5 * (ref.t(1) - ref.t(0)) : 0.0;
}

// The logged torque `lag` seconds before sample s of a uniform segment,
// linear between its samples (the first sample's before the start).
Eigen::VectorXd TorqueBefore(const PreparedLog& segment, Eigen::Index s,
                             double lag) {
  const JointLog& log = segment.log;
  const Eigen::Index count = log.num_samples();
  if (!(lag > 0.0 && segment.sample_period > 0.0) || count < 2) {
    return log.tau.row(s).transpose();
  }
  const double at = static_cast<double>(s) - lag / segment.sample_period;
  if (at <= 0.0) return log.tau.row(0).transpose();
  const Eigen::Index below = static_cast<Eigen::Index>(std::floor(at));
  const double w = at - static_cast<double>(below);
  return ((1.0 - w) * log.tau.row(below) +
          w * log.tau.row(std::min(below + 1, count - 1)))
      .transpose();
}

// The state of full-rate sample s of a prepared segment.
using StateAt = std::function<void(const PreparedLog& segment,
                                   Eigen::Index s,
                                   Eigen::VectorXd* q,
                                   Eigen::VectorXd* qd,
                                   Eigen::VectorXd* qdd)>;

// W_b at every kept sample of the prepared log (segment after segment,
// sample-major), at the states `state` gives, with tau as a last column
// when `with_tau`, read `torque_lag` seconds before each sample (see
// HeldTorqueLag). A segment with a parallel filter is low-passed over all
// its samples before the kept ones are taken, as the base estimate does.
Eigen::MatrixXd KeptBaseRows(const RobotModel& model,
                             const BaseParameters& base,
                             const PreparedSegments& prepared,
                             const StateAt& state,
                             bool with_tau,
                             double torque_lag = 0.0) {
  const int n = model.num_joints(), r = base.rank;
  const int cols = r + (with_tau ? 1 : 0);
  // Scratch memory for each of the two threads that write samples.
  RegressorWorkspace ws[2] = {RegressorWorkspace(model),
                              RegressorWorkspace(model)};
  Eigen::MatrixXd Y[2];
  Eigen::VectorXd q[2], qd[2], qdd[2];
  for (int t = 0; t < 2; ++t) {
    Y[t].resize(n, model.num_parameters());
    q[t].resize(n);
    qd[t].resize(n);
    qdd[t].resize(n);
  }
  Eigen::MatrixXd out(prepared.num_kept() * n, cols);
  Eigen::Index next = 0;
  for (const PreparedLog& segment : prepared.segments) {
    const Eigen::Index kept = static_cast<Eigen::Index>(segment.kept.size());
    out.middleRows(next * n, kept * n) = ParallelFilteredRows(
        segment, n, cols,
        [&](Eigen::Index s, Eigen::Ref<Eigen::MatrixXd> rows, int t) {
          state(segment, s, &q[t], &qd[t], &qdd[t]);
          ComputeRegressor(model, q[t], qd[t], qdd[t], &ws[t], Y[t]);
          IDENT_THROW_UNLESS(Y[t].allFinite(),
                             "log: sample at t = ",
                             segment.log.t(s),
                             " s: expected states whose regressor is finite, "
                             "got an overflow");
          for (int k = 0; k < r; ++k) rows.col(k) = Y[t].col(base.independent[k]);
          if (with_tau) rows.col(r) = TorqueBefore(segment, s, torque_lag);
        });
    next += kept;
  }
  return out;
}

// Per joint |tau_j - W_j beta|^2 over rows stacked sample-major.
Eigen::VectorXd ResidualSquares(const Eigen::MatrixXd& W,
                                const Eigen::VectorXd& tau,
                                const Eigen::VectorXd& beta,
                                int n) {
  const Eigen::VectorXd e = tau - W * beta;
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < e.size(); ++i) ss(i % n) += e(i) * e(i);
  return ss;
}

// The closed loop simulated with the parameters beta: the states at the
// reference rows' times (counted from the first row).
JointLog SimulateLoop(const RobotModel& model,
                      const BaseParameters& base,
                      const Eigen::VectorXd& beta,
                      const ClosedLoopController& controller) {
  SimulationOptions options;
  options.closed_loop = true;
  options.kp = controller.kp;
  options.kd = controller.kd;
  options.nominal.emplace(controller.nominal);
  const JointLog& ref = controller.reference;
  const double step = (ref.t(ref.num_samples() - 1) - ref.t(0)) /
                      static_cast<double>(ref.num_samples() - 1);
  options.substeps = controller.substeps > 0
                         ? controller.substeps
                         : std::max(1, static_cast<int>(std::ceil(
                                           step / 0.002 - 1e-9)));
  JointLog states = SimulateMeasurements(model,
                                         ParametersFromBase(model, base, beta),
                                         controller.reference,
                                         options,
                                         {})
                        .truth;
  states.t.array() -= controller.reference.t(0);
  return states;
}

// The simulated state at time t (since the log's start), linear between
// the simulated rows.
void InterpolateState(const JointLog& sim,
                      double t,
                      Eigen::VectorXd* q,
                      Eigen::VectorXd* qd,
                      Eigen::VectorXd* qdd) {
  const Eigen::Index N = sim.num_samples();
  const double* begin = sim.t.data();
  Eigen::Index i = std::upper_bound(begin, begin + N, t) - begin - 1;
  i = std::clamp<Eigen::Index>(i, 0, N - 2);
  const double w =
      std::clamp((t - sim.t(i)) / (sim.t(i + 1) - sim.t(i)), 0.0, 1.0);
  *q = (1 - w) * sim.q.row(i).transpose() + w * sim.q.row(i + 1).transpose();
  *qd = (1 - w) * sim.qd.row(i).transpose() + w * sim.qd.row(i + 1).transpose();
  *qdd =
      (1 - w) * sim.qdd.row(i).transpose() + w * sim.qdd.row(i + 1).transpose();
}

// Per-row weights from per-joint ones.
Eigen::VectorXd RowWeights(const Eigen::VectorXd& weight, Eigen::Index rows) {
  const Eigen::Index n = weight.size();
  Eigen::VectorXd w(rows);
  for (Eigen::Index i = 0; i < rows; ++i) w(i) = weight(i % n);
  return w;
}

struct Estimate {
  Eigen::VectorXd beta, std;
};

// IV: beta = (Z_w^T W_w)^-1 Z_w^T tau_w with rows weighted per joint
// (weights from the previous estimate's measured residuals), through the
// QR of Z_w: with Q^T the first r rows of its reflectors applied,
// C = Q^T W_w and beta = C^-1 Q^T tau_w, whose conditioning is that of
// W_w rather than its square; the covariance (Z^T W)^-1 Z^T Z (W^T Z)^-1
// is C^-1 C^-T (weighted noise of unit variance). Columns are scaled to
// unit norm first: their units differ by orders of magnitude.
Estimate InstrumentalVariables(const Eigen::MatrixXd& W,
                               const Eigen::VectorXd& tau,
                               const Eigen::MatrixXd& Z,
                               const Eigen::VectorXd& weight,
                               int n) {
  const Eigen::Index r = W.cols(), rows = W.rows();
  Eigen::VectorXd w(rows);
  for (Eigen::Index i = 0; i < rows; ++i) w(i) = weight(i % n);
  const Eigen::VectorXd d =
      W.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  const Eigen::MatrixXd Zw = w.asDiagonal() * Z * d.asDiagonal();
  Eigen::MatrixXd Ww_tau(rows, r + 1);
  Ww_tau.leftCols(r) = w.asDiagonal() * W * d.asDiagonal();
  Ww_tau.col(r) = w.cwiseProduct(tau);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Zw);
  Ww_tau.applyOnTheLeft(qr.householderQ().adjoint());
  const Eigen::MatrixXd C = Ww_tau.topLeftCorner(r, r);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(C);
  Estimate e;
  e.beta = d.asDiagonal() * lu.solve(Ww_tau.topRightCorner(r, 1));
  const Eigen::MatrixXd C_inv = lu.inverse();
  e.std = d.cwiseProduct((C_inv * C_inv.transpose()).diagonal().cwiseMax(0).cwiseSqrt());
  return e;
}

}  // namespace

IdentificationResult ToIdentificationResult(const ClosedLoopResult& c,
                                            ClosedLoopMethod method) {
  IdentificationResult r;
  r.method = method == ClosedLoopMethod::kTls  ? EstimationMethod::kTls
             : method == ClosedLoopMethod::kIv ? EstimationMethod::kIv
                                               : EstimationMethod::kDidim;
  r.termination_type = c.beta.allFinite() ? TerminationType::kConverged
                                          : TerminationType::kNonFinite;
  r.message = c.message;
  r.base = c.base;
  r.beta = c.beta;
  r.beta_std = c.beta_std;
  r.samples = c.samples;
  r.condition_number = c.condition_number;
  r.joint_sigma = c.joint_sigma;
  r.noise_variance_factor = c.noise_variance_factor;
  r.residual_rms = c.residual_rms;
  r.relative_error = c.relative_error;
  LogFigures figures;
  figures.samples = c.samples;
  figures.residual_rms = c.residual_rms;
  figures.relative_error = c.relative_error;
  r.logs.push_back(figures);
  r.plot_t = c.plot_t;
  r.plot_measured = c.plot_measured;
  r.plot_predicted = c.plot_predicted;
  r.estimator = EstimatorSummary{c.iterations,
                                 c.converged,
                                 c.message,
                                 c.std_source,
                                 c.residual_correlation_factor};
  return r;
}

DynamicParameters ParametersFromBase(const RobotModel& model,
                                     const BaseParameters& base,
                                     const Eigen::VectorXd& beta) {
  // K(:, independent) is the identity: beta on the leading parameters.
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(model.num_parameters());
  for (int k = 0; k < base.rank; ++k) pi(base.independent[k]) = beta(k);
  return model.FromVector(pi);
}

ClosedLoopResult IdentifyClosedLoop(const RobotModel& model,
                                    const JointLog& log,
                                    const ClosedLoopOptions& options) {
  const int n = model.num_joints();
  const char* name = options.method == ClosedLoopMethod::kTls  ? "tls"
                     : options.method == ClosedLoopMethod::kIv ? "iv"
                                                               : "didim";
  IDENT_THROW_UNLESS(log.has_torque,
                     "log: expected torque columns tau1..tau",
                     n,
                     ", got none");
  const bool simulated = options.method != ClosedLoopMethod::kTls;
  IDENT_THROW_UNLESS(!simulated || options.controller,
                     "--method ",
                     name,
                     ": expected the controller the log was recorded under: "
                     "--reference TRAJ.csv (and --nominal, --kp, --kd as for "
                     "simulate --closed-loop), got no --reference");
  const bool derived = DerivesRates(options.preparation, log);
  // At a velocity reversal Coulomb friction steps the closed loop's
  // acceleration; a derivative filter smears the step over its transient,
  // where W_b then errs by up to the friction itself, in time with the
  // instruments: IV is biased there (PUMA logs at the controller's rate:
  // no convergence, mean z^2 2.4; with --min-speed 0.1, 1.0). DIDIM's
  // simulated states miss the smear, but not the timing of the log's
  // reversals: on those logs it too does better with --min-speed (9 of
  // 52 parameters biased without, 1 with 0.1), not refused here.
  IDENT_THROW_UNLESS(options.method != ClosedLoopMethod::kIv || !derived ||
                         !model.drive().coulomb ||
                         options.preparation.min_speed > 0.0,
                     "--method iv: expected --min-speed (such as 0.1 rad/s) "
                     "with rates derived from positions and Coulomb friction "
                     "in the model, got none: at velocity reversals the "
                     "filtered accelerations miss the friction's step and "
                     "bias IV (docs/validation.md#closed-loop-estimators)");
  const PreparedSegments prepared = PrepareSegments(log, options.preparation);
  const double t0 = log.t(0);
  if (simulated) {
    const JointLog& ref = options.controller->reference;
    IDENT_THROW_UNLESS(ref.num_samples() >= 2 && ref.has_velocity &&
                           ref.has_acceleration,
                       "--reference: expected a trajectory (t, q, qd, qdd) "
                       "of at least 2 rows");
    const double span = ref.t(ref.num_samples() - 1) - ref.t(0);
    const double needed = log.t(log.num_samples() - 1) - t0;
    const double step = ref.t(1) - ref.t(0);
    IDENT_THROW_UNLESS(needed <= span + 0.5 * step,
                       "--reference: expected a trajectory covering the log (",
                       needed,
                       " s), got one of ",
                       span,
                       " s");
  }
  ClosedLoopResult result;
  result.base = ComputeBaseParameters(model, options.base);
  const int r = result.base.rank;
  const Eigen::MatrixXd rows = KeptBaseRows(
      model,
      result.base,
      prepared,
      [](const PreparedLog& segment,
         Eigen::Index s,
         Eigen::VectorXd* q,
         Eigen::VectorXd* qd,
         Eigen::VectorXd* qdd) {
        *q = segment.log.q.row(s).transpose();
        *qd = segment.log.qd.row(s).transpose();
        *qdd = segment.log.qdd.row(s).transpose();
      },
      true,
      options.method == ClosedLoopMethod::kIv && derived
          ? HeldTorqueLag(*options.controller)
          : 0.0);
  const Eigen::MatrixXd W = rows.leftCols(r);
  const Eigen::VectorXd tau = rows.col(r);
  const Eigen::Index N = W.rows() / n;
  result.samples = N;
  double factor = 0.0;
  for (const PreparedLog& s : prepared.segments) {
    factor += s.noise_variance_factor * static_cast<double>(s.kept.size());
  }
  result.noise_variance_factor = N > 0 ? factor / static_cast<double>(N) : 1.0;
  const double variance_factor = result.noise_variance_factor;
  // WLS: the start of IV and DIDIM, the weights of TLS.
  JointWeightedFit measured(n, r);
  measured.AddRows(W, tau);
  const JointWeightedSolution wls =
      measured.Solve(true, options.rank_tolerance, variance_factor);
  if (wls.termination_type != TerminationType::kConverged) {
    std::string names;
    for (int k = 0; k < r; ++k) {
      if (!wls.determined[k]) {
        names += (names.empty() ? "" : ", ") + result.base.combinations[k];
      }
    }
    internal::ThrowInputError(
        internal::StrCat("log: expected a log that excites every base "
                         "parameter, got one that leaves ",
                         names.empty() ? wls.message : names,
                         " undetermined"));
  }
  result.condition_number = wls.condition_number;
  const double dof = std::max(1.0, N - static_cast<double>(r) / n);
  Eigen::VectorXd beta = wls.x;
  Eigen::VectorXd beta_std = wls.covariance.diagonal().cwiseSqrt();
  Eigen::VectorXd sigma = wls.joint_sigma;
  const double tau_rms = std::sqrt(tau.squaredNorm() / std::max<double>(1, tau.size()));
  // Weights 1/sigma_j, sigma_j floored so that no joint outweighs another
  // by more than 1000 (and noise-free data get equal weights): extreme
  // weights make the iteration amplify round-off.
  auto weights = [&](const Eigen::VectorXd& s) {
    const double floor = std::max(1e-9 * tau_rms, 1e-3 * s.maxCoeff());
    return s.cwiseMax(floor + 1e-300).cwiseInverse().eval();
  };
  if (options.method == ClosedLoopMethod::kTls) {
    // The weighted [W tau] through its factor [R z; 0 rho], columns scaled
    // to unit norm so that the answer does not depend on units.
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(r + 1, r + 1);
    F.topLeftCorner(r, r) = wls.R;
    F.topRightCorner(r, 1) = wls.z;
    F(r, r) = std::sqrt(wls.weighted_rss);
    Eigen::VectorXd d = F.colwise().norm();
    for (Eigen::Index k = 0; k <= r; ++k) {
      if (!(d(k) > 0)) d(k) = 1.0;
    }
    const Eigen::MatrixXd Fs = F * d.cwiseInverse().asDiagonal();
    const DenseSvd svd = ComputeSvd(Fs, SvdVectors::kFullV);
    const Eigen::VectorXd v = svd.V.col(r);
    const double s_min = svd.singular_values(r);
    IDENT_THROW_UNLESS(std::abs(v(r)) > 1e-12,
                       "--method tls: the torque column is (nearly) "
                       "orthogonal to the smallest singular direction; no "
                       "TLS solution");
    const Eigen::VectorXd x_s = -v.head(r) / v(r);
    beta = x_s.cwiseProduct(d.head(r).cwiseInverse()) * d(r);
    // Cov(x_s) ~ sigma^2 (1 + |x_s|^2) (A^T A - s_min^2 I)^-1, sigma^2 =
    // s_min^2 / (rows - r): the first-order TLS covariance.
    const Eigen::MatrixXd As = Fs.leftCols(r);
    Eigen::MatrixXd normal = As.transpose() * As;
    normal.diagonal().array() -= s_min * s_min;
    const double rows_count = static_cast<double>(N) * n;
    const double s2 = s_min * s_min / std::max(1.0, rows_count - r);
    const Eigen::VectorXd scale = d.head(r).cwiseInverse() * d(r);
    const Eigen::MatrixXd cov_s = s2 * (1.0 + x_s.squaredNorm()) *
                                  normal.inverse();
    beta_std = (variance_factor * cov_s.diagonal())
                   .cwiseMax(0)
                   .cwiseSqrt()
                   .cwiseProduct(scale);
    result.iterations = 1;
    result.converged = beta.allFinite();
    result.std_source = "first-order TLS covariance (column-scaled)";
    sigma = (ResidualSquares(W, tau, beta, n) / dof).cwiseSqrt();
  } else {
    const ClosedLoopController& controller = *options.controller;
    // W_b at the states of the loop simulated with beta (false when the
    // simulation fails: parameters whose M(q) is not positive definite).
    std::string failure;
    auto simulated_rows = [&](const Eigen::VectorXd& b, Eigen::MatrixXd* Z) {
      JointLog sim;
      try {
        sim = SimulateLoop(model, result.base, b, controller);
      } catch (const InputError& e) {
        failure = std::string("the closed-loop simulation failed: ") + e.what();
        return false;
      }
      *Z = KeptBaseRows(
          model,
          result.base,
          prepared,
          [&](const PreparedLog& segment,
              Eigen::Index s,
              Eigen::VectorXd* q,
              Eigen::VectorXd* qd,
              Eigen::VectorXd* qdd) {
            InterpolateState(sim, segment.log.t(s) - t0, q, qd, qdd);
          },
          false);
      return true;
    };
    // The step in units of each parameter's std, floored at round-off
    // (noise-free data leave std ~ 0).
    auto moved = [](const Eigen::VectorXd& step, const Eigen::VectorXd& b,
                    const Eigen::VectorXd& sd) {
      const double size = b.cwiseAbs().maxCoeff();
      return (step.cwiseAbs().array() /
              (sd.array() + 1e-8 * (b.cwiseAbs().array() + 1e-6 * size) +
               1e-300))
          .maxCoeff();
    };
    // From the WLS estimate; when noise in W_b has biased it so far that
    // its M(q) is not positive definite, from the controller's model (the
    // a priori parameters DIDIM starts from).
    Eigen::MatrixXd Z;
    if (!simulated_rows(beta, &Z)) {
      const Eigen::VectorXd nominal =
          result.base.K * model.ToVector(controller.nominal);
      if (!simulated_rows(nominal, &Z)) {
        internal::ThrowInputError(internal::StrCat(
            "--method ", name, ": from the WLS estimate and from the ",
            "controller's model, ", failure));
      }
      beta = nominal;
      result.started_from_nominal = true;
      failure.clear();
    }
    if (options.method == ClosedLoopMethod::kIv) {
      result.std_source =
          "IV sandwich covariance (Z^T W)^-1 S (W^T Z)^-1 with S the "
          "Newey-West long-run covariance of the scores, per-joint weights";
      // The instruments need a model the loop can run, not the estimate
      // itself: an early estimate from poor instruments is noisy enough
      // on the Panda (1 run in 5) that its M(q) is not positive definite,
      // or so nearly singular that the loop diverges. Then the loop runs
      // with the point nearest to it on the way from the controller's
      // model (which runs) that runs too, the controller's model itself if
      // no such point does. The instruments stay free of the log's noise,
      // so the estimate stays consistent; near the solution the estimate
      // itself runs.
      const Eigen::VectorXd nominal =
          result.base.K * model.ToVector(controller.nominal);
      auto instruments = [&](const Estimate& e, Eigen::MatrixXd* Z_next) {
        if (simulated_rows(e.beta, Z_next)) return true;
        ++result.damped_instruments;
        for (double alpha = 0.5; alpha > 0.01; alpha *= 0.5) {
          if (simulated_rows(nominal + alpha * (e.beta - nominal), Z_next)) {
            failure.clear();
            return true;
          }
        }
        if (!simulated_rows(nominal, Z_next)) return false;
        failure.clear();
        return true;
      };
      for (int iteration = 1; iteration <= options.max_iterations;
           ++iteration) {
        const Estimate next =
            InstrumentalVariables(W, tau, Z, weights(sigma), n);
        IDENT_THROW_UNLESS(next.beta.allFinite(),
                           "--method iv: the estimate is not finite");
        const double step = moved(next.beta - beta, next.beta, next.std);
        beta = next.beta;
        sigma = (ResidualSquares(W, tau, beta, n) / dof).cwiseSqrt();
        result.iterations = iteration;
        if (step < options.step_tolerance) {
          result.converged = true;
          break;
        }
        if (!instruments(next, &Z)) break;
      }
      {
        const Eigen::VectorXd w = RowWeights(weights(sigma), W.rows());
        const Eigen::MatrixXd Zw = w.asDiagonal() * Z;
        beta_std = CorrelatedResidualStd(
            Zw,
            Zw.transpose() * (w.asDiagonal() * W),
            w.cwiseProduct(tau - W * beta),
            n,
            &result.residual_correlation_factor);
      }
    } else {
      // Gauss-Newton on the simulated torque Z(beta) beta with the
      // Jacobian Z(beta) (the states' sensitivity to beta neglected), the
      // step halved until the weighted output error falls.
      result.std_source =
          "least squares on the simulated-state regressor, Newey-West "
          "sandwich covariance, per-joint weights";
      auto cost = [&](const Eigen::MatrixXd& Zb, const Eigen::VectorXd& b,
                      const Eigen::VectorXd& w) {
        const Eigen::VectorXd ss = ResidualSquares(Zb, tau, b, n);
        return ss.dot(w.cwiseProduct(w));
      };
      sigma = (ResidualSquares(Z, tau, beta, n) / dof).cwiseSqrt();
      for (int iteration = 1; iteration <= options.max_iterations;
           ++iteration) {
        const Eigen::VectorXd w = weights(sigma);
        JointWeightedFit fit(n, r);
        fit.AddRows(Z, tau);
        const JointWeightedSolution s =
            fit.Solve(true, options.rank_tolerance, variance_factor);
        IDENT_THROW_UNLESS(s.termination_type == TerminationType::kConverged,
                           "--method didim: the simulated states do not "
                           "excite every base parameter (",
                           s.message,
                           ")");
        const Eigen::VectorXd sd = s.covariance.diagonal().cwiseSqrt();
        const Eigen::VectorXd full_step = s.x - beta;
        const double before = cost(Z, beta, w);
        double alpha = 1.0;
        Eigen::MatrixXd Z_trial;
        Eigen::VectorXd trial;
        bool accepted = false;
        for (int halving = 0; halving < 8; ++halving, alpha *= 0.5) {
          trial = beta + alpha * full_step;
          if (simulated_rows(trial, &Z_trial) &&
              cost(Z_trial, trial, w) <= before) {
            accepted = true;
            break;
          }
        }
        result.iterations = iteration;
        if (!accepted) {
          // No step lowers the output error: beta is its minimiser to
          // within the smallest step tried.
          result.converged = moved(alpha * full_step, beta, sd) <
                             options.step_tolerance * 100;
          break;
        }
        const double step = moved(alpha * full_step, trial, sd);
        beta = trial;
        Z = Z_trial;
        sigma = (ResidualSquares(Z, tau, beta, n) / dof).cwiseSqrt();
        if (step < options.step_tolerance) {
          result.converged = true;
          break;
        }
      }
      {
        const Eigen::VectorXd w = RowWeights(weights(sigma), Z.rows());
        const Eigen::MatrixXd Zw = w.asDiagonal() * Z;
        beta_std = CorrelatedResidualStd(Zw,
                                         Zw.transpose() * Zw,
                                         w.cwiseProduct(tau - Z * beta),
                                         n,
                                         &result.residual_correlation_factor);
      }
    }
    result.message =
        result.converged
            ? internal::StrCat("converged in ", result.iterations,
                               " iterations")
            : internal::StrCat("no convergence in ", result.iterations,
                               " iterations", failure.empty() ? "" : ": ",
                               failure);
    if (result.damped_instruments > 0) {
      result.message += internal::StrCat(
          " (", result.damped_instruments,
          result.damped_instruments == 1 ? " estimate" : " estimates",
          " the closed loop could not run with: instruments from the "
          "nearest point towards it from the controller's model that runs)");
    }
  }
  if (result.message.empty()) result.message = "converged";
  result.beta = beta;
  result.beta_std = beta_std;
  result.joint_sigma = sigma;
  const Eigen::VectorXd ss = ResidualSquares(W, tau, beta, n);
  result.residual_rms = (ss / std::max<double>(1, N)).cwiseSqrt();
  result.relative_error =
      tau.squaredNorm() > 0 ? std::sqrt(ss.sum() / tau.squaredNorm()) : 0.0;
  // Plots: up to 1000 evenly spaced kept samples.
  const Eigen::Index stride = std::max<Eigen::Index>(1, (N + 999) / 1000);
  const Eigen::Index shown = (N + stride - 1) / stride;
  result.plot_t.resize(shown);
  result.plot_measured.resize(shown, n);
  result.plot_predicted.resize(shown, n);
  std::vector<double> times;
  for (const PreparedLog& segment : prepared.segments) {
    for (const Eigen::Index s : segment.kept) times.push_back(segment.log.t(s));
  }
  for (Eigen::Index k = 0; k < shown; ++k) {
    const Eigen::Index s = k * stride;
    result.plot_t(k) = times[static_cast<size_t>(s)];
    result.plot_measured.row(k) = tau.segment(s * n, n).transpose();
    result.plot_predicted.row(k) =
        (W.middleRows(s * n, n) * beta).transpose();
  }
  return result;
}

}  // namespace ident
