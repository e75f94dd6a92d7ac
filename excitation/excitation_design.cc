#include "excitation/excitation_design.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "ident/base_parameters.h"
#include "ident/error.h"
#include "ident/regressor.h"

namespace ident {
namespace {

// Minus the D-optimality criterion of the column-scaled base regressor on a
// time grid, plus a penalty on limit violations, as a function of the
// Fourier coefficients x = [a (n x L, column-major); b (n x L)], which are
// first projected onto "at rest at t = 0".
class Criterion : public ceres::FirstOrderFunction {
 public:
  Criterion(const RobotModel& model,
            ExcitationCriterion kind,
            const BaseParameters& base,
            const Eigen::VectorXd& q0,
            double omega_f,
            int harmonics,
            int grid,
            double penalty)
      : model_(model),
        kind_(kind),
        base_(base),
        q0_(q0),
        omega_(omega_f),
        L_(harmonics),
        grid_(grid),
        penalty_(penalty),
        n_(model.num_joints()),
        ws_(model),
        Y_(model.num_joints(), model.num_parameters()) {}

  int NumParameters() const override { return 2 * n_ * L_; }

  bool Evaluate(const double* parameters,
                double* cost,
                double* gradient) const override {
    const int n = n_, L = L_, r = base_.rank, G = grid_;
    Eigen::Map<const Eigen::VectorXd> x_raw(parameters, NumParameters());
    const Eigen::VectorXd x = Project(x_raw);
    const Eigen::Map<const Eigen::MatrixXd> a(x.data(), n, L);
    const Eigen::Map<const Eigen::MatrixXd> b(x.data() + n * L, n, L);
    const double T = 2 * M_PI / omega_;
    // States on the grid.
    Eigen::MatrixXd Q(G, n), Qd(G, n), Qdd(G, n);
    for (int k = 0; k < G; ++k) {
      const double t =
          T * (k + 0.5) / G;  // off the rest points, where sign(qd) jumps
      Eigen::VectorXd q = q0_, qd = Eigen::VectorXd::Zero(n),
                      qdd = Eigen::VectorXd::Zero(n);
      for (int l = 1; l <= L; ++l) {
        const double w = omega_ * l, s = std::sin(w * t), c = std::cos(w * t);
        q += (a.col(l - 1) * s - b.col(l - 1) * c) / w;
        qd += a.col(l - 1) * c + b.col(l - 1) * s;
        qdd += w * (-a.col(l - 1) * s + b.col(l - 1) * c);
      }
      Q.row(k) = q.transpose();
      Qd.row(k) = qd.transpose();
      Qdd.row(k) = qdd.transpose();
    }
    Eigen::MatrixXd W(G * n, r);
    for (int k = 0; k < G; ++k) {
      W.middleRows(k * n, n) = BaseRows(Q.row(k), Qd.row(k), Qdd.row(k));
    }
    const Eigen::VectorXd norms2 = W.colwise().squaredNorm().transpose();
    if ((norms2.array() <= 0).any()) return false;  // Ceres steps back
    const Eigen::VectorXd norms = norms2.cwiseSqrt();
    const Eigen::MatrixXd Ws = W * norms.cwiseInverse().asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Ws.transpose() *
                                                             Ws);
    const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
    if (!(lambda(0) > 0)) return false;
    // f and df/dWs (then through the column scaling to df/dW).
    double f = 0.0;
    Eigen::MatrixXd G_s;
    if (kind_ == ExcitationCriterion::kConditionNumber) {
      // 1/2 log(lambda_max / lambda_min), d lambda = 2 v^T Ws^T dWs v.
      const Eigen::VectorXd v_min = eig.eigenvectors().col(0);
      const Eigen::VectorXd v_max = eig.eigenvectors().col(r - 1);
      f = 0.5 * std::log(lambda(r - 1) / lambda(0));
      if (gradient != nullptr) {
        G_s = (Ws * v_max) * v_max.transpose() / lambda(r - 1) -
              (Ws * v_min) * v_min.transpose() / lambda(0);
      }
    } else {
      // -log det(Ws^T Ws), d = -2 tr((Ws^T Ws)^-1 Ws^T dWs).
      f = -lambda.array().log().sum();
      if (gradient != nullptr) {
        G_s = -2.0 * Ws * eig.eigenvectors() *
              lambda.cwiseInverse().asDiagonal() *
              eig.eigenvectors().transpose();
      }
    }
    double pen = 0.0;
    // Gradients with respect to the grid states.
    Eigen::MatrixXd gQ = Eigen::MatrixXd::Zero(G, n), gQd = gQ, gQdd = gQ;
    for (int k = 0; k < G; ++k) {
      for (int i = 0; i < n; ++i) {
        const JointLimits& lim = model_.joint(i).limits;
        const double range = lim.q_max - lim.q_min;
        const double lo = lim.q_min + 0.02 * range,
                     hi = lim.q_max - 0.02 * range;
        auto add = [&](double excess, double scale, double sign, double* g) {
          if (excess <= 0) return;
          pen += excess * excess / (scale * scale);
          *g += penalty_ * 2 * excess / (scale * scale) * sign;
        };
        add(Q(k, i) - hi, range, 1.0, &gQ(k, i));
        add(lo - Q(k, i), range, -1.0, &gQ(k, i));
        if (std::isfinite(lim.qd_max)) {
          add(std::abs(Qd(k, i)) - 0.95 * lim.qd_max,
              lim.qd_max,
              Qd(k, i) > 0 ? 1.0 : -1.0,
              &gQd(k, i));
        }
        if (std::isfinite(lim.qdd_max)) {
          add(std::abs(Qdd(k, i)) - 0.95 * lim.qdd_max,
              lim.qdd_max,
              Qdd(k, i) > 0 ? 1.0 : -1.0,
              &gQdd(k, i));
        }
      }
    }
    *cost = f + penalty_ * pen;
    if (gradient == nullptr) return true;

    // Column c of Ws is w_c / |w_c|: d u = (1 - u u^T) dw / |w|.
    Eigen::MatrixXd GW(G * n, r);
    for (int c = 0; c < r; ++c) {
      const auto u = Ws.col(c);
      GW.col(c) = (G_s.col(c) - u * u.dot(G_s.col(c))) / norms(c);
    }
    constexpr double h = 1e-6;
    for (int k = 0; k < G; ++k) {
      const auto Gk = GW.middleRows(k * n, n);
      for (int i = 0; i < n; ++i) {
        Eigen::RowVectorXd q = Q.row(k), qd = Qd.row(k), qdd = Qdd.row(k);
        // q and qd: central differences of the regressor at this state.
        q(i) += h;
        Eigen::MatrixXd plus = BaseRows(q, qd, qdd);
        q(i) -= 2 * h;
        gQ(k, i) +=
            (Gk.cwiseProduct(plus - BaseRows(q, qd, qdd))).sum() / (2 * h);
        q(i) += h;
        qd(i) += h;
        plus = BaseRows(q, qd, qdd);
        qd(i) -= 2 * h;
        gQd(k, i) +=
            (Gk.cwiseProduct(plus - BaseRows(q, qd, qdd))).sum() / (2 * h);
        qd(i) += h;
        // qdd: Y is linear in it, so a unit step is exact.
        qdd(i) += 1.0;
        plus = BaseRows(q, qd, qdd);
        qdd(i) -= 1.0;
        gQdd(k, i) += (Gk.cwiseProduct(plus - W.middleRows(k * n, n))).sum();
      }
    }
    // Through the series to the coefficients, then the projection.
    Eigen::VectorXd g = Eigen::VectorXd::Zero(NumParameters());
    for (int k = 0; k < G; ++k) {
      const double t =
          T * (k + 0.5) / G;  // off the rest points, where sign(qd) jumps
      for (int l = 1; l <= L; ++l) {
        const double w = omega_ * l, s = std::sin(w * t), c = std::cos(w * t);
        for (int i = 0; i < n; ++i) {
          g(i + n * (l - 1)) +=
              gQ(k, i) * s / w + gQd(k, i) * c - gQdd(k, i) * w * s;
          g(n * L + i + n * (l - 1)) +=
              -gQ(k, i) * c / w + gQd(k, i) * s + gQdd(k, i) * w * c;
        }
      }
    }
    Eigen::Map<Eigen::VectorXd>(gradient, NumParameters()) = Project(g);
    return true;
  }

  // Orthogonal projection onto sum_l a_il = 0 and sum_l l b_il = 0.
  Eigen::VectorXd Project(const Eigen::VectorXd& x) const {
    Eigen::VectorXd y = x;
    Eigen::Map<Eigen::MatrixXd> a(y.data(), n_, L_),
        b(y.data() + n_ * L_, n_, L_);
    Eigen::VectorXd l(L_);
    for (int k = 0; k < L_; ++k) l(k) = k + 1;
    for (int i = 0; i < n_; ++i) {
      a.row(i).array() -= a.row(i).mean();
      b.row(i) -= (b.row(i).dot(l) / l.squaredNorm()) * l.transpose();
    }
    return y;
  }

 private:
  Eigen::MatrixXd BaseRows(const Eigen::RowVectorXd& q,
                           const Eigen::RowVectorXd& qd,
                           const Eigen::RowVectorXd& qdd) const {
    ComputeRegressor(
        model_, q.transpose(), qd.transpose(), qdd.transpose(), &ws_, Y_);
    return BaseRegressor(base_, Y_);
  }

  const RobotModel& model_;
  ExcitationCriterion kind_;
  const BaseParameters& base_;
  Eigen::VectorXd q0_;
  double omega_;
  int L_, grid_;
  double penalty_;
  int n_;
  mutable RegressorWorkspace ws_;
  mutable Eigen::MatrixXd Y_;
};

class Progress : public ceres::IterationCallback {
 public:
  Progress(const ExcitationProgress& callback, int restart)
      : callback_(callback), restart_(restart) {}
  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override {
    if (callback_) callback_(restart_, summary.iteration, -summary.cost);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const ExcitationProgress& callback_;
  int restart_;
};

}  // namespace

double ExcitationCost(const RobotModel& model,
                      const ExcitationOptions& options,
                      const FourierTrajectory& trajectory,
                      Eigen::VectorXd* gradient) {
  const BaseParameters base = ComputeBaseParameters(model);
  const int n = model.num_joints(), L = trajectory.num_harmonics();
  const Criterion criterion(model,
                            options.criterion,
                            base,
                            trajectory.q0,
                            trajectory.omega_f,
                            L,
                            options.grid,
                            options.penalty);
  Eigen::VectorXd x(2 * n * L);
  x << Eigen::Map<const Eigen::VectorXd>(trajectory.a.data(), n * L),
      Eigen::Map<const Eigen::VectorXd>(trajectory.b.data(), n * L);
  double cost = std::numeric_limits<double>::quiet_NaN();
  if (gradient != nullptr) gradient->resize(2 * n * L);
  criterion.Evaluate(
      x.data(), &cost, gradient != nullptr ? gradient->data() : nullptr);
  return cost;
}

ExcitationResult DesignExcitation(const RobotModel& model,
                                  const ExcitationOptions& options,
                                  const ExcitationProgress& progress) {
  IDENT_THROW_UNLESS(options.period > 0,
                     "period: expected a positive time, "
                     "got ",
                     options.period);
  IDENT_THROW_UNLESS(options.grid >= 10,
                     "grid: expected at least 10 states, "
                     "got ",
                     options.grid);
  IDENT_THROW_UNLESS(options.restarts >= 1,
                     "restarts: expected at least 1, "
                     "got ",
                     options.restarts);
  const double omega = 2 * M_PI / options.period;
  const BaseParameters base = ComputeBaseParameters(model);
  const int n = model.num_joints(), L = options.harmonics;
  ExcitationResult best;
  best.criterion = std::numeric_limits<double>::infinity();
  for (int restart = 0; restart < options.restarts; ++restart) {
    // Feasible random start (this also checks the limits and harmonics).
    FourierTrajectory start = RandomFeasibleTrajectory(
        model, L, omega, options.seed + 7919u * restart);
    Eigen::VectorXd x(2 * n * L);
    x << Eigen::Map<const Eigen::VectorXd>(start.a.data(), n * L),
        Eigen::Map<const Eigen::VectorXd>(start.b.data(), n * L);
    auto* criterion = new Criterion(model,
                                    options.criterion,
                                    base,
                                    start.q0,
                                    omega,
                                    L,
                                    options.grid,
                                    options.penalty);
    ceres::GradientProblem problem(criterion);
    ceres::GradientProblemSolver::Options solver;
    solver.line_search_direction_type = ceres::LBFGS;
    solver.max_num_iterations = options.max_iterations;
    solver.logging_type = ceres::SILENT;
    Progress callback(progress, restart);
    solver.callbacks.push_back(&callback);
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(solver, problem, x.data(), &summary);
    x = criterion->Project(x);
    FourierTrajectory trajectory = start;
    trajectory.a = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, L);
    trajectory.b = Eigen::Map<const Eigen::MatrixXd>(x.data() + n * L, n, L);
    // Back inside the limits on a dense grid, joint by joint, if needed.
    for (int attempt = 0; attempt < 20; ++attempt) {
      const LimitMargins m = CheckLimits(model, trajectory, 20 * options.grid);
      if (m.Holds()) break;
      trajectory.a *= 0.97;
      trajectory.b *= 0.97;
    }
    if (!CheckLimits(model, trajectory, 20 * options.grid).Holds()) continue;
    // The criterion alone (no penalty) of what is exported.
    Eigen::VectorXd y(2 * n * L);
    y << Eigen::Map<const Eigen::VectorXd>(trajectory.a.data(), n * L),
        Eigen::Map<const Eigen::VectorXd>(trajectory.b.data(), n * L);
    const Criterion unpenalised(
        model, options.criterion, base, start.q0, omega, L, options.grid, 0.0);
    double value = 0.0;
    if (!unpenalised.Evaluate(y.data(), &value, nullptr)) continue;
    if (value < best.criterion) {
      best.trajectory = trajectory;
      best.criterion = value;
      best.iterations = static_cast<int>(summary.iterations.size());
      best.message = summary.BriefReport();
    }
  }
  IDENT_THROW_UNLESS(std::isfinite(best.criterion),
                     "excitation design: no ",
                     "restart ended inside the limits");
  return best;
}

}  // namespace ident
