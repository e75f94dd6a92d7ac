#include "ident/identification.h"

#include <cmath>

#include "ident/error.h"
#include "ident/regressor.h"

namespace ident {
namespace {

// Serves the rows of the base regressor W_b and the torques of a prepared
// log, block by block and sample-major (row s*n + j is joint j of sample
// s). Without decimation W_b is built per block, so memory stays bounded;
// with decimation the same low-pass runs over tau and the full-rate W_b
// (parallel filtering) before the kept rows are taken, in memory.
class BaseRows {
 public:
  BaseRows(const RobotModel& model,
           const BaseParameters& base,
           const PreparedLog& prepared,
           int block_samples)
      : model_(model),
        base_(base),
        prepared_(prepared),
        block_(std::max(1, block_samples)),
        ws_(model),
        Y_(model.num_joints(), model.num_parameters()) {
    if (prepared.decimation_filter) {
      const JointLog& log = prepared.log;
      const Eigen::MatrixXd W =
          ObservationMatrix(model, log.q, log.qd, log.qdd);
      filtered_W_b_ =
          ParallelFilterAndSelect(prepared, n(), BaseRegressor(base, W));
      Eigen::MatrixXd tau(log.tau.size(), 1);
      for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
        tau.middleRows(s * n(), n()) = log.tau.row(s).transpose();
      }
      filtered_tau_ = ParallelFilterAndSelect(prepared, n(), tau);
    }
  }

  int n() const { return model_.num_joints(); }
  void Reset() { next_ = 0; }

  // The next block; false at the end.
  bool Next(Eigen::MatrixXd* A, Eigen::VectorXd* b) {
    const Eigen::Index total = static_cast<Eigen::Index>(prepared_.kept.size());
    if (next_ >= total) return false;
    const Eigen::Index count = std::min<Eigen::Index>(block_, total - next_);
    const int r = base_.rank;
    A->resize(count * n(), r);
    b->resize(count * n());
    if (prepared_.decimation_filter) {
      *A = filtered_W_b_.middleRows(next_ * n(), count * n());
      *b = filtered_tau_.middleRows(next_ * n(), count * n());
    } else {
      const JointLog& log = prepared_.log;
      for (Eigen::Index c = 0; c < count; ++c) {
        const Eigen::Index s = prepared_.kept[next_ + c];
        ComputeRegressor(model_,
                         log.q.row(s).transpose(),
                         log.qd.row(s).transpose(),
                         log.qdd.row(s).transpose(),
                         &ws_,
                         Y_);
        for (int k = 0; k < r; ++k) {
          A->block(c * n(), k, n(), 1) = Y_.col(base_.independent[k]);
        }
        b->segment(c * n(), n()) = log.tau.row(s).transpose();
      }
    }
    next_ += count;
    return true;
  }

 private:
  const RobotModel& model_;
  const BaseParameters& base_;
  const PreparedLog& prepared_;
  Eigen::Index block_;
  RegressorWorkspace ws_;
  Eigen::MatrixXd Y_;
  Eigen::MatrixXd filtered_W_b_, filtered_tau_;
  Eigen::Index next_ = 0;
};

// Per-joint sums of squared residuals of beta over all rows; optionally
// keeps every `stride`-th sample's measured and predicted torque.
Eigen::VectorXd JointResiduals(BaseRows* rows,
                               const Eigen::VectorXd& beta,
                               double* tau_squared,
                               Eigen::Index stride = 0,
                               std::vector<Eigen::VectorXd>* measured = nullptr,
                               std::vector<Eigen::VectorXd>* predicted = nullptr) {
  const int n = rows->n();
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
  *tau_squared = 0.0;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::Index sample = 0;
  rows->Reset();
  while (rows->Next(&A, &b)) {
    const Eigen::VectorXd prediction = A * beta;
    const Eigen::VectorXd e = b - prediction;
    for (Eigen::Index i = 0; i < e.size(); ++i) ss(i % n) += e(i) * e(i);
    *tau_squared += b.squaredNorm();
    for (Eigen::Index s = 0; s < b.size() / n; ++s, ++sample) {
      if (stride > 0 && sample % stride == 0) {
        measured->push_back(b.segment(s * n, n));
        predicted->push_back(prediction.segment(s * n, n));
      }
    }
  }
  return ss;
}

}  // namespace

IdentificationResult Identify(const RobotModel& model,
                              const JointLog& log,
                              const IdentificationOptions& options) {
  IDENT_THROW_UNLESS(log.has_torque,
                     "log: expected torque columns tau1..tau",
                     model.num_joints(),
                     ", got none");
  const int n = model.num_joints();
  IdentificationResult result;
  result.method = options.method;
  result.base = ComputeBaseParameters(model, options.base);
  const int r = result.base.rank;
  const PreparedLog prepared = PrepareLog(log, options.preparation);
  result.samples = static_cast<Eigen::Index>(prepared.kept.size());
  BaseRows rows(model, result.base, prepared, options.block_samples);

  // Ordinary least squares, streamed.
  StreamingLeastSquares ols(r);
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  while (rows.Next(&A, &b)) ols.AddRows(A, b);
  LeastSquaresSolution solution = ols.Solve(options.rank_tolerance);
  result.condition_number = solution.condition_number;
  if (solution.termination_type != TerminationType::kConverged) {
    result.termination_type = solution.termination_type;
    result.undetermined = solution.undetermined;
    result.message = solution.message;
    return result;
  }

  // Per-joint noise from the OLS residuals: sigma_j^2 = |rho_j|^2 / (N - r/n).
  double tau_squared = 0.0;
  const Eigen::VectorXd ss = JointResiduals(&rows, solution.x, &tau_squared);
  const double dof = std::max(1.0, result.samples - static_cast<double>(r) / n);
  result.joint_sigma = (ss / dof).cwiseSqrt();

  if (options.method == EstimationMethod::kWls) {
    // An exact fit (noise-free data) leaves sigma_j = 0: floor it at the
    // round-off of the torques so that the weights stay finite.
    const Eigen::VectorXd floor = Eigen::VectorXd::Constant(
        n, 1e-14 * std::sqrt(tau_squared / (result.samples * n)) + 1e-300);
    const Eigen::VectorXd weight =
        result.joint_sigma.cwiseMax(floor).cwiseInverse();
    StreamingLeastSquares wls(r);
    rows.Reset();
    while (rows.Next(&A, &b)) {
      for (Eigen::Index i = 0; i < b.size(); ++i) {
        A.row(i) *= weight(i % n);
        b(i) *= weight(i % n);
      }
      wls.AddRows(A, b);
    }
    solution = wls.Solve(options.rank_tolerance);
    result.condition_number = solution.condition_number;
    if (solution.termination_type != TerminationType::kConverged) {
      result.termination_type = solution.termination_type;
      result.undetermined = solution.undetermined;
      result.message = solution.message;
      return result;
    }
  }
  result.beta = solution.x;
  // Covariance sigma^2 (W^T W)^-1 of the (weighted) problem.
  result.beta_std =
      (solution.residual_variance * solution.inverse_normal_matrix.diagonal())
          .cwiseSqrt();
  const Eigen::VectorXd final_ss =
      JointResiduals(&rows, result.beta, &tau_squared);
  result.residual_rms =
      (final_ss / static_cast<double>(result.samples)).cwiseSqrt();
  result.relative_error =
      tau_squared > 0 ? std::sqrt(final_ss.sum() / tau_squared) : 0.0;
  result.message = "converged";
  return result;
}

ValidationResult Validate(const RobotModel& model,
                          const IdentificationResult& estimate,
                          const JointLog& log,
                          const PreparationOptions& preparation) {
  IDENT_THROW_UNLESS(estimate.termination_type == TerminationType::kConverged,
                     "validation: expected a converged estimate");
  IDENT_THROW_UNLESS(log.has_torque, "validation log: expected torque columns");
  const PreparedLog prepared = PrepareLog(log, preparation);
  BaseRows rows(model, estimate.base, prepared, 4096);
  double tau_squared = 0.0;
  const Eigen::VectorXd ss = JointResiduals(&rows, estimate.beta, &tau_squared);
  ValidationResult v;
  v.samples = static_cast<Eigen::Index>(prepared.kept.size());
  v.residual_rms = (ss / static_cast<double>(v.samples)).cwiseSqrt();
  v.relative_error = tau_squared > 0 ? std::sqrt(ss.sum() / tau_squared) : 0.0;
  return v;
}

}  // namespace ident
