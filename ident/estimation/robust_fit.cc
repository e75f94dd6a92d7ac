#include "ident/estimation/robust_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ident/support/error.h"

namespace ident {
namespace {

class TorqueRowResidual : public ceres::CostFunction {
 public:
  TorqueRowResidual(const Eigen::VectorXd& w, double tau, double scale)
      : w_(w / scale), tau_(tau / scale) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(w.size()));
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> beta(parameters[0], w_.size());
    residuals[0] = w_.dot(beta) - tau_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::VectorXd>(jacobians[0], w_.size()) = w_;
    }
    return true;
  }

 private:
  Eigen::VectorXd w_;
  double tau_;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

}  // namespace

const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kTukey:
      return "tukey";
    case RobustLoss::kNone:
      break;
  }
  return "none";
}

double RobustLossTuning(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber:
      return 1.345;
    case RobustLoss::kCauchy:
      return 2.385;
    case RobustLoss::kTukey:
      return 4.685;
    case RobustLoss::kNone:
      break;
  }
  return std::numeric_limits<double>::infinity();
}

ceres::CostFunction* NewTorqueRowResidual(const Eigen::VectorXd& w,
                                          double tau,
                                          double scale) {
  return new TorqueRowResidual(w, tau, scale);
}

RobustFit FitRobustly(const Eigen::MatrixXd& W,
                      const Eigen::VectorXd& tau,
                      int num_joints,
                      const Eigen::VectorXd& beta0,
                      RobustLoss loss,
                      const Eigen::VectorXd& scale) {
  const int n = num_joints;
  const Eigen::Index rows = W.rows();
  IDENT_DEMAND(rows == tau.size() && rows % n == 0 && W.cols() == beta0.size());
  RobustFit fit;
  fit.rows = rows;
  // The noise scale per joint: given, or 1.4826 MAD of the start's residuals.
  if (scale.size() == n) {
    fit.scale = scale;
  } else {
    const Eigen::VectorXd e = tau - W * beta0;
    fit.scale.resize(n);
    for (int j = 0; j < n; ++j) {
      std::vector<double> ej;
      for (Eigen::Index i = j; i < rows; i += n) ej.push_back(e(i));
      const double centre = Median(ej);
      for (double& x : ej) x = std::abs(x - centre);
      fit.scale(j) = 1.4826 * Median(ej);
    }
  }
  // A joint fitted exactly (noise-free data) has no noise to scale by.
  const double floor = 1e-12 * std::max(1.0, tau.cwiseAbs().maxCoeff());
  fit.scale = fit.scale.cwiseMax(floor);
  const double c = RobustLossTuning(loss);
  std::unique_ptr<ceres::LossFunction> rho;
  switch (loss) {
    case RobustLoss::kHuber:
      rho = std::make_unique<ceres::HuberLoss>(c);
      break;
    case RobustLoss::kCauchy:
      rho = std::make_unique<ceres::CauchyLoss>(c);
      break;
    case RobustLoss::kTukey:
      rho = std::make_unique<ceres::TukeyLoss>(c);
      break;
    case RobustLoss::kNone:
      break;
  }
  // Ceres solves for z = S beta, S the norms of the columns of the rows as
  // it sees them (each divided by its joint's noise scale). The parameters
  // come in different units: unscaled, J^T J of a 100k-sample Panda log
  // had a reciprocal condition number of 4e-15, under what Ceres'
  // covariance accepts (1e-14); column-scaled, its W has a condition
  // number of 6.8e5, so J^T J about 2e-12.
  Eigen::VectorXd S = Eigen::VectorXd::Zero(W.cols());
  for (Eigen::Index i = 0; i < rows; ++i) {
    S += (W.row(i).transpose() / fit.scale(i % n)).cwiseAbs2();
  }
  S = S.cwiseSqrt();
  for (Eigen::Index k = 0; k < S.size(); ++k) {
    if (!(S(k) > 0.0)) S(k) = 1.0;
  }
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  Eigen::VectorXd z = beta0.cwiseProduct(S);
  for (Eigen::Index i = 0; i < rows; ++i) {
    problem.AddResidualBlock(
        new TorqueRowResidual(W.row(i).transpose().cwiseQuotient(S), tau(i),
                              fit.scale(i % n)),
        rho.get(),
        z.data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  fit.beta = z.cwiseQuotient(S);
  fit.iterations = static_cast<int>(summary.iterations.size());
  // An iteration limit is not convergence: the point may be far from it.
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.message = summary.BriefReport();
  if (!fit.converged) return fit;

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {z.data(), z.data()}};
  const int r = static_cast<int>(z.size());
  Eigen::MatrixXd cov(r, r);
  if (covariance.Compute(blocks, &problem) &&
      covariance.GetCovarianceBlock(z.data(), z.data(), cov.data())) {
    // cov(beta) = S^-1 cov(z) S^-1.
    fit.beta_std = cov.diagonal().cwiseMax(0.0).cwiseSqrt().cwiseQuotient(S);
  } else {
    fit.converged = false;
    fit.message = "the covariance at the robust solution is singular";
    return fit;
  }
  const Eigen::VectorXd e = tau - W * fit.beta;
  for (Eigen::Index i = 0; i < rows; ++i) {
    if (std::abs(e(i)) / fit.scale(i % n) > c) ++fit.down_weighted;
  }
  return fit;
}

}  // namespace ident
