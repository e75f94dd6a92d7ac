#include "ident/estimation/nonlinear_friction.h"

#include <ceres/ceres.h>

#include <cmath>

#include "ident/estimation/least_squares.h"
#include "ident/support/error.h"

namespace ident {

const char* FrictionModelName(FrictionModel model) {
  switch (model) {
    case FrictionModel::kStribeck:
      return "stribeck";
    case FrictionModel::kSigmoid:
      return "sigmoid";
    case FrictionModel::kLinear:
      break;
  }
  return "linear";
}

int FrictionParameterCount(FrictionModel model) {
  return model == FrictionModel::kStribeck  ? 5
         : model == FrictionModel::kSigmoid ? 4
                                            : 2;
}

std::vector<std::string> FrictionParameterNames(FrictionModel model) {
  if (model == FrictionModel::kStribeck) {
    return {"fc", "fs", "log_vs", "log_delta", "fv"};
  }
  if (model == FrictionModel::kSigmoid) return {"phi1", "phi2", "phi3", "fv"};
  return {"fv", "fc"};
}

double FrictionTorque(FrictionModel model,
                      const double* p,
                      double v,
                      double* g) {
  const double s = (v > 0) - (v < 0);
  if (model == FrictionModel::kStribeck) {
    const double fc = p[0], fs = p[1], vs = std::exp(p[2]),
                 delta = std::exp(p[3]), fv = p[4];
    const double x = std::abs(v) / vs;
    const double xd = x > 0 ? std::pow(x, delta) : 0.0;
    const double E = std::exp(-xd);
    // E x^delta tends to 0 as x^delta overflows; inf * 0 would give NaN and
    // a NaN Jacobian stops Ceres where the Stribeck term has died out.
    const double E_xd = std::isfinite(xd) ? E * xd : 0.0;
    if (g != nullptr) {
      g[0] = (1 - E) * s;
      g[1] = E * s;
      // d/dlog vs of -(|v|/vs)^delta is delta (|v|/vs)^delta.
      g[2] = (fs - fc) * s * E_xd * delta;
      // d/dlog delta of -(x^delta) is -x^delta log(x) delta.
      g[3] = x > 0 ? -(fs - fc) * s * E_xd * std::log(x) * delta : 0.0;
      g[4] = v;
    }
    return (fc + (fs - fc) * E) * s + fv * v;
  }
  if (model == FrictionModel::kSigmoid) {
    auto sigmoid = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
    const double a = p[1] * (v + p[2]), b = p[1] * p[2];
    const double ga = sigmoid(a), gb = sigmoid(b);
    const double da = ga * (1 - ga), db = gb * (1 - gb);
    if (g != nullptr) {
      g[0] = ga - gb;
      g[1] = p[0] * (da * (v + p[2]) - db * p[2]);
      g[2] = p[0] * (da - db) * p[1];
      g[3] = v;
    }
    return p[0] * (ga - gb) + p[3] * v;
  }
  if (g != nullptr) {
    g[0] = v;
    g[1] = s;
  }
  return p[0] * v + p[1] * s;
}

namespace {

class FrictionRowResidual : public ceres::CostFunction {
 public:
  FrictionRowResidual(const Eigen::VectorXd& w,
                      double v,
                      double tau,
                      double sigma,
                      FrictionModel friction)
      : w_(w / sigma),
        v_(v),
        tau_(tau / sigma),
        scale_(1.0 / sigma),
        friction_(friction) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(w.size()));
    mutable_parameter_block_sizes()->push_back(
        FrictionParameterCount(friction));
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> beta(parameters[0], w_.size());
    double g[5];
    const double f = FrictionTorque(
        friction_, parameters[1], v_, jacobians != nullptr ? g : nullptr);
    residuals[0] = w_.dot(beta) + scale_ * f - tau_;
    if (!std::isfinite(residuals[0])) return false;
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) {
        Eigen::Map<Eigen::VectorXd>(jacobians[0], w_.size()) = w_;
      }
      if (jacobians[1] != nullptr) {
        for (int k = 0; k < FrictionParameterCount(friction_); ++k) {
          jacobians[1][k] = scale_ * g[k];
        }
      }
    }
    return true;
  }

 private:
  Eigen::VectorXd w_;
  double v_, tau_, scale_;
  FrictionModel friction_;
};

// The base parameter that is the standard parameter `name` alone, or -1.
int AloneBaseParameter(const BaseParameters& base, const std::string& name) {
  for (int k = 0; k < base.rank; ++k) {
    const int j = base.independent[k];
    if (base.standard_names[j] != name) continue;
    int nonzeros = 0;
    for (int c = 0; c < base.num_standard_parameters; ++c) {
      nonzeros += base.K(k, c) != 0.0;
    }
    return nonzeros == 1 ? k : -1;
  }
  return -1;
}

}  // namespace

ceres::CostFunction* NewFrictionRowResidual(const Eigen::VectorXd& w,
                                            double v,
                                            double tau,
                                            double sigma,
                                            FrictionModel friction) {
  return new FrictionRowResidual(w, v, tau, sigma, friction);
}

FrictionFit FitNonlinearFriction(const RobotModel& model,
                                 const BaseParameters& base,
                                 const Eigen::MatrixXd& W,
                                 const Eigen::VectorXd& tau,
                                 const Eigen::MatrixXd& qd,
                                 const Eigen::VectorXd& beta_linear,
                                 const Eigen::VectorXd& sigma,
                                 FrictionModel friction) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(model.drive().coulomb && model.drive().viscous,
                     "friction model: expected a model with viscous and "
                     "coulomb drive parameters to replace, got ",
                     model.drive().viscous ? "no coulomb" : "no viscous");
  std::vector<int> fv(n), fc(n);
  std::vector<bool> is_friction(base.rank, false);
  for (int j = 0; j < n; ++j) {
    fv[j] = AloneBaseParameter(base, "fv" + std::to_string(j + 1));
    fc[j] = AloneBaseParameter(base, "fc" + std::to_string(j + 1));
    IDENT_THROW_UNLESS(fv[j] >= 0 && fc[j] >= 0,
                       "friction model: expected fv",
                       j + 1,
                       " and fc",
                       j + 1,
                       " to be base parameters by themselves, got them in "
                       "combinations (coupled drives)");
    is_friction[fv[j]] = is_friction[fc[j]] = true;
  }
  FrictionFit fit;
  for (int k = 0; k < base.rank; ++k) {
    if (!is_friction[k]) fit.kept.push_back(k);
  }
  const int r = static_cast<int>(fit.kept.size());
  const int P = FrictionParameterCount(friction);
  fit.beta.resize(r);
  for (int k = 0; k < r; ++k) fit.beta(k) = beta_linear(fit.kept[k]);
  fit.friction.resize(n, P);
  for (int j = 0; j < n; ++j) {
    const double fv0 = beta_linear(fv[j]), fc0 = beta_linear(fc[j]);
    if (friction == FrictionModel::kStribeck) {
      // A breakaway 20 % above Coulomb at 0.1 rad/s, Gaussian shape.
      fit.friction.row(j) << fc0, 1.2 * fc0, std::log(0.1), std::log(2.0), fv0;
    } else {
      // phi1 / 2 is the Coulomb level; the slope at 0 as 20 / (rad/s).
      fit.friction.row(j) << 2.0 * fc0, 20.0, 0.0, fv0;
    }
  }
  Eigen::MatrixXd phi = fit.friction.transpose();  // P x n, column per joint
  ceres::Problem problem;
  const Eigen::Index samples = qd.rows();
  for (Eigen::Index s = 0; s < samples; ++s) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Index row = s * n + j;
      Eigen::VectorXd w(r);
      for (int k = 0; k < r; ++k) w(k) = W(row, fit.kept[k]);
      problem.AddResidualBlock(
          new FrictionRowResidual(w, qd(s, j), tau(row), sigma(j), friction),
          nullptr,
          fit.beta.data(),
          phi.col(j).data());
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  // An iteration limit is not convergence: the point may be far from it.
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.message = summary.BriefReport();
  fit.iterations = static_cast<int>(summary.iterations.size());
  fit.friction = phi.transpose();
  // Residuals where the solver stopped, converged or not: the report
  // compares them with the linear fit either way.
  Eigen::VectorXd e(tau.size());
  for (Eigen::Index s = 0; s < samples; ++s) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Index row = s * n + j;
      double predicted =
          FrictionTorque(friction, phi.col(j).data(), qd(s, j), nullptr);
      for (int k = 0; k < r; ++k)
        predicted += W(row, fit.kept[k]) * fit.beta(k);
      e(row) = tau(row) - predicted;
    }
  }
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
  AddResidualSquares(e, &ss);
  const ResidualFigures figures =
      FiguresFromResidualSquares(ss, tau.squaredNorm(), samples);
  fit.residual_rms = figures.rms;
  fit.relative_error = figures.relative_error;
  if (!fit.converged) return fit;

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks = {
      {fit.beta.data(), fit.beta.data()}};
  for (int j = 0; j < n; ++j)
    blocks.push_back({phi.col(j).data(), phi.col(j).data()});
  fit.beta_std.resize(r);
  fit.friction_std.resize(n, P);
  if (covariance.Compute(blocks, &problem)) {
    Eigen::MatrixXd c(r, r);
    covariance.GetCovarianceBlock(fit.beta.data(), fit.beta.data(), c.data());
    fit.beta_std = c.diagonal().cwiseMax(0.0).cwiseSqrt();
    for (int j = 0; j < n; ++j) {
      Eigen::MatrixXd cj(P, P);
      covariance.GetCovarianceBlock(
          phi.col(j).data(), phi.col(j).data(), cj.data());
      fit.friction_std.row(j) = cj.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
  } else {
    fit.beta_std.setConstant(std::numeric_limits<double>::quiet_NaN());
    fit.friction_std.setConstant(std::numeric_limits<double>::quiet_NaN());
    fit.converged = false;
    fit.message = "the covariance at the friction fit is singular";
    return fit;
  }
  return fit;
}

}  // namespace ident
