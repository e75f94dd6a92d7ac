#include "ident/regressor.h"

#include "ident/error.h"

namespace ident {
namespace {

double Sign(double x) { return (x > 0.0) - (x < 0.0); }

// Coefficients of u^T I w in (Ixx, Ixy, Iyy, Ixz, Iyz, Izz) for symmetric I.
inline void AddSymmetricProductCoefficients(const Eigen::Vector3d& u,
                                            const Eigen::Vector3d& w,
                                            double* c) {
  c[0] += u.x() * w.x();
  c[1] += u.x() * w.y() + u.y() * w.x();
  c[2] += u.y() * w.y();
  c[3] += u.x() * w.z() + u.z() * w.x();
  c[4] += u.y() * w.z() + u.z() * w.y();
  c[5] += u.z() * w.z();
}

}  // namespace

void ComputeRegressor(const RobotModel& model,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      RegressorWorkspace* ws,
                      Eigen::Ref<Eigen::MatrixXd> Y) {
  const int n = model.num_joints();
  ComputeChainMotion(model, q, qd, qdd, model.gravity(), &ws->links);
  for (int i = 0; i < n; ++i) {
    const LinkMotion& L = ws->links[i];
    // Carry the axes of joints j < i from frame i-1 into frame i.
    for (int j = 0; j < i; ++j) {
      const Eigen::Vector3d w = ws->axis_w[j];
      ws->axis_w[j].noalias() = L.E.transpose() * w;
      ws->axis_v[j].noalias() = L.E.transpose() * (ws->axis_v[j] + w.cross(L.r));
    }
    ws->axis_w[i] = model.motion_subspace(i).head<3>();
    ws->axis_v[i] = model.motion_subspace(i).tail<3>();

    // Newton-Euler of link i, linear in its parameters:
    //   f = m ac + dw x h + w x (w x h),  n = I dw + w x I w + h x ac,
    // projected on s = (sw, sv): s.n + sv.f, rearranged so that each
    // parameter's coefficient is explicit.
    const Eigen::Vector3d ac = L.dv + L.w.cross(L.v);
    for (int j = 0; j <= i; ++j) {
      const Eigen::Vector3d& sw = ws->axis_w[j];
      const Eigen::Vector3d& sv = ws->axis_v[j];
      double c[10];
      c[0] = sv.dot(ac);
      const Eigen::Vector3d ch =
          ac.cross(sw) + sv.cross(L.dw) + sv.cross(L.w).cross(L.w);
      c[1] = ch.x();
      c[2] = ch.y();
      c[3] = ch.z();
      c[4] = c[5] = c[6] = c[7] = c[8] = c[9] = 0.0;
      AddSymmetricProductCoefficients(sw, L.dw, c + 4);
      AddSymmetricProductCoefficients(sw.cross(L.w), L.w, c + 4);
      for (int k = 0; k < 10; ++k) Y(j, 10 * i + k) = c[k];
    }
    for (int j = i + 1; j < n; ++j) {
      for (int k = 0; k < 10; ++k) Y(j, 10 * i + k) = 0.0;
    }
  }

  const DriveModel& drive = model.drive();
  const int per_joint = drive.num_per_joint();
  if (per_joint == 0) return;
  const Eigen::MatrixXd& U = model.drive_directions();
  int col = 10 * n;
  for (int k = 0; k < n; ++k) {
    const auto u = U.row(k);
    const double motor_qd = u.dot(qd);
    if (drive.rotor_inertia) Y.col(col++) = u.dot(qdd) * u.transpose();
    if (drive.viscous) Y.col(col++) = motor_qd * u.transpose();
    if (drive.coulomb) Y.col(col++) = Sign(motor_qd) * u.transpose();
    if (drive.offset) Y.col(col++) = u.transpose();
  }
}

Eigen::MatrixXd Regressor(const RobotModel& model,
                          const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd,
                          const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  CheckState(model, q, qd, qdd);
  RegressorWorkspace ws(model);
  Eigen::MatrixXd Y(model.num_joints(), model.num_parameters());
  ComputeRegressor(model, q, qd, qdd, &ws, Y);
  return Y;
}

Eigen::MatrixXd ObservationMatrix(
    const RobotModel& model,
    const Eigen::Ref<const Eigen::MatrixXd>& Q,
    const Eigen::Ref<const Eigen::MatrixXd>& Qd,
    const Eigen::Ref<const Eigen::MatrixXd>& Qdd) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(Q.cols() == n && Qd.cols() == n && Qdd.cols() == n,
                     "states: expected ", n, " columns, got ", Q.cols(), ", ",
                     Qd.cols(), ", ", Qdd.cols());
  IDENT_THROW_UNLESS(Q.rows() == Qd.rows() && Q.rows() == Qdd.rows(),
                     "states: expected as many velocities and accelerations "
                     "as positions, got ",
                     Q.rows(), ", ", Qd.rows(), ", ", Qdd.rows());
  IDENT_THROW_UNLESS(Q.allFinite() && Qd.allFinite() && Qdd.allFinite(),
                     "states: expected finite values");
  RegressorWorkspace ws(model);
  Eigen::MatrixXd W(Q.rows() * n, model.num_parameters());
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (Eigen::Index s = 0; s < Q.rows(); ++s) {
    q = Q.row(s).transpose();
    qd = Qd.row(s).transpose();
    qdd = Qdd.row(s).transpose();
    ComputeRegressor(model, q, qd, qdd, &ws, W.middleRows(s * n, n));
  }
  return W;
}

}  // namespace ident
