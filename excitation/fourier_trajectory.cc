#include "excitation/fourier_trajectory.h"

#include <cmath>
#include <random>

#include "ident/support/error.h"

namespace ident {

void FourierTrajectory::Evaluate(double t,
                                 Eigen::Ref<Eigen::VectorXd> q,
                                 Eigen::Ref<Eigen::VectorXd> qd,
                                 Eigen::Ref<Eigen::VectorXd> qdd) const {
  q = q0;
  qd.setZero();
  qdd.setZero();
  for (int l = 1; l <= num_harmonics(); ++l) {
    const double w = omega_f * l;
    const double s = std::sin(w * t), c = std::cos(w * t);
    q += (a.col(l - 1) * s - b.col(l - 1) * c) / w;
    qd += a.col(l - 1) * c + b.col(l - 1) * s;
    qdd += w * (-a.col(l - 1) * s + b.col(l - 1) * c);
  }
}

JointLog FourierTrajectory::Sample(double rate_hz) const {
  const int n = num_joints();
  const Eigen::Index N =
      static_cast<Eigen::Index>(std::llround(period() * rate_hz)) + 1;
  JointLog log = JointLog::Trajectory(N, n);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    log.t(k) = k / rate_hz;
    Evaluate(log.t(k), q, qd, qdd);
    log.q.row(k) = q.transpose();
    log.qd.row(k) = qd.transpose();
    log.qdd.row(k) = qdd.transpose();
  }
  return log;
}

void MakeRestAtEnds(FourierTrajectory* tr) {
  const int L = tr->num_harmonics();
  // a -> a - mean(a) makes sum a = 0; b -> b - (sum l b / sum l^2) l makes
  // sum l b = 0: each the orthogonal projection onto its constraint.
  Eigen::VectorXd l(L);
  for (int k = 0; k < L; ++k) l(k) = k + 1;
  for (int i = 0; i < tr->num_joints(); ++i) {
    tr->a.row(i).array() -= tr->a.row(i).mean();
    const double c = tr->b.row(i).dot(l) / l.squaredNorm();
    tr->b.row(i) -= c * l.transpose();
  }
}

LimitMargins CheckLimits(const RobotModel& model,
                         const FourierTrajectory& tr,
                         int samples) {
  const int n = model.num_joints();
  LimitMargins m;
  m.q = m.qd = m.qdd = std::numeric_limits<double>::infinity();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int k = 0; k <= samples; ++k) {
    tr.Evaluate(tr.period() * k / samples, q, qd, qdd);
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.joint(i).limits;
      auto keep = [i](double margin, double* smallest, int* joint) {
        if (margin < *smallest) {
          *smallest = margin;
          *joint = i;
        }
      };
      keep(std::min(q(i) - l.q_min, l.q_max - q(i)), &m.q, &m.q_joint);
      keep(l.qd_max - std::abs(qd(i)), &m.qd, &m.qd_joint);
      keep(l.qdd_max - std::abs(qdd(i)), &m.qdd, &m.qdd_joint);
    }
  }
  return m;
}

FourierTrajectory RandomFeasibleTrajectory(const RobotModel& model,
                                           int harmonics,
                                           double omega_f,
                                           std::uint32_t seed,
                                           const Eigen::VectorXd& start) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(harmonics >= 2,
                     "--harmonics: expected at least 2 (rest ",
                     "at the ends takes two constraints), got ",
                     harmonics);
  IDENT_THROW_UNLESS(omega_f > 0 && std::isfinite(omega_f),
                     "base frequency: expected a positive number, got ",
                     omega_f);
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = model.joint(i).limits;
    IDENT_THROW_UNLESS(l.q_max > l.q_min,
                       "joint '",
                       model.joint(i).name,
                       "' limits.q: expected a range, got [",
                       l.q_min,
                       ", ",
                       l.q_max,
                       "]");
    IDENT_THROW_UNLESS(l.qd_max > 0 && l.qdd_max > 0,
                       "joint '",
                       model.joint(i).name,
                       "' limits: expected positive qd and qdd limits");
  }
  const bool fixed_start = start.size() != 0;
  if (fixed_start) {
    IDENT_THROW_UNLESS(start.size() == n,
                       "start: expected ",
                       n,
                       " joint values, got ",
                       start.size());
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.joint(i).limits;
      IDENT_THROW_UNLESS(start(i) > l.q_min && start(i) < l.q_max,
                         "start: joint '",
                         model.joint(i).name,
                         "' expected inside its position limits (",
                         l.q_min,
                         ", ",
                         l.q_max,
                         "), got ",
                         start(i));
    }
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  FourierTrajectory tr;
  tr.omega_f = omega_f;
  tr.q0.resize(n);
  tr.a.resize(n, harmonics);
  tr.b.resize(n, harmonics);
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = model.joint(i).limits;
    tr.q0(i) = 0.5 * (l.q_min + l.q_max);
    for (int k = 0; k < harmonics; ++k) {
      tr.a(i, k) = normal(rng);
      tr.b(i, k) = normal(rng);
    }
  }
  MakeRestAtEnds(&tr);
  // With a fixed start, q0 puts q(0) there; scaling a and b then scales the
  // motion about the start.
  auto place_start = [&] {
    if (!fixed_start) return;
    tr.q0 = start;
    for (int l = 1; l <= harmonics; ++l) {
      tr.q0 += tr.b.col(l - 1) / (omega_f * l);
    }
  };
  place_start();
  // The sampled grid resolves each period of the highest harmonic with 40
  // points; scale each joint so that its worst ratio to a limit is 0.95.
  const int grid = 20 * harmonics * 2;
  Eigen::VectorXd q(n), qd(n), qdd(n);
  Eigen::VectorXd worst = Eigen::VectorXd::Zero(n);
  for (int k = 0; k <= grid; ++k) {
    tr.Evaluate(tr.period() * k / grid, q, qd, qdd);
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.joint(i).limits;
      const double centre = fixed_start ? start(i) : tr.q0(i);
      const double room = q(i) > centre ? l.q_max - centre : centre - l.q_min;
      double ratio = std::abs(q(i) - centre) / room;
      if (std::isfinite(l.qd_max))
        ratio = std::max(ratio, std::abs(qd(i)) / l.qd_max);
      if (std::isfinite(l.qdd_max)) {
        ratio = std::max(ratio, std::abs(qdd(i)) / l.qdd_max);
      }
      worst(i) = std::max(worst(i), ratio);
    }
  }
  for (int i = 0; i < n; ++i) {
    if (worst(i) > 0) {
      tr.a.row(i) *= 0.95 / worst(i);
      tr.b.row(i) *= 0.95 / worst(i);
    }
  }
  place_start();
  return tr;
}

}  // namespace ident
