#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <vector>

#include "ident/dynamics/chain_motion.h"
#include "ident/model/robot_model.h"

namespace ident {

/// Scratch memory for inverse dynamics (Model/Data split: the model stays
/// immutable, everything that changes per call lives here).
class InverseDynamicsWorkspace {
 public:
  explicit InverseDynamicsWorkspace(const RobotModel& model)
      : links(model.num_joints()),
        f(model.num_joints()),
        n(model.num_joints()) {}
  std::vector<LinkMotion> links;
  std::vector<Eigen::Vector3d> f;  // force on link i, link frame
  std::vector<Eigen::Vector3d> n;  // moment about origin i, link frame
};

/// Joint torques by the recursive Newton-Euler algorithm, including gravity
/// and the drive terms (rotor inertia, viscous, Coulomb, offset):
/// \f$ \tau = M(q)\ddot q + C(q,\dot q)\dot q + F(\dot q) + G(q) \f$.
/// @param[in] q, qd, qdd joint positions, velocities, accelerations (size n)
/// @throws InputError on wrong sizes or non-finite values.
Eigen::VectorXd InverseDynamics(const RobotModel& model,
                                const DynamicParameters& params,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& qdd);

/// Same, into preallocated storage, with no allocation and no checks.
void InverseDynamics(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     InverseDynamicsWorkspace* workspace,
                     Eigen::Ref<Eigen::VectorXd> tau);

/// Rigid-body part only, with a chosen gravity (zero gives C qd + M qdd).
Eigen::VectorXd RigidBodyInverseDynamics(
    const RobotModel& model,
    const DynamicParameters& params,
    const Eigen::Ref<const Eigen::VectorXd>& q,
    const Eigen::Ref<const Eigen::VectorXd>& qd,
    const Eigen::Ref<const Eigen::VectorXd>& qdd,
    const Eigen::Vector3d& gravity);

/// Drive torque: rotor inertia and friction,
/// \f$ \sum_k u_k^T (I_{a,k} u_k\ddot q + f_{v,k} u_k\dot q +
/// f_{c,k}\,\mathrm{sign}(u_k\dot q) + f_{o,k}) \f$, u_k = row k of the
/// transmission over its gear ratio (u_k = e_k without coupling).
Eigen::VectorXd DriveTorque(const RobotModel& model,
                            const DynamicParameters& params,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd);

/// Friction F(qd) = DriveTorque without the rotor inertia.
Eigen::VectorXd FrictionTorque(const RobotModel& model,
                               const DynamicParameters& params,
                               const Eigen::Ref<const Eigen::VectorXd>& qd);

/// Joint-space inertia M(q) by the composite rigid body algorithm, rotor
/// inertias included (sum_k Ia_k u_k^T u_k).
Eigen::MatrixXd MassMatrix(const RobotModel& model,
                           const DynamicParameters& params,
                           const Eigen::Ref<const Eigen::VectorXd>& q);

/// Scratch memory for M(q) and forward dynamics, so that a loop over many
/// states allocates nothing.
class ForwardDynamicsWorkspace {
 public:
  explicit ForwardDynamicsWorkspace(const RobotModel& model);
  InverseDynamicsWorkspace inverse;
  std::vector<Eigen::Matrix3d> E;  // joint transforms, parent from child
  std::vector<Eigen::Vector3d> r;
  Eigen::Matrix<double, 10, Eigen::Dynamic> Ic;  // composite bodies
  Eigen::MatrixXd M;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd zero, bias;
};

/// M(q) into preallocated storage (n x n), with no allocation and no checks.
void MassMatrix(const RobotModel& model,
                const DynamicParameters& params,
                const Eigen::Ref<const Eigen::VectorXd>& q,
                ForwardDynamicsWorkspace* workspace,
                Eigen::Ref<Eigen::MatrixXd> M);

/// The partial derivatives dM/dq_k (k = 0..n-1), exact, from the motion of
/// the world-frame joint axes and link inertias.
std::vector<Eigen::MatrixXd> MassMatrixDerivatives(
    const RobotModel& model,
    const DynamicParameters& params,
    const Eigen::Ref<const Eigen::VectorXd>& q);

/// C(q, qd) from the Christoffel symbols of the first kind,
/// \f$ C_{ij} = \sum_k \tfrac12(\partial_k M_{ij} + \partial_j M_{ik} -
/// \partial_i M_{jk})\dot q_k \f$, so that \f$ \dot M - 2C \f$ is
/// skew-symmetric.
Eigen::MatrixXd CoriolisMatrix(const RobotModel& model,
                               const DynamicParameters& params,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& qd);

/// Gravity torque G(q).
Eigen::VectorXd GravityTorque(const RobotModel& model,
                              const DynamicParameters& params,
                              const Eigen::Ref<const Eigen::VectorXd>& q);

/// Forward dynamics: qdd = M(q)^-1 (tau - C qd - F(qd) - G(q)).
/// @throws InputError if M is not positive definite (invalid parameters).
Eigen::VectorXd ForwardDynamics(const RobotModel& model,
                                const DynamicParameters& params,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& tau);

/// Same, into preallocated storage, with no allocation and no checks.
/// Returns false (qdd untouched) if M is not positive definite.
bool ForwardDynamics(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     ForwardDynamicsWorkspace* workspace,
                     Eigen::Ref<Eigen::VectorXd> qdd);

/// Kinetic energy 1/2 qd^T M(q) qd and potential energy -sum m_i g.p_ci.
double KineticEnergy(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd);
double PotentialEnergy(const RobotModel& model,
                       const DynamicParameters& params,
                       const Eigen::Ref<const Eigen::VectorXd>& q);

/// 6x6 spatial inertia [I_O, h x; -h x, m 1] of one link (link frame).
Eigen::Matrix<double, 6, 6> SpatialInertia(
    const Eigen::Matrix<double, 10, 1>& link);

}  // namespace ident
