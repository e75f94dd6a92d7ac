#pragma once

#include <Eigen/Core>
#include <functional>

#include "ident/model/robot_model.h"

namespace ident {

/// Torque applied at time t in state (q, qd).
using TorqueLaw = std::function<Eigen::VectorXd(
    double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd)>;

/// Samples of a simulated motion: row k is time t(k).
struct SimulationResult {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, qd, qdd, tau;
};

/// Integrates M(q) qdd + C qd + F(qd) + G(q) = tau(t, q, qd) with the classic
/// fixed-step fourth-order Runge-Kutta method, recording every step.
/// @param[in] dt step [s] (> 0); num_steps steps after the initial state.
SimulationResult SimulateRk4(const RobotModel& model,
                             const DynamicParameters& params,
                             const Eigen::Ref<const Eigen::VectorXd>& q0,
                             const Eigen::Ref<const Eigen::VectorXd>& qd0,
                             const TorqueLaw& torque,
                             double dt,
                             int num_steps);

}  // namespace ident
