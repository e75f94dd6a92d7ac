#include "ident/dynamics/dynamics.h"

#include <Eigen/Cholesky>

#include "ident/dynamics/kinematics.h"
#include "ident/model/rotations.h"
#include "ident/support/error.h"

namespace ident {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

double Sign(double x) { return (x > 0.0) - (x < 0.0); }

// Motion transform from the parent frame to link frame i.
Matrix6d MotionTransformToChild(const Eigen::Matrix3d& E,
                                const Eigen::Vector3d& r) {
  Matrix6d X = Matrix6d::Zero();
  X.topLeftCorner<3, 3>() = E.transpose();
  X.bottomRightCorner<3, 3>() = E.transpose();
  X.bottomLeftCorner<3, 3>() = -E.transpose() * Skew(r);
  return X;
}

// Spatial cross products: crm(v) acts on motion vectors, crf on forces.
Matrix6d Crm(const Vector6d& v) {
  Matrix6d X = Matrix6d::Zero();
  X.topLeftCorner<3, 3>() = Skew(v.head<3>());
  X.bottomRightCorner<3, 3>() = Skew(v.head<3>());
  X.bottomLeftCorner<3, 3>() = Skew(v.tail<3>());
  return X;
}
Matrix6d Crf(const Vector6d& v) { return -Crm(v).transpose(); }

void RigidBodyInverseDynamicsInto(const RobotModel& model,
                                  const DynamicParameters& params,
                                  const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                  const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                  const Eigen::Vector3d& gravity,
                                  InverseDynamicsWorkspace* ws,
                                  Eigen::Ref<Eigen::VectorXd> tau) {
  const int n = model.num_joints();
  ComputeChainMotion(model, q, qd, qdd, gravity, &ws->links);
  for (int i = 0; i < n; ++i) {
    const LinkMotion& L = ws->links[i];
    const auto p = params.links.col(i);
    const double m = p(0);
    const Eigen::Vector3d h = p.segment<3>(1);
    Eigen::Matrix3d I;
    // clang-format off
    I << p(4), p(5), p(7),
         p(5), p(6), p(8),
         p(7), p(8), p(9);
    // clang-format on
    const Eigen::Vector3d ac = L.dv + L.w.cross(L.v);  // classical accel.
    ws->f[i] = m * ac + L.dw.cross(h) + L.w.cross(L.w.cross(h));
    ws->n[i] = I * L.dw + L.w.cross(I * L.w) + h.cross(ac);
  }
  for (int i = n - 1; i >= 0; --i) {
    const Vector6d& S = model.motion_subspace(i);
    tau(i) = S.head<3>().dot(ws->n[i]) + S.tail<3>().dot(ws->f[i]);
    const int p = model.parent(i);
    if (p >= 0) {
      const LinkMotion& L = ws->links[i];
      const Eigen::Vector3d f_parent = L.E * ws->f[i];
      ws->f[p] += f_parent;
      ws->n[p] += L.E * ws->n[i] + L.r.cross(f_parent);
    }
  }
}

void AddDriveTorque(const RobotModel& model,
                    const DynamicParameters& params,
                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                    const Eigen::Ref<const Eigen::VectorXd>* qdd,
                    Eigen::Ref<Eigen::VectorXd> tau) {
  // Motor k turns at u_k.qd; its torque acts back along u_k. Through the
  // non-zero entries of u_k (one without coupling), as the regressor does.
  for (int k = 0; k < model.num_joints(); ++k) {
    const std::vector<std::pair<int, double>>& u =
        model.drive_direction_entries(k);
    double motor_qd = 0.0, motor_qdd = 0.0;
    for (const auto& [joint, weight] : u) {
      motor_qd += weight * qd(joint);
      if (qdd != nullptr) motor_qdd += weight * (*qdd)(joint);
    }
    double t = params.drive(1, k) * motor_qd +
               params.drive(2, k) * Sign(motor_qd) + params.drive(3, k);
    if (qdd != nullptr) t += params.drive(0, k) * motor_qdd;
    for (const auto& [joint, weight] : u) tau(joint) += t * weight;
  }
}

}  // namespace

Matrix6d SpatialInertia(const Eigen::Matrix<double, 10, 1>& p) {
  Matrix6d I = Matrix6d::Zero();
  I.topLeftCorner<3, 3>() = InertiaAboutOrigin(p);
  const Eigen::Matrix3d h = Skew(p.segment<3>(1));
  I.topRightCorner<3, 3>() = h;
  I.bottomLeftCorner<3, 3>() = -h;
  I.bottomRightCorner<3, 3>() = p(0) * Eigen::Matrix3d::Identity();
  return I;
}

void InverseDynamics(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     InverseDynamicsWorkspace* ws,
                     Eigen::Ref<Eigen::VectorXd> tau) {
  RigidBodyInverseDynamicsInto(
      model, params, q, qd, qdd, model.gravity(), ws, tau);
  AddDriveTorque(model, params, qd, &qdd, tau);
}

Eigen::VectorXd InverseDynamics(const RobotModel& model,
                                const DynamicParameters& params,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  CheckState(model, q, qd, qdd);
  InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd tau(model.num_joints());
  InverseDynamics(model, params, q, qd, qdd, &ws, tau);
  return tau;
}

Eigen::VectorXd RigidBodyInverseDynamics(
    const RobotModel& model,
    const DynamicParameters& params,
    const Eigen::Ref<const Eigen::VectorXd>& q,
    const Eigen::Ref<const Eigen::VectorXd>& qd,
    const Eigen::Ref<const Eigen::VectorXd>& qdd,
    const Eigen::Vector3d& gravity) {
  CheckState(model, q, qd, qdd);
  InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd tau(model.num_joints());
  RigidBodyInverseDynamicsInto(model, params, q, qd, qdd, gravity, &ws, tau);
  return tau;
}

Eigen::VectorXd DriveTorque(const RobotModel& model,
                            const DynamicParameters& params,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.num_joints());
  AddDriveTorque(model, params, qd, &qdd, tau);
  return tau;
}

Eigen::VectorXd FrictionTorque(const RobotModel& model,
                               const DynamicParameters& params,
                               const Eigen::Ref<const Eigen::VectorXd>& qd) {
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.num_joints());
  AddDriveTorque(model, params, qd, nullptr, tau);
  return tau;
}

ForwardDynamicsWorkspace::ForwardDynamicsWorkspace(const RobotModel& model)
    : inverse(model),
      E(model.num_joints()),
      r(model.num_joints()),
      Ic(10, model.num_joints()),
      M(model.num_joints(), model.num_joints()),
      llt(model.num_joints()),
      zero(Eigen::VectorXd::Zero(model.num_joints())),
      bias(model.num_joints()) {}

Eigen::MatrixXd MassMatrix(const RobotModel& model,
                           const DynamicParameters& params,
                           const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(
      q.size() == n, "q: expected ", n, " values, got ", q.size());
  ForwardDynamicsWorkspace ws(model);
  Eigen::MatrixXd M(n, n);
  MassMatrix(model, params, q, &ws, M);
  return M;
}

void MassMatrix(const RobotModel& model,
                const DynamicParameters& params,
                const Eigen::Ref<const Eigen::VectorXd>& q,
                ForwardDynamicsWorkspace* ws,
                Eigen::Ref<Eigen::MatrixXd> M) {
  const int n = model.num_joints();
  // Composite-rigid-body algorithm on the 10 parameters of each composite
  // body (a parallel-axis shift and a rotation per joint, cheaper than the
  // 6x6 congruence X^T I X).
  std::vector<Eigen::Matrix3d>& E = ws->E;
  std::vector<Eigen::Vector3d>& r = ws->r;
  for (int i = 0; i < n; ++i) model.JointTransform(i, q(i), &E[i], &r[i]);
  Eigen::Matrix<double, 10, Eigen::Dynamic>& Ic = ws->Ic;
  Ic = params.links;
  for (int i = n - 1; i >= 0; --i) {
    if (model.parent(i) < 0) continue;
    // The parent frame seen from frame i: the inverse of (E_i, r_i).
    Eigen::Isometry3d X_parent = Eigen::Isometry3d::Identity();
    X_parent.linear() = E[i].transpose();
    X_parent.translation() = -E[i].transpose() * r[i];
    Ic.col(model.parent(i)) += LinkParametersInFrame(Ic.col(i), X_parent);
  }
  // A tree's joints on different branches do not couple.
  if (!model.is_chain()) M.setZero();
  for (int i = 0; i < n; ++i) {
    // F = Ic S_i = [I_O w + h x v; m v - h x w] for S_i = [w; v].
    const Vector6d& S = model.motion_subspace(i);
    const Eigen::Matrix<double, 10, 1> p = Ic.col(i);
    const Eigen::Vector3d w = S.head<3>(), v = S.tail<3>();
    const Eigen::Vector3d h = p.segment<3>(1);
    Eigen::Vector3d moment = InertiaAboutOrigin(p) * w + h.cross(v);
    Eigen::Vector3d force = p(0) * v - h.cross(w);
    M(i, i) = w.dot(moment) + v.dot(force);
    for (int j = i; model.parent(j) >= 0; j = model.parent(j)) {
      // The force carried from frame j to its parent's.
      force = E[j] * force;
      moment = E[j] * moment + r[j].cross(force);
      const int p = model.parent(j);
      const Vector6d& Sp = model.motion_subspace(p);
      M(i, p) = M(p, i) = Sp.head<3>().dot(moment) + Sp.tail<3>().dot(force);
    }
  }
  // Rotor inertias: Ia_k u_k u_k^T over the non-zeros of each drive
  // direction u_k (one per joint without couplings).
  for (int k = 0; k < n; ++k) {
    const double Ia = params.drive(0, k);
    if (Ia == 0.0) continue;
    for (const auto& [a, wa] : model.drive_direction_entries(k)) {
      for (const auto& [b, wb] : model.drive_direction_entries(k)) {
        M(a, b) += Ia * wa * wb;
      }
    }
  }
}

std::vector<Eigen::MatrixXd> MassMatrixDerivatives(
    const RobotModel& model,
    const DynamicParameters& params,
    const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int n = model.num_joints();
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  // World-frame joint twists S_j and composite inertias Ic_l = sum_{i>=l}.
  std::vector<Vector6d> S(n);
  std::vector<Matrix6d> Ic(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& z = fk.axes[i];
    if (model.joint(i).type == JointType::kRevolute) {
      S[i] << z, fk.axis_points[i].cross(z);
    } else {
      S[i] << Eigen::Vector3d::Zero(), z;
    }
    const Eigen::Isometry3d& T = fk.link_poses[i];
    const Matrix6d X = MotionTransformToChild(T.linear(), T.translation());
    Ic[i] = X.transpose() * SpatialInertia(params.links.col(i)) * X;
  }
  for (int i = n - 1; i >= 0; --i) {
    if (model.parent(i) >= 0) Ic[model.parent(i)] += Ic[i];
  }

  // M_jl = S_j . Ic_l S_l for j on l's support (zero off it). A strict
  // ancestor k of j carries axes j, l and the bodies together (no change);
  // k from j up to l's parent turns axis l and its bodies but not axis j;
  // k in l's subtree turns only the bodies past k: dIc/dq_k = crf(S_k) Ic -
  // Ic crm(S_k); any other joint moves none of them.
  std::vector<Eigen::MatrixXd> dM(n, Eigen::MatrixXd::Zero(n, n));
  for (int k = 0; k < n; ++k) {
    const Matrix6d crf = Crf(S[k]);
    const Matrix6d dIc_k = crf * Ic[k] - Ic[k] * Crm(S[k]);
    for (int l = 0; l < n; ++l) {
      for (int j : model.support(l)) {
        double value = 0.0;
        if (model.Supports(j, k) && k != l && model.Supports(k, l)) {
          value = S[j].dot(crf * Ic[l] * S[l]);
        } else if (model.Supports(l, k)) {
          value = S[j].dot(dIc_k * S[l]);
        }
        dM[k](j, l) = dM[k](l, j) = value;
      }
    }
  }
  return dM;
}

Eigen::MatrixXd CoriolisMatrix(const RobotModel& model,
                               const DynamicParameters& params,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& qd) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(
      qd.size() == n, "qd: expected ", n, " values, got ", qd.size());
  const std::vector<Eigen::MatrixXd> dM =
      MassMatrixDerivatives(model, params, q);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        C(i, j) += 0.5 * (dM[k](i, j) + dM[j](i, k) - dM[i](j, k)) * qd(k);
      }
    }
  }
  return C;
}

Eigen::VectorXd GravityTorque(const RobotModel& model,
                              const DynamicParameters& params,
                              const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
  return RigidBodyInverseDynamics(
      model, params, q, zero, zero, model.gravity());
}

Eigen::VectorXd ForwardDynamics(const RobotModel& model,
                                const DynamicParameters& params,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& tau) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(
      tau.size() == n, "tau: expected ", n, " values, got ", tau.size());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd bias = InverseDynamics(model, params, q, qd, zero);
  const Eigen::LLT<Eigen::MatrixXd> llt(MassMatrix(model, params, q));
  IDENT_THROW_UNLESS(llt.info() == Eigen::Success,
                     "forward dynamics: expected a positive definite M(q), "
                     "got an indefinite one (physically invalid parameters)");
  return llt.solve(tau - bias);
}

bool ForwardDynamics(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     ForwardDynamicsWorkspace* ws,
                     Eigen::Ref<Eigen::VectorXd> qdd) {
  InverseDynamics(model, params, q, qd, ws->zero, &ws->inverse, ws->bias);
  MassMatrix(model, params, q, ws, ws->M);
  ws->llt.compute(ws->M);
  if (ws->llt.info() != Eigen::Success) return false;
  qdd = tau - ws->bias;
  ws->llt.solveInPlace(qdd);
  return true;
}

double KineticEnergy(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) {
  return 0.5 * qd.dot(MassMatrix(model, params, q) * qd);
}

double PotentialEnergy(const RobotModel& model,
                       const DynamicParameters& params,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  double U = 0.0;
  for (int i = 0; i < model.num_joints(); ++i) {
    const auto p = params.links.col(i);
    const Eigen::Isometry3d& T = fk.link_poses[i];
    // m * p_c in the base frame = m * p_i + R_i * h.
    const Eigen::Vector3d first_moment =
        p(0) * T.translation() + T.linear() * p.segment<3>(1);
    U -= model.gravity().dot(first_moment);
  }
  return U;
}

}  // namespace ident
