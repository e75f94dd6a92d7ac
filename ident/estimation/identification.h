#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ident/estimation/base_parameters.h"
#include "ident/estimation/consistent_fit.h"
#include "ident/estimation/least_squares.h"
#include "ident/estimation/nonlinear_friction.h"
#include "ident/estimation/robust_fit.h"
#include "ident/logs/log_preparation.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

enum class EstimationMethod {
  kOls,  // ordinary least squares by QR
  kWls,  // weighted by the per-joint noise from the OLS residuals (Gautier)
  // Closed-loop estimators (IdentifyClosedLoop), reported in the same form.
  kTls,
  kIv,
  kDidim,
};

/// The name of a method as the report and the CLI spell it ("wls", "iv").
const char* EstimationMethodName(EstimationMethod method);

/// How an iterative estimator ended (closed-loop methods).
struct EstimatorSummary {
  int iterations = 0;
  bool converged = false;
  std::string message;
  std::string std_source;  // how the standard deviations were obtained
  double residual_correlation_factor = 1.0;
};

/// Which standard deviations of the linear estimate are reported: those
/// of white residuals (sigma^2 (W^T W)^-1, scaled for what filtering and
/// resampling correlate), those that account for the residuals'
/// correlation in time (batch means of the scores, a second pass over the
/// rows), or (kAuto) the second where the residuals are correlated.
enum class StdSource { kAuto, kWhite, kCorrelated };
const char* StdSourceName(StdSource source);

struct IdentificationOptions {
  EstimationMethod method = EstimationMethod::kWls;
  PreparationOptions preparation;
  BaseParametersOptions base;
  /// Samples per block of the streaming QR.
  int block_samples = 256;
  /// Relative singular value of the column-scaled W_b below which the log
  /// is reported as not exciting the base parameters.
  double rank_tolerance = 1e-8;
  /// Robust fitting (Ceres) from the OLS estimate, instead of `method`; the
  /// noise scale per joint is `robust_scale` (one value, one per joint) or,
  /// when empty, 1.4826 MAD of the OLS residuals. Needs the log in memory.
  RobustLoss loss = RobustLoss::kNone;
  Eigen::VectorXd robust_scale;
  /// Also fit physically consistent standard parameters (log-Cholesky, by
  /// Ceres) to the same weighted data, pulled towards the model's nominal
  /// parameters with consistent.prior_weight. Needs the log in memory.
  bool physically_consistent = false;
  ConsistentFitOptions consistent;
  /// Also fit per-joint Stribeck or sigmoid friction curves jointly with
  /// the other base parameters (Ceres, from the linear estimate), reported
  /// beside it. Needs the log in memory, without decimation.
  FrictionModel friction = FrictionModel::kLinear;
  StdSource std_source = StdSource::kAuto;
  /// The logs as messages name them (their paths); "log 1", "log 2", ...
  /// when empty.
  std::vector<std::string> log_names;
};

/// The physically consistent estimate beside the unconstrained one.
struct ConsistentSummary {
  bool converged = false;
  std::string message;
  DynamicParameters parameters;  // full standard parameters, every link valid
  Eigen::VectorXd beta;          // their base projection
  /// Block-bootstrap std of beta and of the standard parameters (empty
  /// without options.consistent.bootstrap).
  Eigen::VectorXd beta_std, standard_std;
  int bootstrap = 0;
  double relative_error = 0.0;  // |tau - W_b beta| / |tau|, unweighted
  bool all_links_valid = false;
  int iterations = 0;
};

/// What a robust fit did.
struct RobustSummary {
  RobustLoss loss = RobustLoss::kNone;
  double tuning = 0.0;    // c, in units of the scale
  Eigen::VectorXd scale;  // per joint [N m]
  Eigen::Index down_weighted = 0, rows = 0;
  int iterations = 0;
};

/// How one of the logs was prepared and how well the estimate explains it.
struct LogFigures {
  Eigen::Index samples = 0;      // used, after preparation
  Eigen::VectorXd residual_rms;  // per joint [N m]
  double relative_error = 0.0;   // |tau - W_b beta| / |tau| over this log
  /// Set for logs prepared in memory (not for streamed ones).
  bool prepared = false;
  ClockSummary clock;
  int segments = 1, dropped_segments = 0;
  Eigen::Index dropped_samples = 0;
  Eigen::Index reversal_samples = 0;  // left out at velocity reversals
  /// Samples dropped at each end of each segment, whether from the
  /// filters' transients (or --margin), and those transients.
  Eigen::Index margin = 0;
  bool margin_from_filters = false;
  EdgeTransients transients;
  /// Where samples were not fitted, and why (PreparedSegments).
  std::vector<DroppedSpan> dropped_spans;
  double t_first = 0.0, t_last = 0.0;
};

/// What the residuals of the linear estimate say of their correlation in
/// time (a second pass over the rows with the estimate).
struct ResidualCorrelation {
  /// Per joint: lag-1 autocorrelation, and the samples worth as much as
  /// independent ones (N gamma_0 / long-run variance).
  Eigen::VectorXd lag1, effective_samples;
  /// Per base parameter: the std from the long-run covariance of the
  /// scores (batch means over `batch` samples), and the white-noise one.
  Eigen::VectorXd beta_std, white_std;
  Eigen::Index batch = 0;
  /// Median over the parameters of (beta_std / white_std)^2.
  double variance_ratio = 1.0;
  /// Whether IdentificationResult::beta_std is beta_std (else white_std).
  bool used = false;
  /// Per joint (columns): the autocorrelation at lags 0, 1, ... samples of
  /// the used rows, and the histogram of tau - W_b beta in equal bins over
  /// +-histogram_sigmas joint_sigma, with the residuals below and above.
  Eigen::MatrixXd autocorrelation;
  Eigen::MatrixXi histogram;
  Eigen::VectorXi histogram_below, histogram_above;
  double histogram_sigmas = 0.0;
};

/// The outcome of identifying a log.
struct IdentificationResult {
  TerminationType termination_type = TerminationType::kConverged;
  std::string message;
  EstimationMethod method = EstimationMethod::kWls;
  BaseParameters base;
  /// Base parameter values and standard deviations (empty unless converged).
  Eigen::VectorXd beta, beta_std;
  /// Base parameters the log does not determine (kRankDeficient), by index.
  std::vector<int> undetermined;
  Eigen::Index samples = 0;  // samples used (after preparation)
  /// Condition number of W_b with unit-norm columns (of the weighted W_b
  /// for WLS).
  double condition_number = 0.0;
  Eigen::VectorXd joint_sigma;   // noise per joint from the OLS residuals
  /// Per joint, the white noise the logs' own torques show against their
  /// neighbours (LogChecks::TorqueNoise, pooled over the logs): residuals
  /// far above it are model error, not noise.
  Eigen::VectorXd log_torque_noise;
  /// Set unless StdSource::kWhite (and for the linear estimate only).
  std::optional<ResidualCorrelation> correlation;
  /// Scale applied to sigma^2 (W^T W)^-1 for rows correlated by filtering
  /// or resampling (1 for rows as logged).
  double noise_variance_factor = 1.0;
  Eigen::VectorXd residual_rms;  // per joint [N m], of the final estimate
  double relative_error = 0.0;   // |tau - W_b beta| / |tau|
  /// Per log, in the order given.
  std::vector<LogFigures> logs;
  /// Up to 1000 evenly spaced used samples, for plots: time, measured and
  /// predicted torque (rows: samples, columns: joints).
  Eigen::VectorXd plot_t;
  Eigen::MatrixXd plot_measured, plot_predicted;
  /// Set when options.loss is not kNone.
  std::optional<RobustSummary> robust;
  /// Set when options.physically_consistent.
  std::optional<ConsistentSummary> consistent;
  /// Set when options.friction is not kLinear.
  std::optional<FrictionFit> friction;
  /// Set for the closed-loop methods (TLS, IV, DIDIM).
  std::optional<EstimatorSummary> estimator;
  FrictionModel friction_model = FrictionModel::kLinear;
};

/// Base parameters of `model` from a log: prepares it, builds the base
/// regressor block by block and estimates beta by OLS or WLS.
/// A log passed as an rvalue is prepared in place, not copied.
/// @throws InputError when the log lacks torques or preparation fails.
IdentificationResult Identify(const RobotModel& model,
                              JointLog log,
                              const IdentificationOptions& options);

/// One estimate from several logs (experiments): each is prepared on its
/// own and their rows are stacked; the result has figures per log.
IdentificationResult Identify(const RobotModel& model,
                              std::vector<JointLog> logs,
                              const IdentificationOptions& options);

/// Whether a log can be identified straight from its file (no filtering,
/// derivation, decimation or margin, no robust or consistent fit: those
/// need the whole log).
bool CanStream(const IdentificationOptions& options);

/// Called with the number of samples read so far.
using ProgressCallback = std::function<void(Eigen::Index samples)>;

/// Identify, reading the log file block by block: memory does not grow with
/// the log. Gives the same estimate as Identify on the same samples.
/// @pre CanStream(options); the log has qd, qdd and tau.
IdentificationResult IdentifyStreaming(const RobotModel& model,
                                       const std::string& path,
                                       const LogFormat& format,
                                       const IdentificationOptions& options,
                                       const ProgressCallback& progress = {});
/// The same over several log files, stacked.
IdentificationResult IdentifyStreaming(const RobotModel& model,
                                       const std::vector<std::string>& paths,
                                       const LogFormat& format,
                                       const IdentificationOptions& options,
                                       const ProgressCallback& progress = {});

/// Prediction errors of an estimate on another log.
struct ValidationResult {
  Eigen::Index samples = 0;
  Eigen::VectorXd residual_rms;  // per joint
  double relative_error = 0.0;
  /// Up to 1000 evenly spaced samples: time, measured and predicted torque.
  Eigen::VectorXd plot_t;
  Eigen::MatrixXd plot_measured, plot_predicted;
};
ValidationResult Validate(const RobotModel& model,
                          const IdentificationResult& estimate,
                          const JointLog& log,
                          const PreparationOptions& preparation);

}  // namespace ident
