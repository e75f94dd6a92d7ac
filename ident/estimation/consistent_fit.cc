#include "ident/estimation/consistent_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <array>
#include <cmath>

#include "ident/support/error.h"

namespace ident {

template <typename T>
void LinkFromLogCholesky(const T* theta, T* link) {
  using std::exp;
  const T e = exp(theta[0]);
  // U (upper triangular, row-major) scaled by e^alpha.
  T U[4][4] = {{exp(theta[1]), theta[4], theta[6], theta[7]},
               {T(0), exp(theta[2]), theta[5], theta[8]},
               {T(0), T(0), exp(theta[3]), theta[9]},
               {T(0), T(0), T(0), T(1)}};
  T J[4][4];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      T sum(0);
      for (int k = std::max(i, j); k < 4; ++k) sum += U[i][k] * U[j][k];
      J[i][j] = e * e * sum;
    }
  }
  const T trace = J[0][0] + J[1][1] + J[2][2];
  link[0] = J[3][3];
  link[1] = J[0][3];
  link[2] = J[1][3];
  link[3] = J[2][3];
  link[4] = trace - J[0][0];  // Ixx
  link[5] = -J[0][1];         // Ixy
  link[6] = trace - J[1][1];  // Iyy
  link[7] = -J[0][2];         // Ixz
  link[8] = -J[1][2];         // Iyz
  link[9] = trace - J[2][2];  // Izz
}

template void LinkFromLogCholesky<double>(const double*, double*);

Eigen::Matrix<double, 10, 1> LogCholeskyFromLink(
    const Eigen::Matrix<double, 10, 1>& p) {
  const Eigen::Matrix4d J = PseudoInertia(p);
  // J = U U^T with U upper triangular: the Cholesky factor of J with its
  // rows and columns reversed.
  const Eigen::Matrix4d P = Eigen::Matrix4d::Identity().rowwise().reverse();
  const Eigen::LLT<Eigen::Matrix4d> llt(P * J * P);
  IDENT_DEMAND(llt.info() == Eigen::Success);
  const Eigen::Matrix4d U = P * llt.matrixL().toDenseMatrix() * P;
  const double e = U(3, 3);
  Eigen::Matrix<double, 10, 1> theta;
  theta << std::log(e), std::log(U(0, 0) / e), std::log(U(1, 1) / e),
      std::log(U(2, 2) / e), U(0, 1) / e, U(1, 2) / e, U(0, 2) / e, U(0, 3) / e,
      U(1, 3) / e, U(2, 3) / e;
  return theta;
}

namespace {

// A trial point where the log-Cholesky map overflows cannot be evaluated:
// saying so (false) makes Ceres shorten the step, where non-finite
// residuals returned as valid make it print the whole residual block to
// stderr first (hundreds of kB on the PUMA 560).
template <typename T>
bool AllFinite(const T* values, int count) {
  for (int k = 0; k < count; ++k) {
    if (!ceres::isfinite(values[k])) return false;
  }
  return true;
}

// Residuals M pi(theta) - z, with M = R K (r x p): blocks of 10 link
// parameters, then one block of the drive parameters (when the model has
// any).
struct DataCost {
  Eigen::MatrixXd M;
  Eigen::VectorXd z;
  int n, drive;

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const int p = 10 * n + drive;
    std::vector<T> pi(p);
    for (int i = 0; i < n; ++i) LinkFromLogCholesky(blocks[i], &pi[10 * i]);
    for (int k = 0; k < drive; ++k) pi[10 * n + k] = blocks[n][k];
    for (int row = 0; row < M.rows(); ++row) {
      T sum(-z(row));
      for (int c = 0; c < p; ++c) {
        if (M(row, c) != 0.0) sum += M(row, c) * pi[c];
      }
      residuals[row] = sum;
    }
    return AllFinite(residuals, static_cast<int>(M.rows()));
  }
};

// sqrt(w) (pi(theta) - pi_ref) for one link: the prior, and the proximal
// term that keeps each stage of the fit well posed.
struct LinkPrior {
  Eigen::Matrix<double, 10, 1> nominal;
  double weight;
  template <typename T>
  bool operator()(const T* theta, T* residuals) const {
    T link[10];
    LinkFromLogCholesky(theta, link);
    for (int k = 0; k < 10; ++k) {
      residuals[k] = std::sqrt(weight) * (link[k] - nominal(k));
    }
    return AllFinite(residuals, 10);
  }
};

// A strictly consistent minimiser of |M pi - z|^2 (+ the prior), by a
// primal barrier method: f_eps = data - eps sum_i log det J_i(pi) - eps
// sum log pi_k (k in `positive`: Ia, fv, fc) is convex in pi (J_i is linear
// in pi), so damped Newton finds its minimiser from any consistent start;
// eps falls by 10 per stage. The prior weight must be positive: the data
// leave the null space of K free, where the barrier alone would push the
// parameters without bound. It gives the Ceres fit a start next to the
// optimum, where the log-Cholesky descent alone can stall far from it.
Eigen::VectorXd BarrierMinimiser(const Eigen::MatrixXd& M,
                                 const Eigen::VectorXd& z,
                                 int n,
                                 const std::vector<int>& positive,
                                 const Eigen::VectorXd& start,
                                 const Eigen::VectorXd& prior,
                                 double prior_weight) {
  std::array<Eigen::Matrix4d, 10> A;
  for (int k = 0; k < 10; ++k) {
    A[k] = PseudoInertia(Eigen::Matrix<double, 10, 1>::Unit(k));
  }
  const Eigen::MatrixXd MtM = 2.0 * M.transpose() * M;
  const Eigen::VectorXd Mtz = 2.0 * M.transpose() * z;
  const double curvature = std::max(MtM.diagonal().mean(), 1e-300);
  auto objective = [&](const Eigen::VectorXd& pi, double eps, double* f) {
    double value =
        (M * pi - z).squaredNorm() + prior_weight * (pi - prior).squaredNorm();
    for (const int k : positive) {
      if (!(pi(k) > 0)) return false;
      value -= eps * std::log(pi(k));
    }
    for (int i = 0; i < n; ++i) {
      const Eigen::LLT<Eigen::Matrix4d> llt(
          PseudoInertia(pi.segment<10>(10 * i)));
      if (llt.info() != Eigen::Success) return false;
      const Eigen::Matrix4d L = llt.matrixL();
      for (int d = 0; d < 4; ++d) {
        if (!(L(d, d) > 0)) return false;
        value -= eps * 2.0 * std::log(L(d, d));
      }
    }
    *f = value;
    return true;
  };
  Eigen::VectorXd pi = start;
  for (double eps = 1e-2 * curvature; eps > 1e-15 * curvature; eps *= 0.1) {
    for (int iteration = 0; iteration < 50; ++iteration) {
      Eigen::VectorXd g = MtM * pi - Mtz;
      Eigen::MatrixXd H = MtM;
      g += 2.0 * prior_weight * (pi - prior);
      H.diagonal().array() += 2.0 * prior_weight;
      for (const int k : positive) {
        g(k) -= eps / pi(k);
        H(k, k) += eps / (pi(k) * pi(k));
      }
      for (int i = 0; i < n; ++i) {
        const Eigen::Matrix4d Jinv =
            PseudoInertia(pi.segment<10>(10 * i)).inverse();
        std::array<Eigen::Matrix4d, 10> JA;
        for (int k = 0; k < 10; ++k) JA[k] = Jinv * A[k];
        for (int k = 0; k < 10; ++k) {
          g(10 * i + k) -= eps * JA[k].trace();
          for (int l = 0; l < 10; ++l) {
            H(10 * i + k, 10 * i + l) += eps * (JA[k] * JA[l]).trace();
          }
        }
      }
      // A ridge for directions nothing determines (an unexcited drive
      // parameter).
      H.diagonal().array() += 1e-12 * curvature;
      const Eigen::VectorXd step = -H.ldlt().solve(g);
      const double decrement = -g.dot(step);
      if (!(decrement > 1e-14 * curvature)) break;
      double f0 = 0.0;
      objective(pi, eps, &f0);
      double alpha = 1.0, f = 0.0;
      while (alpha > 1e-12 && !(objective(pi + alpha * step, eps, &f) &&
                                f <= f0 - 0.25 * alpha * decrement)) {
        alpha *= 0.5;
      }
      if (alpha <= 1e-12) break;
      pi += alpha * step;
    }
  }
  return pi;
}

ceres::CostFunction* MakeDataCost(const RobotModel& model,
                                  const BaseParameters& base,
                                  const Eigen::MatrixXd& R,
                                  const Eigen::VectorXd& z) {
  const int n = model.num_joints();
  const int drive = model.num_parameters() - 10 * n;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<DataCost, 10>(
      new DataCost{R * base.K, z, n, drive});
  for (int i = 0; i < n; ++i) cost->AddParameterBlock(10);
  if (drive > 0) cost->AddParameterBlock(drive);
  cost->SetNumResiduals(static_cast<int>(R.rows()));
  return cost;
}

}  // namespace

ceres::CostFunction* NewLinkPriorCost(
    const Eigen::Matrix<double, 10, 1>& reference, double weight) {
  return new ceres::AutoDiffCostFunction<LinkPrior, 10, 10>(
      new LinkPrior{reference, weight});
}

ceres::CostFunction* NewConsistentDataCost(const RobotModel& model,
                                           const BaseParameters& base,
                                           const Eigen::MatrixXd& R,
                                           const Eigen::VectorXd& z) {
  return MakeDataCost(model, base, R, z);
}

ConsistentFit FitConsistently(const RobotModel& model,
                              const BaseParameters& base,
                              const Eigen::MatrixXd& R,
                              const Eigen::VectorXd& z,
                              const std::optional<DynamicParameters>& start,
                              const std::optional<DynamicParameters>& nominal,
                              const ConsistentFitOptions& options) {
  const int n = model.num_joints();
  const int drive = model.num_parameters() - 10 * n;
  // Start: `start` where it is strictly consistent, else the least-norm
  // standard parameters of the unconstrained base estimate (beta0 = z
  // solved through R), each link's pseudo-inertia clipped to be positive
  // definite.
  const Eigen::VectorXd beta0 =
      R.triangularView<Eigen::Upper>().solve(z);  // R is r x r, full rank
  const Eigen::VectorXd least_norm =
      base.K.completeOrthogonalDecomposition().solve(beta0);
  Eigen::VectorXd pi0(model.num_parameters());
  if (drive > 0) pi0.tail(drive) = least_norm.tail(drive);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 10, 1> link;
    link << 1, 0, 0, 0, 0.01, 0, 0.01, 0, 0, 0.01;
    if (start) {
      const Eigen::Matrix<double, 10, 1> given = start->links.col(i);
      if (IsPhysicallyValid(given, -1e-9) && given(0) > 0) link = given;
    }
    pi0.segment<10>(10 * i) = link;
  }
  if (start && drive > 0) pi0.tail(drive) = model.ToVector(*start).tail(drive);
  // Ia, fv and fc must be positive too; start them at a tenth of the
  // largest magnitude the least-norm solution gives them, at least 1e-3.
  std::vector<int> positive;
  {
    const DriveModel& d = model.drive();
    const bool kinds[4] = {d.rotor_inertia, d.viscous, d.coulomb, d.offset};
    int index = 10 * n;
    for (int j = 0; j < n; ++j) {
      for (int kind = 0; kind < 4; ++kind) {
        if (!kinds[kind]) continue;
        if (kind < 3) {
          positive.push_back(index);
          if (!(pi0(index) > 0)) pi0(index) = 1e-3;
        }
        ++index;
      }
    }
  }
  // Where nothing else pulls, the fit stays near its start: the prior
  // (nominal values, or the start) weighs at least 1e-9 of the data's
  // curvature, small enough to leave the fitted base parameters alone.
  const Eigen::MatrixXd M = R * base.K;
  const double curvature = 2.0 * M.squaredNorm() / M.cols();
  const bool pulled = nominal && options.prior_weight > 0;
  const Eigen::VectorXd prior = pulled ? model.ToVector(*nominal) : pi0;
  pi0 = BarrierMinimiser(
      M,
      z,
      n,
      positive,
      pi0,
      prior,
      std::max(pulled ? options.prior_weight : 0.0, 1e-9 * curvature));
  std::vector<Eigen::Matrix<double, 10, 1>> theta(n);
  Eigen::VectorXd drive_values = Eigen::VectorXd::Zero(std::max(drive, 1));
  if (drive > 0) drive_values = pi0.tail(drive);
  for (int i = 0; i < n; ++i) {
    theta[i] = LogCholeskyFromLink(pi0.segment<10>(10 * i));
  }
  // Two ways down from the start, the better kept: Levenberg-Marquardt on
  // the data alone, which is quick when it works; and, because the data
  // term is flat along the null space of K where LM can crawl, stages with
  // a proximal term mu |pi - pi_k|^2 towards the last stage's end (dogleg),
  // mu falling by 10 per stage to nothing.
  const std::vector<Eigen::Matrix<double, 10, 1>> theta_start = theta;
  const Eigen::VectorXd drive_start = drive_values;
  struct Outcome {
    std::vector<Eigen::Matrix<double, 10, 1>> theta;
    Eigen::VectorXd drive;
    ceres::Solver::Summary summary;
    int iterations = 0;
  };
  auto descend = [&](bool proximal) {
    Outcome out{theta_start, drive_start, {}, 0};
    std::vector<double*> blocks;
    for (int i = 0; i < n; ++i) blocks.push_back(out.theta[i].data());
    if (drive > 0) blocks.push_back(out.drive.data());
    const int stages = proximal ? 10 : 1;
    for (int stage = 0; stage < stages; ++stage) {
      const bool last = stage == stages - 1;
      const double mu = last ? 0.0 : curvature * std::pow(10.0, -2 - stage);
      ceres::Problem problem;
      problem.AddResidualBlock(
          MakeDataCost(model, base, R, z), nullptr, blocks);
      for (int i = 0; i < n; ++i) {
        Eigen::Matrix<double, 10, 1> here;
        LinkFromLogCholesky(out.theta[i].data(), here.data());
        if (mu > 0) {
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<LinkPrior, 10, 10>(
                  new LinkPrior{here, mu}),
              nullptr,
              out.theta[i].data());
        }
        if (nominal && options.prior_weight > 0) {
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<LinkPrior, 10, 10>(
                  new LinkPrior{nominal->links.col(i), options.prior_weight}),
              nullptr,
              out.theta[i].data());
        }
      }
      ceres::Solver::Options solver;
      // Silent: a step it cannot evaluate is shortened, not announced.
      solver.logging_type = ceres::SILENT;
      solver.linear_solver_type = ceres::DENSE_QR;
      if (proximal) solver.trust_region_strategy_type = ceres::DOGLEG;
      solver.max_num_iterations =
          last ? std::max(1, options.max_iterations) : 100;
      solver.function_tolerance = 1e-14;
      solver.gradient_tolerance = 1e-16;
      solver.parameter_tolerance = 1e-14;
      ceres::Solve(solver, &problem, &out.summary);
      out.iterations += static_cast<int>(out.summary.iterations.size());
    }
    return out;
  };
  const Outcome barrier{theta_start, drive_start, {}, 0};
  Outcome best = descend(false);
  if (best.summary.termination_type != ceres::CONVERGENCE ||
      best.summary.final_cost > 1e-20 * (1.0 + z.squaredNorm())) {
    Outcome other = descend(true);
    if (other.summary.final_cost < best.summary.final_cost) best = other;
  }
  // Ceres leaves the drive parameters free: keep the barrier's point when
  // the descent made one of Ia, fv, fc negative.
  bool drive_ok = true;
  for (const int k : positive) drive_ok &= best.drive(k - 10 * n) >= 0;
  if (!drive_ok) best = barrier;
  theta = best.theta;
  drive_values = best.drive;
  const ceres::Solver::Summary& summary = best.summary;
  const int iterations = best.iterations;
  ConsistentFit fit;
  fit.converged = drive_ok ? summary.IsSolutionUsable() : true;
  fit.message = drive_ok ? summary.BriefReport()
                         : "the barrier solution (Ceres' descent made a "
                           "drive parameter negative)";
  fit.iterations = iterations;
  Eigen::VectorXd pi(model.num_parameters());
  for (int i = 0; i < n; ++i) {
    LinkFromLogCholesky(theta[i].data(), pi.data() + 10 * i);
  }
  if (drive > 0) pi.tail(drive) = drive_values;
  fit.parameters = model.FromVector(pi);
  fit.beta = base.K * pi;
  return fit;
}

std::optional<DynamicParameters> EquivalentAboveKnownParts(
    const RobotModel& model,
    const BaseParameters& base,
    const DynamicParameters& parameters,
    const Eigen::Matrix<double, 10, Eigen::Dynamic>& known,
    const Eigen::VectorXd& tolerance) {
  const int n = model.num_joints();
  DynamicParameters own = parameters;
  own.links -= known;
  bool valid = true;
  for (int i = 0; i < n; ++i) {
    valid &= IsPhysicallyValid(own.links.col(i), 1e-9) && own.links(0, i) > 0;
  }
  if (valid) return parameters;
  // K (own + known + drive) = beta: the own bodies fitted to
  // beta - K (known + drive), the drive parameters kept as they are (a
  // Coulomb term at its bound of 0 stays there).
  const Eigen::VectorXd beta = base.K * model.ToVector(parameters);
  DynamicParameters fixed = parameters;
  fixed.links = known;
  const Eigen::VectorXd z = beta - base.K * model.ToVector(fixed);
  RobotDescription links_only = model.description();
  links_only.drive = DriveModel();
  const RobotModel bodies(links_only);
  BaseParameters link_base = base;
  link_base.K = base.K.leftCols(10 * n);
  link_base.num_standard_parameters = 10 * n;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(z.size(), z.size());
  DynamicParameters start = bodies.ZeroParameters();
  start.links = own.links;
  const ConsistentFit fit =
      FitConsistently(bodies, link_base, R, z, start, std::nullopt, {});
  // Where the estimate's own bodies lie on the boundary (a link as light
  // as what the file keeps of it) the fit only approaches it.
  const Eigen::ArrayXd miss = (fit.beta - z).cwiseAbs().array();
  if ((miss > tolerance.array().max(1e-9 * beta.norm())).any()) {
    return std::nullopt;
  }
  DynamicParameters out = parameters;
  out.links = fit.parameters.links + known;
  return out;
}

ConsistentBodyFit FitConsistentBody(const Eigen::MatrixXd& R,
                                    const Eigen::VectorXd& z,
                                    const Eigen::Matrix<double, 10, 1>& start) {
  IDENT_DEMAND(R.cols() == 10 && R.rows() == z.size());
  // A consistent start near the given one: its mass (or 1 kg), its centre
  // of mass, and a small solid sphere's inertia about it.
  Eigen::Matrix<double, 10, 1> begin = start;
  if (!IsPhysicallyValid(begin) ||
      PseudoInertia(begin).ldlt().vectorD().minCoeff() <= 0) {
    const double m = start(0) > 0 ? start(0) : 1.0;
    const Eigen::Vector3d c = start(0) > 0
                                  ? Eigen::Vector3d(start.segment<3>(1) / m)
                                  : Eigen::Vector3d::Zero();
    begin = LinkParametersFromCom(
        m, c, 0.4 * m * 0.05 * 0.05 * Eigen::Matrix3d::Identity());
  }
  const Eigen::MatrixXd& M = R;
  const double curvature = std::max(2.0 * M.squaredNorm() / 10.0, 1e-300);
  const double prior_weight = 1e-9 * curvature;
  const Eigen::VectorXd barrier = BarrierMinimiser(
      M, z, 1, {}, begin, begin, prior_weight);
  Eigen::Matrix<double, 10, 1> theta = LogCholeskyFromLink(barrier);
  ceres::Problem problem;
  auto* data = new ceres::DynamicAutoDiffCostFunction<DataCost, 10>(
      new DataCost{M, z, 1, 0});
  data->AddParameterBlock(10);
  data->SetNumResiduals(static_cast<int>(M.rows()));
  problem.AddResidualBlock(data, nullptr, theta.data());
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LinkPrior, 10, 10>(
                               new LinkPrior{begin, prior_weight}),
                           nullptr,
                           theta.data());
  ceres::Solver::Options solver;
  solver.logging_type = ceres::SILENT;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = 500;
  solver.function_tolerance = 1e-14;
  solver.gradient_tolerance = 1e-16;
  solver.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  ConsistentBodyFit fit;
  fit.converged = summary.IsSolutionUsable();
  fit.message = summary.BriefReport();
  LinkFromLogCholesky(theta.data(), fit.link.data());
  if (!fit.link.allFinite()) {
    fit.converged = false;
    fit.message = "the consistent fit is not finite";
  }
  return fit;
}

}  // namespace ident
