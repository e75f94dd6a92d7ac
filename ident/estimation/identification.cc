#include "ident/estimation/identification.h"

#include <Eigen/QR>
#include <cmath>
#include <memory>
#include <random>
#include <utility>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/internal/block_sources.h"
#include "ident/estimation/internal/correlated_std.h"
#include "ident/estimation/internal/joint_factors.h"
#include "ident/estimation/internal/two_lane_fold.h"
#include "ident/logs/internal/computed_signal_filter.h"
#include "ident/support/error.h"

namespace ident {
namespace {

// The most resamples of --bootstrap.
constexpr int kMaxBootstrap = 100000;


using internal::ActiveColumns;
using internal::BlockSource;
using internal::FoldBlock;
using internal::JointFactors;
using internal::PackedRows;
using internal::RowBlock;
using internal::PlotSamples;
using internal::PreparedBlocks;
using internal::RowSource;
using internal::SampleRegressor;
using internal::StreamedBlocks;
using internal::StreamedRows;

// Sources of the same rows in the same order, for a second pass (the
// callable owns them).
using RowSources = std::function<std::vector<RowSource*>()>;

// Samples a block of the streamed second pass (a thread reads each).
constexpr int kSecondPassBlock = 1024;

// Above this median ratio of variances the residuals count as correlated.
constexpr double kCorrelatedVarianceRatio = 1.5;

// The residuals' correlation from a second pass, and the std it gives.
ResidualCorrelation CorrelationOfResiduals(const RowSources& rows_again,
                                           const LeastSquaresSolution& fit,
                                           const Eigen::VectorXd& weight,
                                           const Eigen::VectorXd& white_std,
                                           const Eigen::VectorXd& joint_sigma,
                                           StdSource source,
                                           int n) {
  const internal::CorrelatedStd c = internal::EstimateCorrelatedStd(
      rows_again(), fit.x, weight, fit.inverse_normal_matrix, joint_sigma, n);
  ResidualCorrelation out;
  out.lag1 = c.lag1;
  out.autocorrelation = c.autocorrelation;
  out.histogram = c.histogram;
  out.histogram_below = c.below;
  out.histogram_above = c.above;
  out.histogram_sigmas = internal::kHistogramSigmas;
  out.effective_samples = c.effective_samples;
  out.beta_std = c.beta_std;
  out.white_std = white_std;
  out.batch = c.batch;
  std::vector<double> ratios;
  for (Eigen::Index k = 0; k < white_std.size(); ++k) {
    if (white_std(k) > 0) {
      ratios.push_back(std::pow(c.beta_std(k) / white_std(k), 2));
    }
  }
  if (!ratios.empty()) {
    std::nth_element(
        ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    out.variance_ratio = ratios[ratios.size() / 2];
  }
  out.used = source == StdSource::kCorrelated ||
             (source == StdSource::kAuto &&
              out.variance_ratio > kCorrelatedVarianceRatio);
  return out;
}


// The estimate from the joint factors of every log.
LeastSquaresSolution SolveFactors(const std::vector<JointFactors>& logs,
                                  int r,
                                  const Eigen::VectorXd& weight,
                                  double tolerance) {
  StreamingLeastSquares all(r);
  for (const JointFactors& f : logs) f.AddTo(weight, &all);
  return all.Solve(tolerance);
}

// One pass over the rows of every log (a source each), then the estimates
// from the joint factors, and the figures of each log.
IdentificationResult Estimate(const std::vector<BlockSource*>& sources,
                              const RobotModel& model,
                              const BaseParameters& base,
                              const IdentificationOptions& options,
                              PlotSamples* plot,
                              const ProgressCallback& progress = {},
                              const RowSources& rows_again = {}) {
  const int n = model.num_joints();
  IdentificationResult result;
  result.method = options.method;
  result.base = base;
  const int r = result.base.rank;
  const std::vector<std::vector<int>> active = ActiveColumns(model, base);
  std::vector<JointFactors> logs;
  Eigen::Index samples = 0;
  Eigen::VectorXd tau_squared = Eigen::VectorXd::Zero(n);
  double factor_sum = 0.0;
  // Builds the rows of the plot's samples, on the reading thread.
  SampleRegressor plot_regressor(model, base);
  for (BlockSource* source : sources) {
    logs.emplace_back(base, active);
    const PackedRows& layout = logs.back().layout();
    const auto offer = [&](const FoldBlock& block, Eigen::Index first) {
      plot->Offer(block, samples + first, &plot_regressor, layout);
    };
    std::function<void(Eigen::Index)> folded;
    if (progress) folded = [&](Eigen::Index s) { progress(samples + s); };
    internal::FoldInTwoLanes(
        source, model, base, offer, folded, &logs.back());
    samples += logs.back().samples();
    tau_squared += logs.back().tau_squared();
    factor_sum += source->noise_variance_factor() *
                  static_cast<double>(logs.back().samples());
  }
  result.noise_variance_factor =
      samples > 0 ? factor_sum / static_cast<double>(samples) : 1.0;
  result.samples = samples;
  for (const JointFactors& f : logs) {
    result.logs.emplace_back();
    result.logs.back().samples = f.samples();
  }
  // Records a solve; false when it did not converge (the result says why).
  auto usable = [&result](const LeastSquaresSolution& solution) {
    result.condition_number = solution.condition_number;
    if (solution.termination_type == TerminationType::kConverged) return true;
    result.termination_type = solution.termination_type;
    result.undetermined = solution.undetermined;
    result.message = solution.message;
    return false;
  };
  auto residual_squares = [&logs, n](const Eigen::VectorXd& beta) {
    Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
    for (const JointFactors& f : logs) ss += f.ResidualSquares(beta);
    return ss;
  };
  LeastSquaresSolution solution = SolveFactors(
      logs, r, Eigen::VectorXd::Ones(n), options.rank_tolerance);
  if (!usable(solution)) return result;
  // Per-joint noise from the OLS residuals: sigma_j^2 = |rho_j|^2 / (N - r/n)
  // for white noise; filtered noise loses more (CorrelatedResidualDof).
  const double factor = result.noise_variance_factor;
  const double dof = CorrelatedResidualDof(
      static_cast<double>(result.samples), static_cast<double>(r) / n, factor);
  result.joint_sigma = (residual_squares(solution.x) / dof).cwiseSqrt();
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(n);
  if (options.method == EstimationMethod::kWls) {
    // An exact fit (noise-free data) leaves sigma_j = 0: floor it at the
    // round-off of the torques so that the weights stay finite.
    const double tau_rms =
        std::sqrt(tau_squared.sum() / (result.samples * n));
    const Eigen::VectorXd floor =
        Eigen::VectorXd::Constant(n, 1e-14 * tau_rms + 1e-300);
    weight = result.joint_sigma.cwiseMax(floor).cwiseInverse();
    solution = SolveFactors(logs, r, weight, options.rank_tolerance);
    if (!usable(solution)) return result;
  }
  result.beta = solution.x;
  // Covariance sigma^2 (W^T W)^-1 of the (weighted) problem, scaled for
  // the correlation that filtering or interpolation put between rows.
  const double residual_variance =
      solution.residual_sum_of_squares /
      CorrelatedResidualDof(static_cast<double>(result.samples) * n, r, factor);
  result.beta_std = (factor * residual_variance *
                     solution.inverse_normal_matrix.diagonal())
                        .cwiseSqrt();
  if (options.std_source != StdSource::kWhite && rows_again) {
    result.correlation = CorrelationOfResiduals(rows_again,
                                                solution,
                                                weight,
                                                result.beta_std,
                                                result.joint_sigma,
                                                options.std_source,
                                                n);
    if (result.correlation->used) {
      result.beta_std = result.correlation->beta_std;
    }
  }
  const ResidualFigures figures = FiguresFromResidualSquares(
      residual_squares(result.beta), tau_squared.sum(), result.samples);
  result.residual_rms = figures.rms;
  result.relative_error = figures.relative_error;
  for (size_t i = 0; i < logs.size(); ++i) {
    const JointFactors& f = logs[i];
    const ResidualFigures own = FiguresFromResidualSquares(
        f.ResidualSquares(result.beta), f.tau_squared().sum(), f.samples());
    result.logs[i].residual_rms = own.rms;
    result.logs[i].relative_error = own.relative_error;
  }
  result.message = "converged";
  plot->Fill(result.beta, &result);
  return result;
}

// The consistent fit on the same weighting as the linear estimate: W and
// tau reduced by QR to R beta - z.
ConsistentSummary FitConsistentlyToRows(const RobotModel& model,
                                        const BaseParameters& base,
                                        const Eigen::MatrixXd& W,
                                        const Eigen::VectorXd& tau,
                                        const IdentificationResult& linear,
                                        const IdentificationOptions& options) {
  const int n = model.num_joints();
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(n);
  if (linear.method == EstimationMethod::kWls) {
    const double floor = 1e-14 * std::max(1.0, tau.cwiseAbs().maxCoeff());
    weight = linear.joint_sigma.cwiseMax(floor).cwiseInverse();
  }
  const Eigen::Index samples = W.rows() / n;
  // The fit of the (weighted) rows of the given samples, through the QR
  // reduction R beta - z.
  auto fit_samples = [&](const std::vector<Eigen::Index>& rows_of,
                         const std::optional<DynamicParameters>& start) {
    Eigen::MatrixXd Ww(rows_of.size() * n, W.cols());
    Eigen::VectorXd tw(rows_of.size() * n);
    for (size_t s = 0; s < rows_of.size(); ++s) {
      for (int j = 0; j < n; ++j) {
        Ww.row(s * n + j) = weight(j) * W.row(rows_of[s] * n + j);
        tw(s * n + j) = weight(j) * tau(rows_of[s] * n + j);
      }
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Ww);
    const Eigen::Index r = W.cols();
    const Eigen::MatrixXd R =
        qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
    const Eigen::VectorXd z = (qr.householderQ().transpose() * tw).head(r);
    return FitConsistently(
        model, base, R, z, start, model.parameters(), options.consistent);
  };
  std::vector<Eigen::Index> all(samples);
  for (Eigen::Index s = 0; s < samples; ++s) all[s] = s;
  const ConsistentFit fit = fit_samples(all, model.parameters());
  ConsistentSummary summary;
  summary.converged = fit.converged;
  summary.message = fit.message;
  summary.parameters = fit.parameters;
  summary.beta = fit.beta;
  summary.iterations = fit.iterations;
  const double tau_norm = tau.norm();
  summary.relative_error =
      tau_norm > 0 ? (tau - W * fit.beta).norm() / tau_norm : 0.0;
  summary.all_links_valid = true;
  for (int i = 0; i < n; ++i) {
    summary.all_links_valid &= IsPhysicallyValid(
        Eigen::Matrix<double, 10, 1>(fit.parameters.links.col(i)), 1e-9);
  }
  // Block bootstrap: refits on blocks of samples drawn with replacement
  // (blocks keep the noise's correlation in time), from the fit itself.
  const ConsistentFitOptions& c = options.consistent;
  if (c.bootstrap > 1 && fit.converged) {
    const Eigen::Index block = std::max(1, c.bootstrap_block);
    const Eigen::Index blocks = std::max<Eigen::Index>(1, samples / block);
    std::mt19937 rng(c.bootstrap_seed);
    std::uniform_int_distribution<Eigen::Index> pick(0, blocks - 1);
    Eigen::MatrixXd betas(base.rank, c.bootstrap);
    Eigen::MatrixXd standards(model.num_parameters(), c.bootstrap);
    for (int b = 0; b < c.bootstrap; ++b) {
      std::vector<Eigen::Index> rows_of;
      for (Eigen::Index k = 0; k < blocks; ++k) {
        const Eigen::Index first = pick(rng) * block;
        for (Eigen::Index s = first; s < std::min(first + block, samples);
             ++s) {
          rows_of.push_back(s);
        }
      }
      const ConsistentFit again = fit_samples(rows_of, fit.parameters);
      betas.col(b) = again.beta;
      standards.col(b) = model.ToVector(again.parameters);
    }
    auto spread = [](const Eigen::MatrixXd& x) {
      const Eigen::VectorXd mean = x.rowwise().mean();
      return ((x.colwise() - mean).rowwise().squaredNorm() /
              std::max<Eigen::Index>(1, x.cols() - 1))
          .cwiseSqrt()
          .eval();
    };
    summary.beta_std = spread(betas);
    summary.standard_std = spread(standards);
    summary.bootstrap = c.bootstrap;
  }
  return summary;
}

// The name of log i in messages.
std::string LogName(const IdentificationOptions& options, size_t i) {
  return i < options.log_names.size() ? options.log_names[i]
                                      : "log " + std::to_string(i + 1);
}

// The torque noise of every log's checks, pooled by samples, each log's
// variance scaled by `gains` (what its filters leave of white noise; none:
// 1).
Eigen::VectorXd PooledTorqueNoise(const std::vector<const LogChecks*>& checks,
                                  int n,
                                  const std::vector<double>& gains = {}) {
  Eigen::VectorXd variance = Eigen::VectorXd::Zero(n);
  double samples = 0.0;
  for (size_t i = 0; i < checks.size(); ++i) {
    const LogChecks* c = checks[i];
    const double weight = static_cast<double>(c->samples());
    const double gain = i < gains.size() ? gains[i] : 1.0;
    variance += weight * gain * c->TorqueNoise().array().square().matrix();
    samples += weight;
  }
  return samples > 0 ? (variance / samples).cwiseSqrt().eval() : variance;
}

}  // namespace

const char* StdSourceName(StdSource source) {
  switch (source) {
    case StdSource::kAuto: return "auto";
    case StdSource::kWhite: return "white";
    case StdSource::kCorrelated: return "correlated";
  }
  return "?";
}

const char* EstimationMethodName(EstimationMethod method) {
  switch (method) {
    case EstimationMethod::kOls: return "ols";
    case EstimationMethod::kWls: return "wls";
    case EstimationMethod::kTls: return "tls";
    case EstimationMethod::kIv: return "iv";
    case EstimationMethod::kDidim: return "didim";
  }
  return "?";
}

IdentificationResult Identify(const RobotModel& model,
                              JointLog log,
                              const IdentificationOptions& options) {
  std::vector<JointLog> logs;
  logs.push_back(std::move(log));
  return Identify(model, std::move(logs), options);
}

IdentificationResult Identify(const RobotModel& model,
                              std::vector<JointLog> logs,
                              const IdentificationOptions& options) {
  IDENT_THROW_UNLESS(!logs.empty(), "identify: expected a log, got none");
  // Units and repeats checked on the logs as given, before anything is
  // derived from them.
  std::vector<LogChecks> checks;
  checks.reserve(logs.size());
  std::vector<const LogChecks*> checked;
  for (size_t i = 0; i < logs.size(); ++i) {
    IDENT_THROW_UNLESS(logs[i].has_torque,
                       LogName(options, i),
                       ": expected torque columns tau1..tau",
                       model.num_joints(),
                       ", got none");
    checks.emplace_back(model, LogName(options, i));
    checks.back().Add(logs[i]);
    checks.back().Finish(!options.preparation.derive_rates);
    checked.push_back(&checks.back());
  }
  RefuseRepeatedLogs(checked);
  std::vector<PreparedSegments> prepared;
  std::vector<double> gains;
  for (size_t i = 0; i < logs.size(); ++i) {
    try {
      prepared.push_back(
          PrepareSegments(std::move(logs[i]), options.preparation));
    } catch (const InputError& e) {
      // Named by the log it is about.
      const std::string message = e.what();
      throw InputError(LogName(options, i) + ": " +
                       (message.rfind("log: ", 0) == 0 ? message.substr(5)
                                                       : message));
    }
    double gain = 0.0;
    for (const PreparedLog& segment : prepared.back().segments) {
      gain += segment.white_noise_gain * segment.kept.size();
    }
    gains.push_back(gain / std::max<Eigen::Index>(1, prepared.back().num_kept()));
  }
  const Eigen::VectorXd log_torque_noise =
      PooledTorqueNoise(checked, model.num_joints(), gains);

  const BaseParameters base = ComputeBaseParameters(model, options.base);
  // One row source per log, fresh for each pass.
  auto sources = [&] {
    std::vector<std::unique_ptr<PreparedBlocks>> rows;
    for (const PreparedSegments& p : prepared) {
      rows.push_back(std::make_unique<PreparedBlocks>(
          model, base, p, options.block_samples));
    }
    return rows;
  };
  auto pointers = [](const std::vector<std::unique_ptr<PreparedBlocks>>& rows) {
    std::vector<RowSource*> out;
    for (const auto& r : rows) out.push_back(r.get());
    return out;
  };
  // What preparation did to each log, beside its figures.
  auto with_preparation = [&](IdentificationResult result) {
    result.log_torque_noise = log_torque_noise;
    for (size_t i = 0; i < result.logs.size(); ++i) {
      LogFigures& log = result.logs[i];
      log.prepared = true;
      log.clock = prepared[i].clock;
      log.segments = static_cast<int>(prepared[i].segments.size());
      log.dropped_segments = prepared[i].dropped_segments;
      log.dropped_samples = prepared[i].dropped_samples;
      log.reversal_samples = prepared[i].reversal_samples;
      log.margin = prepared[i].margin;
      log.margin_from_filters = prepared[i].margin_from_filters;
      log.transients = prepared[i].transients;
      log.dropped_spans = prepared[i].dropped_spans;
      log.t_first = prepared[i].t_first;
      log.t_last = prepared[i].t_last;
    }
    return result;
  };
  PlotSamples plot;
  const auto first_pass = sources();
  std::vector<BlockSource*> first;
  for (const auto& blocks : first_pass) first.push_back(blocks.get());
  if (options.loss == RobustLoss::kNone && !options.physically_consistent &&
      options.friction == FrictionModel::kLinear) {
    // The first pass's sources again: a single segment's filtered rows are
    // not filtered (nor held) twice.
    const RowSources rows_again = [&] {
      std::vector<RowSource*> rows;
      for (const auto& blocks : first_pass) {
        blocks->Rewind();
        rows.push_back(blocks.get());
      }
      return rows;
    };
    return with_preparation(
        Estimate(first, model, base, options, &plot, {}, rows_again));
  }
  // Robust: from the OLS estimate (which also checks the rank), over the
  // whole W_b and tau.
  IdentificationOptions linear = options;
  if (options.loss != RobustLoss::kNone) linear.method = EstimationMethod::kOls;
  IdentificationResult result =
      with_preparation(Estimate(first, model, base, linear, &plot));
  if (result.termination_type != TerminationType::kConverged) return result;
  const int n = model.num_joints(), r = base.rank;
  Eigen::MatrixXd W(result.samples * n, r);
  Eigen::VectorXd tau(result.samples * n);
  {
    RowBlock A;
    Eigen::VectorXd b, t;
    Eigen::Index row = 0;
    const auto second_pass = sources();
    for (RowSource* again : pointers(second_pass)) {
      while (again->Next(&A, &b, &t)) {
        W.middleRows(row, A.rows()) = A;
        tau.segment(row, b.size()) = b;
        row += A.rows();
      }
    }
  }
  if (options.friction != FrictionModel::kLinear) {
    IDENT_THROW_UNLESS(options.preparation.decimation == 1,
                       "friction model: expected no decimation (the curves "
                       "are fitted on the samples as logged), got ",
                       options.preparation.decimation);
    Eigen::MatrixXd qd(result.samples, n);
    Eigen::Index row = 0;
    for (const PreparedSegments& p : prepared) {
      for (const PreparedLog& segment : p.segments) {
        for (const Eigen::Index k : segment.kept) {
          qd.row(row++) = segment.log.qd.row(k);
        }
      }
    }
    const double floor = 1e-12 * std::max(1.0, tau.cwiseAbs().maxCoeff());
    result.friction = FitNonlinearFriction(model,
                                           base,
                                           W,
                                           tau,
                                           qd,
                                           result.beta,
                                           result.joint_sigma.cwiseMax(floor),
                                           options.friction);
    result.friction_model = options.friction;
  }
  if (options.physically_consistent && options.consistent.bootstrap > 1) {
    // Each resample is a whole consistent fit (tens of ms to seconds):
    // past this count the run would not end in a working day, and its
    // (rank + parameters) x count estimates would not fit in memory first.
    IDENT_THROW_UNLESS(options.consistent.bootstrap <= kMaxBootstrap,
                       "--bootstrap: expected at most ", kMaxBootstrap,
                       " resamples (each one a consistent fit), got ",
                       options.consistent.bootstrap);
    const Eigen::Index samples = result.samples;
    const Eigen::Index block = std::max(1, options.consistent.bootstrap_block);
    // One block holding (nearly) the whole log resamples it unchanged: the
    // spread would be 0, not an uncertainty.
    IDENT_THROW_UNLESS(2 * block <= samples,
                       "--bootstrap-block: expected at most half of the ",
                       samples,
                       " samples used (",
                       samples / 2,
                       "), got ",
                       block);
  }
  if (options.physically_consistent) {
    result.consistent =
        FitConsistentlyToRows(model, base, W, tau, result, options);
  }
  if (options.loss == RobustLoss::kNone) return result;
  Eigen::VectorXd scale = options.robust_scale;
  if (scale.size() == 1) scale = Eigen::VectorXd::Constant(n, scale(0));
  IDENT_THROW_UNLESS(scale.size() == 0 || scale.size() == n,
                     "robust scale: expected 1 or ",
                     n,
                     " values, got ",
                     scale.size());
  IDENT_THROW_UNLESS((scale.array() > 0).all(),
                     "robust scale: expected positive values");
  const RobustFit fit =
      FitRobustly(W, tau, n, result.beta, options.loss, scale);
  if (!fit.converged) {
    result.termination_type = TerminationType::kNonFinite;
    result.message = std::string(RobustLossName(options.loss)) +
                     " fit did not converge: " + fit.message;
    return result;
  }
  result.beta = fit.beta;
  result.beta_std = fit.beta_std;
  // The figures of the robust estimate, overall and per log.
  auto figures_of_rows = [&](Eigen::Index first_row, Eigen::Index rows) {
    Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
    const auto t = tau.segment(first_row, rows);
    AddResidualSquares(t - W.middleRows(first_row, rows) * result.beta, &ss);
    return FiguresFromResidualSquares(ss, t.squaredNorm(), rows / n);
  };
  const ResidualFigures figures = figures_of_rows(0, tau.size());
  result.residual_rms = figures.rms;
  result.relative_error = figures.relative_error;
  Eigen::Index first_row = 0;
  for (LogFigures& log : result.logs) {
    const ResidualFigures own = figures_of_rows(first_row, log.samples * n);
    log.residual_rms = own.rms;
    log.relative_error = own.relative_error;
    first_row += log.samples * n;
  }
  result.robust = RobustSummary{options.loss,
                                RobustLossTuning(options.loss),
                                fit.scale,
                                fit.down_weighted,
                                fit.rows,
                                fit.iterations};
  result.message = "converged";
  plot.Fill(result.beta, &result);
  return result;
}

bool CanStream(const IdentificationOptions& options) {
  const PreparationOptions& p = options.preparation;
  return p.cutoff_hz == 0 && !p.derive_rates && p.decimation == 1 &&
         p.margin <= 0 && p.torque_cutoff_hz == 0 &&
         p.resampling.rate_hz == 0 && options.loss == RobustLoss::kNone &&
         !options.physically_consistent &&
         options.friction == FrictionModel::kLinear;
}

IdentificationResult IdentifyStreaming(const RobotModel& model,
                                       const std::string& path,
                                       const LogFormat& format,
                                       const IdentificationOptions& options,
                                       const ProgressCallback& progress) {
  return IdentifyStreaming(
      model, std::vector<std::string>{path}, format, options, progress);
}

IdentificationResult IdentifyStreaming(const RobotModel& model,
                                       const std::vector<std::string>& paths,
                                       const LogFormat& format,
                                       const IdentificationOptions& options,
                                       const ProgressCallback& progress) {
  IDENT_THROW_UNLESS(CanStream(options),
                     "streaming identification: expected "
                     "no filtering, derivation, resampling, decimation or "
                     "margin");
  IDENT_THROW_UNLESS(!paths.empty(), "identify: expected a log, got none");
  std::vector<std::unique_ptr<LogReader>> readers;
  for (const std::string& path : paths) {
    readers.push_back(std::make_unique<LogReader>(path, model, format));
    const LogReader& reader = *readers.back();
    IDENT_THROW_UNLESS(reader.has_velocity() && reader.has_acceleration(),
                       path,
                       ": expected qd and qdd columns to stream (or prepare "
                       "the log in memory to derive them)");
    IDENT_THROW_UNLESS(reader.has_torque(), path, ": expected torque columns");
  }
  const BaseParameters base = ComputeBaseParameters(model, options.base);
  std::vector<std::unique_ptr<StreamedBlocks>> streamed;
  std::vector<BlockSource*> pointers;
  std::vector<std::unique_ptr<LogChecks>> checks;
  std::vector<const LogChecks*> checked;
  for (size_t i = 0; i < readers.size(); ++i) {
    checks.push_back(std::make_unique<LogChecks>(model, paths[i]));
    checked.push_back(checks.back().get());
    streamed.push_back(
        std::make_unique<StreamedBlocks>(readers[i].get(),
                                         checks.back().get(),
                                         options.preparation.min_speed,
                                         options.block_samples));
    pointers.push_back(streamed.back().get());
  }
  std::vector<std::unique_ptr<StreamedRows>> read_again;
  const RowSources rows_again = [&] {
    std::vector<RowSource*> rows;
    for (const std::string& path : paths) {
      read_again.push_back(std::make_unique<StreamedRows>(model,
                                                    base,
                                                    path,
                                                    format,
                                                    options.preparation.min_speed,
                                                    kSecondPassBlock));
      rows.push_back(read_again.back().get());
    }
    return rows;
  };
  PlotSamples plot;
  IdentificationResult result = Estimate(
      pointers, model, base, options, &plot, progress, rows_again);
  for (const auto& c : checks) c->Finish();
  RefuseRepeatedLogs(checked);
  result.log_torque_noise = PooledTorqueNoise(checked, model.num_joints());
  // Each log's clock as recorded (fitted as logged, whatever it was).
  for (size_t i = 0; i < result.logs.size() && i < checks.size(); ++i) {
    const StreamingClock& clock = checks[i]->clock();
    result.logs[i].clock =
        clock.Summary(options.preparation.resampling.max_gap_steps);
    result.logs[i].t_first = clock.first();
    result.logs[i].t_last = clock.last();
  }
  for (size_t i = 0; i < result.logs.size(); ++i) {
    IDENT_THROW_UNLESS(result.logs[i].samples > 0,
                       paths[i],
                       ": expected samples, got none (none in the log, or none "
                       "left after the filter margins, --margin, --decimate "
                       "and --min-speed)");
  }
  return result;
}

constexpr Eigen::Index kValidationPlotSamples = 1000;

ValidationResult Validate(const RobotModel& model,
                          const IdentificationResult& estimate,
                          const JointLog& log,
                          const PreparationOptions& preparation) {
  IDENT_THROW_UNLESS(estimate.termination_type == TerminationType::kConverged,
                     "validation: expected a converged estimate");
  IDENT_THROW_UNLESS(log.has_torque, "validation log: expected torque columns");
  const PreparedSegments prepared = PrepareSegments(log, preparation);
  PreparedBlocks rows(model, estimate.base, prepared, 4096);
  const int n = model.num_joints();
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
  double tau_squared = 0.0;
  RowBlock A;
  Eigen::VectorXd b, t;
  // Up to kValidationPlotSamples evenly spaced samples for the plots.
  const Eigen::Index stride = std::max<Eigen::Index>(
      1, (prepared.num_kept() + kValidationPlotSamples - 1) /
             kValidationPlotSamples);
  std::vector<double> plot_t;
  std::vector<Eigen::VectorXd> measured, predicted;
  Eigen::Index sample = 0;
  while (rows.Next(&A, &b, &t)) {
    const Eigen::VectorXd prediction = A * estimate.beta;
    AddResidualSquares(b - prediction, &ss);
    tau_squared += b.squaredNorm();
    for (Eigen::Index c = 0; c < t.size(); ++c, ++sample) {
      if (sample % stride != 0) continue;
      plot_t.push_back(t(c));
      measured.push_back(b.segment(c * n, n));
      predicted.push_back(prediction.segment(c * n, n));
    }
  }
  ValidationResult v;
  v.plot_t = Eigen::Map<const Eigen::VectorXd>(plot_t.data(), plot_t.size());
  v.plot_measured.resize(plot_t.size(), n);
  v.plot_predicted.resize(plot_t.size(), n);
  for (size_t k = 0; k < plot_t.size(); ++k) {
    v.plot_measured.row(k) = measured[k].transpose();
    v.plot_predicted.row(k) = predicted[k].transpose();
  }
  v.samples = prepared.num_kept();
  const ResidualFigures figures =
      FiguresFromResidualSquares(ss, tau_squared, v.samples);
  v.residual_rms = figures.rms;
  v.relative_error = figures.relative_error;
  return v;
}

}  // namespace ident
