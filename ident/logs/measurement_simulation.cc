#include "ident/logs/measurement_simulation.h"

#include <cmath>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/support/error.h"
#include "ident/support/internal/atomic_file.h"

namespace ident {
namespace {

Eigen::VectorXd PerJoint(const Eigen::VectorXd& v, int n, const char* what) {
  if (v.size() == 0) return Eigen::VectorXd::Zero(n);
  IDENT_THROW_UNLESS(v.size() == 1 || v.size() == n,
                     what,
                     ": expected 1 or ",
                     n,
                     " values, got ",
                     v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    IDENT_THROW_UNLESS(v(i) >= 0 && std::isfinite(v(i)),
                       what,
                       ": expected non-negative finite values, got ",
                       v(i));
  }
  return v.size() == 1 ? Eigen::VectorXd::Constant(n, v(0)) : v;
}

JointLog EveryKth(const JointLog& in, int k) {
  JointLog out = in;
  const Eigen::Index rows = (in.num_samples() + k - 1) / k;
  auto pick = [&](const Eigen::MatrixXd& m) {
    Eigen::MatrixXd r(rows, m.cols());
    for (Eigen::Index i = 0; i < rows; ++i) r.row(i) = m.row(i * k);
    return r;
  };
  out.t.resize(rows);
  for (Eigen::Index i = 0; i < rows; ++i) out.t(i) = in.t(i * k);
  out.q = pick(in.q);
  if (in.has_velocity) out.qd = pick(in.qd);
  if (in.has_acceleration) out.qdd = pick(in.qdd);
  if (in.has_torque) out.tau = pick(in.tau);
  return out;
}

}  // namespace

SimulatedLog SimulateMeasurements(const RobotModel& model,
                                  const DynamicParameters& truth,
                                  const JointLog& rows,
                                  const SimulationOptions& options,
                                  const MeasurementNoise& noise) {
  CheckClockImperfections(options.clock);
  // A clock with jitter or missed cycles samples the trajectory at its own
  // instants (its own seed, so the noise draws stay those of a clean clock).
  const JointLog trajectory =
      options.clock.any() ? SampleOnClock(rows, options.clock, options.seed + 7919)
                          : rows;
  const int n = model.num_joints();
  const Eigen::Index N = trajectory.num_samples();
  IDENT_THROW_UNLESS(trajectory.has_velocity && trajectory.has_acceleration,
                     "trajectory: expected columns qd1..qd",
                     n,
                     " and qdd1..qdd",
                     n,
                     ", got positions only");
  IDENT_THROW_UNLESS(N >= 2, "trajectory: expected at least 2 rows, got ", N);
  IDENT_THROW_UNLESS(options.log_every >= 1,
                     "--log-every: expected every k-th ",
                     "sample with k >= 1, got ",
                     options.log_every);
  IDENT_THROW_UNLESS(
      options.substeps >= 1, "--substeps: expected >= 1, got ", options.substeps);

  SimulatedLog out;
  JointLog& real = out.truth;
  real.t = trajectory.t;
  real.q.resize(N, n);
  real.qd.resize(N, n);
  real.qdd.resize(N, n);
  real.tau.resize(N, n);
  real.has_velocity = real.has_acceleration = real.has_torque = true;

  if (!options.closed_loop) {
    InverseDynamicsWorkspace ws(model);
    Eigen::VectorXd tau(n);
    for (Eigen::Index k = 0; k < N; ++k) {
      InverseDynamics(model,
                      truth,
                      trajectory.q.row(k).transpose(),
                      trajectory.qd.row(k).transpose(),
                      trajectory.qdd.row(k).transpose(),
                      &ws,
                      tau);
      real.tau.row(k) = tau.transpose();
    }
    real.q = trajectory.q;
    real.qd = trajectory.qd;
    real.qdd = trajectory.qdd;
  } else {
    const DynamicParameters& nominal =
        options.nominal ? *options.nominal : truth;
    Eigen::VectorXd q = trajectory.q.row(0).transpose();
    Eigen::VectorXd qd = trajectory.qd.row(0).transpose();
    const Eigen::VectorXd m_diag = MassMatrix(model, nominal, q).diagonal();
    // Critically damped at 20 rad/s on the nominal diagonal inertia.
    const Eigen::VectorXd kp =
        options.kp.size() ? PerJoint(options.kp, n, "kp") : 400.0 * m_diag;
    const Eigen::VectorXd kd =
        options.kd.size() ? PerJoint(options.kd, n, "kd") : 40.0 * m_diag;
    for (Eigen::Index k = 0; k < N; ++k) {
      const Eigen::VectorXd q_d = trajectory.q.row(k).transpose();
      const Eigen::VectorXd qd_d = trajectory.qd.row(k).transpose();
      const Eigen::VectorXd qdd_d = trajectory.qdd.row(k).transpose();
      // A digital controller: the torque is held over the sample period.
      const Eigen::VectorXd tau =
          InverseDynamics(model, nominal, q_d, qd_d, qdd_d) +
          kp.cwiseProduct(q_d - q) + kd.cwiseProduct(qd_d - qd);
      real.q.row(k) = q.transpose();
      real.qd.row(k) = qd.transpose();
      const Eigen::VectorXd qdd = ForwardDynamics(model, truth, q, qd, tau);
      real.qdd.row(k) = qdd.transpose();
      real.tau.row(k) = tau.transpose();
      if (k + 1 == N) break;
      const double h =
          (trajectory.t(k + 1) - trajectory.t(k)) / options.substeps;
      for (int s = 0; s < options.substeps; ++s) {
        auto f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
          return ForwardDynamics(model, truth, x, v, tau);
        };
        // The first stage of the first substep is the logged qdd.
        const Eigen::VectorXd a1 = s == 0 ? qdd : f(q, qd);
        const Eigen::VectorXd a2 = f(q + 0.5 * h * qd, qd + 0.5 * h * a1);
        const Eigen::VectorXd a3 =
            f(q + 0.5 * h * qd + 0.25 * h * h * a1, qd + 0.5 * h * a2);
        const Eigen::VectorXd a4 =
            f(q + h * qd + 0.5 * h * h * a2, qd + h * a3);
        q += h * qd + h * h / 6.0 * (a1 + a2 + a3);
        qd += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
      }
      IDENT_THROW_UNLESS(q.allFinite() && qd.allFinite(),
                         "closed-loop simulation: the state became non-finite "
                         "at t = ",
                         trajectory.t(k),
                         " s (gains too high for the step?)");
    }
  }

  // What the sensors report.
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  const Eigen::VectorXd q_sigma = PerJoint(noise.position_sigma, n, "--q-noise");
  const Eigen::VectorXd tau_sigma =
      PerJoint(noise.torque_sigma, n, "--tau-noise");
  const Eigen::VectorXd step = PerJoint(noise.encoder_step, n, "encoder step");
  IDENT_THROW_UNLESS(noise.outlier_fraction >= 0 && noise.outlier_fraction <= 1,
                     "--outliers: expected 0 to 1, got ",
                     noise.outlier_fraction);
  JointLog measured = real;
  for (Eigen::Index k = 0; k < N; ++k) {
    for (int i = 0; i < n; ++i) {
      double q = real.q(k, i) + q_sigma(i) * normal(rng);
      if (step(i) > 0) q = step(i) * std::round(q / step(i));
      measured.q(k, i) = q;
      measured.tau(k, i) = real.tau(k, i) + tau_sigma(i) * normal(rng);
    }
    if (noise.outlier_fraction > 0 && uniform(rng) < noise.outlier_fraction) {
      ++out.num_outliers;
      for (int i = 0; i < n; ++i) {
        const double sign =
            uniform(rng) < 0.5 && !noise.outliers_one_sided ? -1.0 : 1.0;
        measured.tau(k, i) += sign * noise.outlier_size * tau_sigma(i);
      }
    }
  }
  if (options.positions_only) {
    measured.has_velocity = measured.has_acceleration = false;
    measured.qd.resize(0, n);
    measured.qdd.resize(0, n);
  }
  out.log = EveryKth(measured, options.log_every);
  out.truth = EveryKth(real, options.log_every);
  return out;
}

void WriteLogCsv(const std::string& path, const JointLog& log) {
  AtomicFileWriter file(path);
  WriteLogCsv(file.stream(), log);
  file.Commit();
}

void WriteLogCsv(std::ostream& out,
                 const JointLog& log,
                 const std::string& torque_name) {
  const Eigen::Index n = log.q.cols();
  out.precision(17);
  out << "t";
  for (Eigen::Index i = 1; i <= n; ++i) out << ",q" << i;
  if (log.has_velocity) {
    for (Eigen::Index i = 1; i <= n; ++i) out << ",qd" << i;
  }
  if (log.has_acceleration) {
    for (Eigen::Index i = 1; i <= n; ++i) out << ",qdd" << i;
  }
  if (log.has_torque) {
    for (Eigen::Index i = 1; i <= n; ++i) out << ',' << torque_name << i;
  }
  out << "\n";
  for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
    out << log.t(k);
    for (Eigen::Index i = 0; i < n; ++i) out << ',' << log.q(k, i);
    if (log.has_velocity) {
      for (Eigen::Index i = 0; i < n; ++i) out << ',' << log.qd(k, i);
    }
    if (log.has_acceleration) {
      for (Eigen::Index i = 0; i < n; ++i) out << ',' << log.qdd(k, i);
    }
    if (log.has_torque) {
      for (Eigen::Index i = 0; i < n; ++i) out << ',' << log.tau(k, i);
    }
    out << '\n';
  }
}

}  // namespace ident
