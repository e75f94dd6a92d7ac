#include "excitation/excitation_design.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/support/error.h"

namespace ident {
namespace {

// The smooth surrogate of 1/2 log(lambda_max / lambda_min) over the
// eigenvalues of Ws^T Ws: 1/(2p) [log sum lambda^p + log sum lambda^-p],
// which is above the exact value by at most log(r) / p. Returns the value
// and writes d value / d lambda_i; p = inf gives the exact, non-smooth one.
double SoftLogConditionNumber(const Eigen::VectorXd& lambda,
                              double p,
                              Eigen::VectorXd* dlambda) {
  const Eigen::Index r = lambda.size();
  const double lo = lambda(0), hi = lambda(r - 1);  // ascending
  dlambda->setZero(r);
  if (!std::isfinite(p)) {
    (*dlambda)(r - 1) = 0.5 / hi;
    (*dlambda)(0) = -0.5 / lo;
    return 0.5 * std::log(hi / lo);
  }
  // Scaled by the extremes so that the powers cannot overflow.
  const Eigen::ArrayXd up = (lambda.array() / hi).pow(p);
  const Eigen::ArrayXd down = (lo / lambda.array()).pow(p);
  const double s_up = up.sum(), s_down = down.sum();
  *dlambda = 0.5 * (up / s_up - down / s_down).matrix();
  dlambda->array() /= lambda.array();
  return 0.5 * std::log(hi / lo) +
         (std::log(s_up) + std::log(s_down)) / (2 * p);
}

// The criterion of the column-scaled base regressor on a time grid, plus a
// penalty on limit violations, as a function of the Fourier coefficients
// x = [a (n x L, column-major); b (n x L); q0 (n, only when the start is
// free)]. a and b are first projected onto "at rest at t = 0"; with a fixed
// start q_s, q0 = q_s + sum_l b_l / (omega_f l) so that q(0) = q_s.
class Criterion : public ceres::FirstOrderFunction {
 public:
  Criterion(const RobotModel& model,
            const ExcitationOptions& options,
            const BaseParameters& base,
            double sharpness)
      : model_(model),
        kind_(options.criterion),
        base_(base),
        start_(options.start),
        omega_(2 * M_PI / options.period),
        L_(options.harmonics),
        grid_(options.grid),
        penalty_(options.penalty),
        sharpness_(sharpness),
        workspace_(options.workspace),
        clearance_(options.workspace_clearance),
        n_(model.num_joints()),
        ws_(model),
        Y_(model.num_joints(), model.num_parameters()),
        sin_(options.grid, options.harmonics),
        cos_(options.grid, options.harmonics) {
    const DriveModel& drive = model.drive();
    if (drive.coulomb) {
      const int offset = int(drive.rotor_inertia) + int(drive.viscous);
      for (int k = 0; k < n_; ++k) {
        coulomb_columns_.push_back(10 * n_ + k * drive.num_per_joint() +
                                   offset);
        // Below 5 % of the slowest coupled joint's limit the sign is smooth.
        double speed = std::numeric_limits<double>::infinity();
        for (const auto& [joint, weight] : model.drive_direction_entries(k)) {
          speed = std::min(speed,
                           model.joint(joint).limits.qd_max / std::abs(weight));
        }
        coulomb_speeds_.push_back(std::isfinite(speed) ? 0.05 * speed : 0.05);
      }
    }
    // Torque limits under the nominal parameters: tau = Y pi, with Y the
    // regressor the criterion computes anyway.
    if (options.torque_limits && model.parameters()) {
      tau_limit_.resize(n_);
      for (int i = 0; i < n_; ++i) {
        tau_limit_(i) = model.joint(i).limits.tau_max / options.torque_margin;
      }
      if (tau_limit_.array().isFinite().any()) {
        pi_ = model.ToVector(*model.parameters());
      }
    }
    const double T = 2 * M_PI / omega_;
    for (int k = 0; k < grid_; ++k) {
      // Off the rest points, where sign(qd) jumps.
      const double t = T * (k + 0.5) / grid_;
      for (int l = 1; l <= L_; ++l) {
        sin_(k, l - 1) = std::sin(omega_ * l * t);
        cos_(k, l - 1) = std::cos(omega_ * l * t);
      }
    }
  }

  int NumParameters() const override {
    return 2 * n_ * L_ + (start_.size() == 0 ? n_ : 0);
  }

  bool Evaluate(const double* parameters,
                double* cost,
                double* gradient) const override {
    const int n = n_, L = L_, r = base_.rank, G = grid_;
    const Eigen::VectorXd x =
        Project(Eigen::Map<const Eigen::VectorXd>(parameters, NumParameters()));
    const Eigen::Map<const Eigen::MatrixXd> a(x.data(), n, L);
    const Eigen::Map<const Eigen::MatrixXd> b(x.data() + n * L, n, L);
    const Eigen::VectorXd q0 = Offset(x);
    // States on the grid.
    Eigen::MatrixXd Q(G, n), Qd(G, n), Qdd(G, n);
    for (int k = 0; k < G; ++k) {
      for (int i = 0; i < n; ++i) {
        double q = q0(i), qd = 0, qdd = 0;
        for (int l = 1; l <= L; ++l) {
          const double w = omega_ * l, s = sin_(k, l - 1), c = cos_(k, l - 1);
          q += (a(i, l - 1) * s - b(i, l - 1) * c) / w;
          qd += a(i, l - 1) * c + b(i, l - 1) * s;
          qdd += w * (-a(i, l - 1) * s + b(i, l - 1) * c);
        }
        Q(k, i) = q;
        Qd(k, i) = qd;
        Qdd(k, i) = qdd;
      }
    }
    Eigen::MatrixXd W(G * n, r);
    const bool torques = pi_.size() > 0;
    Eigen::MatrixXd Tau(torques ? G : 0, n);
    for (int k = 0; k < G; ++k) {
      W.middleRows(k * n, n) = BaseRows(Q.row(k), Qd.row(k), Qdd.row(k));
      if (torques) Tau.row(k) = (Y_ * pi_).transpose();
    }
    const Eigen::VectorXd norms2 = W.colwise().squaredNorm().transpose();
    if ((norms2.array() <= 0).any()) return false;  // Ceres steps back
    const Eigen::VectorXd norms = norms2.cwiseSqrt();
    const Eigen::MatrixXd Ws = W * norms.cwiseInverse().asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Ws.transpose() *
                                                             Ws);
    const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
    if (!(lambda(0) > 0)) return false;
    // f, and df/dlambda; d lambda_i = 2 v_i^T Ws^T dWs v_i.
    double f = 0.0;
    Eigen::VectorXd df_dlambda;
    if (kind_ == ExcitationCriterion::kConditionNumber) {
      f = SoftLogConditionNumber(lambda, sharpness_, &df_dlambda);
    } else {
      f = -lambda.array().log().sum();
      df_dlambda = -lambda.cwiseInverse();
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
    // Workspace: its gradient in q directly; torques: the weight of each
    // d tau_i, applied below where the regressor's state derivatives are.
    Eigen::MatrixXd tau_weight = Eigen::MatrixXd::Zero(Tau.rows(), n);
    for (int k = 0; k < G; ++k) {
      if (workspace_.active()) {
        Eigen::VectorXd gq = Eigen::VectorXd::Zero(n);
        pen += WorkspacePenalty(model_, workspace_, Q.row(k).transpose(),
                                clearance_, gq);
        gQ.row(k) += penalty_ * gq.transpose();
      }
      for (int i = 0; torques && i < n; ++i) {
        const double limit = tau_limit_(i);
        if (!std::isfinite(limit)) continue;
        const double excess = std::abs(Tau(k, i)) - 0.95 * limit;
        if (excess <= 0) continue;
        pen += excess * excess / (limit * limit);
        tau_weight(k, i) = penalty_ * 2 * excess / (limit * limit) *
                           (Tau(k, i) > 0 ? 1.0 : -1.0);
      }
    }
    *cost = f + penalty_ * pen;
    if (gradient == nullptr) return true;

    const Eigen::MatrixXd G_s = 2.0 * Ws * eig.eigenvectors() *
                                df_dlambda.asDiagonal() *
                                eig.eigenvectors().transpose();
    // Column c of Ws is w_c / |w_c|: d u = (1 - u u^T) dw / |w|.
    Eigen::MatrixXd GW(G * n, r);
    for (int c = 0; c < r; ++c) {
      const auto u = Ws.col(c);
      GW.col(c) = (G_s.col(c) - u * u.dot(G_s.col(c))) / norms(c);
    }
    // q and qd: forward differences of the regressor at each state (what
    // the gradient needs is only a descent direction's accuracy, and a
    // central difference would cost twice as much); qdd: Y is linear in it,
    // so a unit step is exact.
    constexpr double h = 1e-7;
    for (int k = 0; k < G; ++k) {
      const auto Gk = GW.middleRows(k * n, n);
      const auto Wk = W.middleRows(k * n, n);
      Eigen::RowVectorXd q = Q.row(k), qd = Qd.row(k), qdd = Qdd.row(k);
      // The torque penalty's share of the last BaseRows' change (Y_ holds
      // the perturbed regressor).
      const bool weighted = torques && !tau_weight.row(k).isZero();
      auto dtau = [&] {
        return weighted ? tau_weight.row(k).dot((Y_ * pi_).transpose() -
                                                Tau.row(k))
                        : 0.0;
      };
      for (int i = 0; i < n; ++i) {
        const double hq = h * std::max(1.0, std::abs(q(i)));
        const double hqd = h * std::max(1.0, std::abs(qd(i)));
        q(i) += hq;
        gQ(k, i) += Gk.cwiseProduct(BaseRows(q, qd, qdd) - Wk).sum() / hq;
        gQ(k, i) += dtau() / hq;
        q(i) = Q(k, i);
        qd(i) += hqd;
        gQd(k, i) += Gk.cwiseProduct(BaseRows(q, qd, qdd) - Wk).sum() / hqd;
        gQd(k, i) += dtau() / hqd;
        qd(i) = Qd(k, i);
        qdd(i) += 1.0;
        gQdd(k, i) += Gk.cwiseProduct(BaseRows(q, qd, qdd) - Wk).sum();
        gQdd(k, i) += dtau();
        qdd(i) = Qdd(k, i);
      }
    }
    // Through the series to the coefficients, then the projection.
    const bool fixed_start = start_.size() != 0;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(NumParameters());
    const Eigen::VectorXd gQ_total = gQ.colwise().sum().transpose();
    for (int k = 0; k < G; ++k) {
      for (int l = 1; l <= L; ++l) {
        const double w = omega_ * l, s = sin_(k, l - 1), c = cos_(k, l - 1);
        for (int i = 0; i < n; ++i) {
          g(i + n * (l - 1)) +=
              gQ(k, i) * s / w + gQd(k, i) * c - gQdd(k, i) * w * s;
          g(n * L + i + n * (l - 1)) +=
              -gQ(k, i) * c / w + gQd(k, i) * s + gQdd(k, i) * w * c;
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      if (fixed_start) {
        // q0 = q_s + sum_l b_l / (omega l) moves every q with b.
        for (int l = 1; l <= L; ++l) {
          g(n * L + i + n * (l - 1)) += gQ_total(i) / (omega_ * l);
        }
      } else {
        g(2 * n * L + i) = gQ_total(i);
      }
    }
    Eigen::Map<Eigen::VectorXd>(gradient, NumParameters()) = Project(g);
    return true;
  }

  // Orthogonal projection of a and b onto sum_l a_il = 0 and
  // sum_l l b_il = 0 (q0 untouched).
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

  // q0 of projected coefficients.
  Eigen::VectorXd Offset(const Eigen::VectorXd& x) const {
    if (start_.size() == 0) return x.tail(n_);
    Eigen::VectorXd q0 = start_;
    for (int l = 1; l <= L_; ++l) {
      q0 += Eigen::Map<const Eigen::VectorXd>(x.data() + n_ * L_ + n_ * (l - 1),
                                              n_) /
            (omega_ * l);
    }
    return q0;
  }

  Eigen::VectorXd Pack(const FourierTrajectory& tr) const {
    Eigen::VectorXd x(NumParameters());
    x.head(2 * n_ * L_) << Eigen::Map<const Eigen::VectorXd>(tr.a.data(),
                                                             n_ * L_),
        Eigen::Map<const Eigen::VectorXd>(tr.b.data(), n_ * L_);
    if (start_.size() == 0) x.tail(n_) = tr.q0;
    return x;
  }

  FourierTrajectory Unpack(const Eigen::VectorXd& raw) const {
    const Eigen::VectorXd x = Project(raw);
    FourierTrajectory tr;
    tr.omega_f = omega_;
    tr.a = Eigen::Map<const Eigen::MatrixXd>(x.data(), n_, L_);
    tr.b = Eigen::Map<const Eigen::MatrixXd>(x.data() + n_ * L_, n_, L_);
    tr.q0 = Offset(x);
    return tr;
  }

 private:
  Eigen::MatrixXd BaseRows(const Eigen::RowVectorXd& q,
                           const Eigen::RowVectorXd& qd,
                           const Eigen::RowVectorXd& qdd) const {
    ComputeRegressor(
        model_, q.transpose(), qd.transpose(), qdd.transpose(), &ws_, Y_);
    // sign(u_k.qd) -> tanh(u_k.qd / v_k): the criterion on a grid would
    // otherwise jump whenever a grid state's velocity changes sign, which
    // stops the line search.
    for (std::size_t k = 0; k < coulomb_columns_.size(); ++k) {
      double motor_qd = 0.0;
      for (const auto& [joint, weight] : model_.drive_direction_entries(k)) {
        motor_qd += weight * qd(joint);
      }
      const double smooth = std::tanh(motor_qd / coulomb_speeds_[k]);
      for (const auto& [joint, weight] : model_.drive_direction_entries(k)) {
        Y_(joint, coulomb_columns_[k]) = smooth * weight;
      }
    }
    return BaseRegressor(base_, Y_);
  }

  const RobotModel& model_;
  ExcitationCriterion kind_;
  const BaseParameters& base_;
  Eigen::VectorXd start_;  // empty: q0 is free
  double omega_;
  int L_, grid_;
  double penalty_, sharpness_;
  WorkspaceLimits workspace_;
  double clearance_;
  Eigen::VectorXd tau_limit_;  // per joint, margin applied
  Eigen::VectorXd pi_;         // nominal parameters; empty: no torque term
  int n_;
  mutable RegressorWorkspace ws_;
  mutable Eigen::MatrixXd Y_;
  Eigen::MatrixXd sin_, cos_;         // grid x L
  std::vector<int> coulomb_columns_;  // per motor, when the model has fc
  std::vector<double> coulomb_speeds_;
};

class Progress : public ceres::IterationCallback {
 public:
  // `done`: iterations of this restart's earlier stages.
  Progress(const ExcitationProgress& callback, int restart, int done)
      : callback_(callback), restart_(restart), done_(done) {}
  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override {
    if (callback_ && summary.iteration > 0) {
      callback_(restart_, done_ + summary.iteration, summary.cost);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const ExcitationProgress& callback_;
  int restart_, done_;
};

}  // namespace

void CheckExcitationOptions(const RobotModel& model,
                            const ExcitationOptions& options) {
  IDENT_THROW_UNLESS(options.period > 0 && std::isfinite(options.period),
                     "--period: expected a positive time, got ",
                     options.period);
  IDENT_THROW_UNLESS(options.grid >= 10,
                     "--grid: expected at least 10 states, got ",
                     options.grid);
  IDENT_THROW_UNLESS(options.restarts >= 1,
                     "--restarts: expected at least 1, got ",
                     options.restarts);
  IDENT_THROW_UNLESS(options.max_iterations >= 1,
                     "--iterations: expected at least 1, got ",
                     options.max_iterations);
  if (options.start.size() != 0) {
    IDENT_THROW_UNLESS(options.start.size() == model.num_joints(),
                       "--start: expected ",
                       model.num_joints(),
                       " joint values, got ",
                       options.start.size());
  }
  IDENT_THROW_UNLESS(options.torque_margin >= 1 &&
                         std::isfinite(options.torque_margin),
                     "--torque-margin: expected a factor >= 1, got ",
                     options.torque_margin);
  const WorkspaceLimits& w = options.workspace;
  IDENT_THROW_UNLESS(!w.floor || std::isfinite(*w.floor),
                     "--floor: expected a finite height [m], got ",
                     w.floor.value_or(0.0));
  if (w.box) {
    IDENT_THROW_UNLESS(
        w.box->min().allFinite() && w.box->max().allFinite() &&
            (w.box->max() - w.box->min()).minCoeff() > 0,
        "--box: expected finite xmin,ymin,zmin,xmax,ymax,zmax with each min "
        "below its max, got (",
        w.box->min().transpose(), ") to (", w.box->max().transpose(), ")");
  }
  IDENT_THROW_UNLESS(w.first_link >= 1 && w.first_link <= model.num_joints(),
                     "--workspace-from-link: expected the first constrained link in 1..",
                     model.num_joints(), ", got ", w.first_link);
  IDENT_THROW_UNLESS(options.workspace_clearance >= 0 &&
                         std::isfinite(options.workspace_clearance),
                     "--clearance: expected a length >= 0 [m], got ",
                     options.workspace_clearance);
  if (options.start.size() != 0 && w.active()) {
    const WorkspaceMargins m = WorkspaceMarginsAt(model, w, options.start);
    IDENT_THROW_UNLESS(
        m.Holds(),
        "start: expected a configuration inside the workspace limits, got "
        "one ",
        m.floor < 0  ? internal::StrCat(-m.floor, " m below the floor")
        : m.box < 0 ? internal::StrCat(-m.box, " m outside the box")
                    : internal::StrCat(
                          "with links '",
                          model.body_name(m.closest_bodies.first), "' and '",
                          model.body_name(m.closest_bodies.second), "' ",
                          -m.self_collision,
                          " m closer than the link distance"));
  }
}

double TorqueMarginAt(const RobotModel& model,
                      const ExcitationOptions& options,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      InverseDynamicsWorkspace* ws,
                      int* joint) {
  double margin = std::numeric_limits<double>::infinity();
  if (!options.torque_limits || !model.parameters()) return margin;
  const int n = model.num_joints();
  Eigen::VectorXd tau(n);
  InverseDynamics(model, *model.parameters(), q, qd, qdd, ws, tau);
  for (int i = 0; i < n; ++i) {
    const double m =
        model.joint(i).limits.tau_max / options.torque_margin - std::abs(tau(i));
    if (m < margin) {
      margin = m;
      if (joint != nullptr) *joint = i;
    }
  }
  return margin;
}

double TorqueMargin(const RobotModel& model,
                    const ExcitationOptions& options,
                    const FourierTrajectory& trajectory,
                    int samples,
                    int* joint) {
  double margin = std::numeric_limits<double>::infinity();
  if (joint != nullptr) *joint = -1;
  if (!options.torque_limits || !model.parameters()) return margin;
  const int n = model.num_joints();
  bool limited = false;
  for (int i = 0; i < n; ++i) {
    limited = limited || std::isfinite(model.joint(i).limits.tau_max);
  }
  if (!limited) return margin;
  InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int k = 0; k <= samples; ++k) {
    trajectory.Evaluate(trajectory.period() * k / samples, q, qd, qdd);
    int at = -1;
    const double m = TorqueMarginAt(model, options, q, qd, qdd, &ws, &at);
    if (m < margin) {
      margin = m;
      if (joint != nullptr) *joint = at;
    }
  }
  return margin;
}

bool DesignLimitsHold(const RobotModel& model,
                      const ExcitationOptions& options,
                      const FourierTrajectory& trajectory,
                      int samples) {
  return CheckLimits(model, trajectory, samples).Holds() &&
         CheckWorkspace(model, options.workspace, trajectory, samples)
             .Holds() &&
         TorqueMargin(model, options, trajectory, samples) >= 0;
}

namespace {

// What a trajectory still breaks of the design's limits: how many kinds,
// and "self-collision of bodies 1 and 3 by 0.078 m, floor by 0.02 m".
struct Broken {
  int kinds = 0;
  std::string text;
};

Broken BrokenLimits(const RobotModel& model,
                    const ExcitationOptions& options,
                    const FourierTrajectory& trajectory,
                    int samples) {
  Broken out;
  auto add = [&](const std::string& what, double margin, const char* unit) {
    if (margin >= 0) return;
    out.text += internal::StrCat(out.kinds ? ", " : "", what, " by ",
                                 -margin, unit);
    ++out.kinds;
  };
  auto joint = [&](const char* limit, int i) {
    return i < 0 ? std::string("the ") + limit + " limits"
                 : internal::StrCat("the ", limit, " limit of joint '",
                                    model.joint(i).name, "'");
  };
  auto frame = [&](const char* limit, int f) {
    if (f < 0) return std::string(limit);
    return internal::StrCat(limit, f > model.num_joints()
                                       ? std::string(" (at the flange)")
                                       : " (at link '" + model.body_name(f) +
                                             "')");
  };
  const LimitMargins joints = CheckLimits(model, trajectory, samples);
  add(joint("position", joints.q_joint), joints.q, " rad");
  add(joint("velocity", joints.qd_joint), joints.qd, " rad/s");
  add(joint("acceleration", joints.qdd_joint), joints.qdd, " rad/s^2");
  const WorkspaceMargins w =
      CheckWorkspace(model, options.workspace, trajectory, samples);
  add(frame("the floor", w.floor_frame), w.floor, " m");
  add(frame("the box", w.box_frame), w.box, " m");
  if (w.self_collision < 0 && w.closest_bodies.first >= 0) {
    add(internal::StrCat("self-collision of links '",
                         model.body_name(w.closest_bodies.first), "' and '",
                         model.body_name(w.closest_bodies.second), "'"),
        w.self_collision, " m");
  } else {
    add("self-collision", w.self_collision, " m");
  }
  int tau_joint = -1;
  const double tau =
      TorqueMargin(model, options, trajectory, samples, &tau_joint);
  add(joint("torque", tau_joint), tau, " N m");
  return out;
}

}  // namespace

bool ShrinkIntoLimits(const RobotModel& model,
                      const ExcitationOptions& options,
                      int samples,
                      FourierTrajectory* trajectory) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (DesignLimitsHold(model, options, *trajectory, samples)) return true;
    // Each harmonic's amplitude 3 % down about the centre, or about the
    // fixed start: q(0) = q0 - sum_l b_l / (omega l) stays put.
    if (options.start.size() != 0) {
      for (int l = 1; l <= trajectory->num_harmonics(); ++l) {
        trajectory->q0 -= 0.03 * trajectory->b.col(l - 1) /
                          (trajectory->omega_f * l);
      }
    }
    trajectory->a *= 0.97;
    trajectory->b *= 0.97;
  }
  return DesignLimitsHold(model, options, *trajectory, samples);
}

double ExcitationCost(const RobotModel& model,
                      const ExcitationOptions& options,
                      const FourierTrajectory& trajectory,
                      double sharpness,
                      Eigen::VectorXd* gradient) {
  CheckExcitationOptions(model, options);
  const BaseParameters base = ComputeBaseParameters(model);
  ExcitationOptions o = options;
  o.harmonics = trajectory.num_harmonics();
  o.period = trajectory.period();
  const Criterion criterion(model, o, base, sharpness);
  const Eigen::VectorXd x = criterion.Pack(trajectory);
  double cost = std::numeric_limits<double>::quiet_NaN();
  if (gradient != nullptr) gradient->resize(x.size());
  criterion.Evaluate(
      x.data(), &cost, gradient != nullptr ? gradient->data() : nullptr);
  return cost;
}

ExcitationResult DesignExcitation(const RobotModel& model,
                                  const ExcitationOptions& options,
                                  const ExcitationProgress& progress) {
  CheckExcitationOptions(model, options);
  const double omega = 2 * M_PI / options.period;
  const BaseParameters base = ComputeBaseParameters(model);
  // The condition number is minimised through smooth surrogates of rising
  // sharpness (each from the last one's end): L-BFGS stalls on the exact,
  // non-smooth max/min eigenvalue ratio.
  const std::vector<double> sharpness =
      options.criterion == ExcitationCriterion::kConditionNumber
          ? std::vector<double>{4.0, 16.0, 64.0}
          : std::vector<double>{std::numeric_limits<double>::infinity()};
  ExcitationOptions exact = options;
  exact.penalty = 0.0;
  // Restarts on every core: each its own criteria (their scratch memory),
  // progress reported one line at a time; the outcomes kept by restart.
  struct Outcome {
    bool inside = false;
    FourierTrajectory trajectory;
    double value = std::numeric_limits<double>::infinity();
    int iterations = 0;
    std::string message;
    std::exception_ptr error;
    Broken broken;  // what the trajectory still breaks when not inside
  };
  std::vector<Outcome> outcomes(options.restarts);
  std::mutex progress_mutex;
  const ExcitationProgress reported =
      progress ? ExcitationProgress([&](int restart, int iteration,
                                        double cost) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(restart, iteration, cost);
      })
               : ExcitationProgress();
  std::atomic<int> next{0};
  auto run_restarts = [&] {
    const Criterion unpenalised(
        model, exact, base, std::numeric_limits<double>::infinity());
    for (int restart; (restart = next++) < options.restarts;) {
      Outcome& out = outcomes[restart];
      try {
        // Feasible random start (this also checks the limits, harmonics).
        const FourierTrajectory start =
            RandomFeasibleTrajectory(model,
                                     options.harmonics,
                                     omega,
                                     options.seed + 7919u * restart,
                                     options.start);
        Eigen::VectorXd x = unpenalised.Pack(start);
        for (const double p : sharpness) {
          ceres::GradientProblem problem(new Criterion(model, options, base, p));
          ceres::GradientProblemSolver::Options solver;
          solver.line_search_direction_type = ceres::LBFGS;
          solver.max_num_iterations = std::max(
              1, options.max_iterations / static_cast<int>(sharpness.size()));
          solver.logging_type = ceres::SILENT;
          solver.function_tolerance = 1e-12;
          solver.parameter_tolerance = 1e-12;
          Progress callback(reported, restart, out.iterations);
          solver.callbacks.push_back(&callback);
          ceres::GradientProblemSolver::Summary summary;
          ceres::Solve(solver, problem, x.data(), &summary);
          out.iterations += static_cast<int>(summary.iterations.size());
          out.message = summary.BriefReport();
        }
        out.trajectory = unpenalised.Unpack(x);
        if (!ShrinkIntoLimits(model, options, 20 * options.grid,
                              &out.trajectory)) {
          out.broken =
              BrokenLimits(model, options, out.trajectory, 20 * options.grid);
          continue;
        }
        // The exact criterion (no penalty) of what is exported.
        const Eigen::VectorXd y = unpenalised.Pack(out.trajectory);
        out.inside = unpenalised.Evaluate(y.data(), &out.value, nullptr);
      } catch (...) {
        out.error = std::current_exception();
      }
    }
  };
  const int cores =
      std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int threads = std::min(options.restarts,
                               options.threads > 0 ? options.threads : cores);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run_restarts);
  run_restarts();
  for (std::thread& t : pool) t.join();
  // In restart order, as one thread would have: the first error, the best
  // value (the earliest of equal ones).
  ExcitationResult best;
  best.criterion = std::numeric_limits<double>::infinity();
  for (const Outcome& out : outcomes) {
    if (out.error) std::rethrow_exception(out.error);
    if (out.inside && out.value < best.criterion) {
      best.trajectory = out.trajectory;
      best.criterion = out.value;
      best.iterations = out.iterations;
      best.message = out.message;
    }
  }
  if (!std::isfinite(best.criterion)) {
    // The binding limits of the restart that broke the fewest kinds.
    int closest = -1;
    for (int r = 0; r < options.restarts; ++r) {
      if (outcomes[r].broken.kinds > 0 &&
          (closest < 0 ||
           outcomes[r].broken.kinds < outcomes[closest].broken.kinds)) {
        closest = r;
      }
    }
    throw InfeasibleExcitation(
        closest < 0
            ? std::string("excitation design: no restart ended inside the "
                          "limits")
            : internal::StrCat("excitation design: no restart ended inside "
                               "the limits; the closest (restart ",
                               closest + 1, " of ", options.restarts,
                               ") still breaks ",
                               outcomes[closest].broken.text),
        outcomes[std::max(closest, 0)].trajectory);
  }
  return best;
}

}  // namespace ident
