#include "ident/dynamics/simulation.h"

#include "ident/dynamics/dynamics.h"
#include "ident/support/error.h"

namespace ident {

SimulationResult SimulateRk4(const RobotModel& model,
                             const DynamicParameters& params,
                             const Eigen::Ref<const Eigen::VectorXd>& q0,
                             const Eigen::Ref<const Eigen::VectorXd>& qd0,
                             const TorqueLaw& torque,
                             double dt,
                             int num_steps) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(dt > 0.0 && std::isfinite(dt),
                     "simulation step: expected a positive time, got ",
                     dt);
  IDENT_THROW_UNLESS(num_steps >= 0,
                     "simulation: expected a non-negative ",
                     "number of steps, got ",
                     num_steps);
  SimulationResult out;
  out.t.resize(num_steps + 1);
  out.q.resize(num_steps + 1, n);
  out.qd.resize(num_steps + 1, n);
  out.qdd.resize(num_steps + 1, n);
  out.tau.resize(num_steps + 1, n);

  auto acceleration = [&](double t,
                          const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd,
                          Eigen::VectorXd* tau) {
    *tau = torque(t, q, qd);
    return ForwardDynamics(model, params, q, qd, *tau);
  };

  Eigen::VectorXd q = q0, qd = qd0, tau;
  double t = 0.0;
  for (int k = 0;; ++k) {
    const Eigen::VectorXd a1 = acceleration(t, q, qd, &tau);
    out.t(k) = t;
    out.q.row(k) = q.transpose();
    out.qd.row(k) = qd.transpose();
    out.qdd.row(k) = a1.transpose();
    out.tau.row(k) = tau.transpose();
    if (k == num_steps) break;
    Eigen::VectorXd scratch;
    const Eigen::VectorXd q2 = q + 0.5 * dt * qd, qd2 = qd + 0.5 * dt * a1;
    const Eigen::VectorXd a2 = acceleration(t + 0.5 * dt, q2, qd2, &scratch);
    const Eigen::VectorXd q3 = q + 0.5 * dt * qd2, qd3 = qd + 0.5 * dt * a2;
    const Eigen::VectorXd a3 = acceleration(t + 0.5 * dt, q3, qd3, &scratch);
    const Eigen::VectorXd q4 = q + dt * qd3, qd4 = qd + dt * a3;
    const Eigen::VectorXd a4 = acceleration(t + dt, q4, qd4, &scratch);
    q += dt / 6.0 * (qd + 2.0 * qd2 + 2.0 * qd3 + qd4);
    qd += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    t = (k + 1) * dt;
  }
  return out;
}

}  // namespace ident
