// Frozen copy of ident/dynamics/chain_motion.cc, ident/dynamics/regressor.cc and the
// rigid-body part of ident/dynamics/dynamics.cc at commit 7bff3ff (see the header).
#include "benchmarks/reference_dynamics.h"

namespace ident::reference {
namespace {

double Sign(double x) { return (x > 0.0) - (x < 0.0); }

// RobotModel::JointTransform as it was, with glibc's sin and cos.
void JointTransform(const RobotModel& model,
                    int i,
                    double q,
                    Eigen::Matrix3d* E,
                    Eigen::Vector3d* r) {
  const JointTransformCoefficients& k = model.transform_coefficients(i);
  const double qo = q + model.joint(i).offset;
  if (model.joint(i).type == JointType::kRevolute) {
    const double c = std::cos(qo), s = std::sin(qo);
    *E = k.E0 + c * k.Ec + s * k.Es;
    *r = k.r0 + c * k.rc + s * k.rs;
  } else {
    *E = k.E0;
    *r = k.r0 + qo * k.rc;
  }
}

void ComputeChainMotion(const RobotModel& model,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        const Eigen::Ref<const Eigen::VectorXd>& qdd,
                        const Eigen::Vector3d& gravity,
                        std::vector<LinkMotion>* links) {
  const int n = model.num_joints();
  Eigen::Vector3d w_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d dv_p = -gravity;
  for (int i = 0; i < n; ++i) {
    LinkMotion& L = (*links)[i];
    JointTransform(model, i, q(i), &L.E, &L.r);
    const Vector6d& S = model.motion_subspace(i);
    const auto sw = S.head<3>();
    const auto sv = S.tail<3>();
    L.w.noalias() = L.E.transpose() * w_p;
    L.v.noalias() = L.E.transpose() * (v_p + w_p.cross(L.r));
    L.dw.noalias() = L.E.transpose() * dw_p;
    L.dv.noalias() = L.E.transpose() * (dv_p + dw_p.cross(L.r));
    const Eigen::Vector3d w_cross_sw = L.w.cross(sw);
    const Eigen::Vector3d v_cross = L.w.cross(sv) + L.v.cross(sw);
    L.w += sw * qd(i);
    L.v += sv * qd(i);
    L.dw += sw * qdd(i) + w_cross_sw * qd(i);
    L.dv += sv * qdd(i) + v_cross * qd(i);
    w_p = L.w;
    v_p = L.v;
    dw_p = L.dw;
    dv_p = L.dv;
  }
}

}  // namespace

#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-loop-distribute-patterns")))
#endif
void ComputeRegressor(const RobotModel& model,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      Workspace* ws,
                      Eigen::Ref<Eigen::MatrixXd> Y) {
  const int n = model.num_joints();
  ComputeChainMotion(model, q, qd, qdd, model.gravity(), &ws->links);
  double* s[6];
  for (int b = 0; b < 6; ++b) s[b] = ws->axes.col(b).data();
  const Eigen::Index stride = Y.outerStride();
  for (int i = 0; i < n; ++i) {
    const LinkMotion& L = ws->links[i];
    const Eigen::Matrix3d& E = L.E;
    const Eigen::Vector3d& r = L.r;
    for (int j = 0; j < i; ++j) {
      const double t0 = s[3][j] + s[1][j] * r.z() - s[2][j] * r.y();
      const double t1 = s[4][j] + s[2][j] * r.x() - s[0][j] * r.z();
      const double t2 = s[5][j] + s[0][j] * r.y() - s[1][j] * r.x();
      s[3][j] = E(0, 0) * t0 + E(1, 0) * t1 + E(2, 0) * t2;
      s[4][j] = E(0, 1) * t0 + E(1, 1) * t1 + E(2, 1) * t2;
      s[5][j] = E(0, 2) * t0 + E(1, 2) * t1 + E(2, 2) * t2;
      const double w0 = s[0][j], w1 = s[1][j], w2 = s[2][j];
      s[0][j] = E(0, 0) * w0 + E(1, 0) * w1 + E(2, 0) * w2;
      s[1][j] = E(0, 1) * w0 + E(1, 1) * w1 + E(2, 1) * w2;
      s[2][j] = E(0, 2) * w0 + E(1, 2) * w1 + E(2, 2) * w2;
    }
    for (int b = 0; b < 6; ++b) s[b][i] = model.motion_subspace(i)(b);
    const Eigen::Vector3d& w = L.w;
    const Eigen::Vector3d& dw = L.dw;
    const Eigen::Vector3d ac = L.dv + w.cross(L.v);
    const double ww = w.squaredNorm();
    // clang-format off
    const double KA[6][4] = {
        {0,      0,                       ac.z(),                  -ac.y()},
        {0,      -ac.z(),                 0,                       ac.x()},
        {0,      ac.y(),                  -ac.x(),                 0},
        {ac.x(), w.x() * w.x() - ww,      -dw.z() + w.x() * w.y(), dw.y() + w.x() * w.z()},
        {ac.y(), dw.z() + w.y() * w.x(),  w.y() * w.y() - ww,      -dw.x() + w.y() * w.z()},
        {ac.z(), -dw.y() + w.z() * w.x(), dw.x() + w.z() * w.y(),  w.z() * w.z() - ww}};
    // clang-format on
    const double Lw[3][6] = {{w.x(), w.y(), 0, w.z(), 0, 0},
                             {0, w.x(), w.y(), 0, w.z(), 0},
                             {0, 0, 0, w.x(), w.y(), w.z()}};
    const double Sw[3][3] = {
        {0, -w.z(), w.y()}, {w.z(), 0, -w.x()}, {-w.y(), w.x(), 0}};
    double KB[3][6] = {{dw.x(), dw.y(), 0, dw.z(), 0, 0},
                       {0, dw.x(), dw.y(), 0, dw.z(), 0},
                       {0, 0, 0, dw.x(), dw.y(), dw.z()}};
    for (int b = 0; b < 3; ++b) {
      for (int k = 0; k < 6; ++k) {
        KB[b][k] +=
            Sw[b][0] * Lw[0][k] + Sw[b][1] * Lw[1][k] + Sw[b][2] * Lw[2][k];
      }
    }
    double* y = &Y(0, 10 * i);
    for (int j = 0; j <= i; ++j) {
      const double sj[6] = {
          s[0][j], s[1][j], s[2][j], s[3][j], s[4][j], s[5][j]};
      double c[10];
      for (int k = 0; k < 4; ++k) {
        c[k] = sj[0] * KA[0][k] + sj[1] * KA[1][k] + sj[2] * KA[2][k] +
               sj[3] * KA[3][k] + sj[4] * KA[4][k] + sj[5] * KA[5][k];
      }
      for (int k = 0; k < 6; ++k) {
        c[4 + k] = sj[0] * KB[0][k] + sj[1] * KB[1][k] + sj[2] * KB[2][k];
      }
      for (int k = 0; k < 10; ++k) y[j + k * stride] = c[k];
    }
    for (int j = i + 1; j < n; ++j) {
      for (int k = 0; k < 10; ++k) y[j + k * stride] = 0.0;
    }
  }

  const DriveModel& drive = model.drive();
  if (drive.num_per_joint() == 0) return;
  int col = 10 * n;
  for (int k = 0; k < n; ++k) {
    const std::vector<std::pair<int, double>>& u =
        model.drive_direction_entries(k);
    double motor_qd = 0.0, motor_qdd = 0.0;
    for (const auto& [joint, weight] : u) {
      motor_qd += weight * qd(joint);
      motor_qdd += weight * qdd(joint);
    }
    const double scale[4] = {motor_qdd, motor_qd, Sign(motor_qd), 1.0};
    const bool used[4] = {
        drive.rotor_inertia, drive.viscous, drive.coulomb, drive.offset};
    for (int kind = 0; kind < 4; ++kind) {
      if (!used[kind]) continue;
      double* y = &Y(0, col++);
      for (int j = 0; j < n; ++j) y[j] = 0.0;
      for (const auto& [joint, weight] : u) y[joint] = scale[kind] * weight;
    }
  }
}

void InverseDynamics(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     Workspace* ws,
                     Eigen::Ref<Eigen::VectorXd> tau) {
  const int n = model.num_joints();
  ComputeChainMotion(model, q, qd, qdd, model.gravity(), &ws->links);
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
    const Eigen::Vector3d ac = L.dv + L.w.cross(L.v);
    ws->f[i] = m * ac + L.dw.cross(h) + L.w.cross(L.w.cross(h));
    ws->n[i] = I * L.dw + L.w.cross(I * L.w) + h.cross(ac);
  }
  for (int i = n - 1; i >= 0; --i) {
    const Vector6d& S = model.motion_subspace(i);
    tau(i) = S.head<3>().dot(ws->n[i]) + S.tail<3>().dot(ws->f[i]);
    if (i > 0) {
      const LinkMotion& L = ws->links[i];
      const Eigen::Vector3d f_parent = L.E * ws->f[i];
      ws->f[i - 1] += f_parent;
      ws->n[i - 1] += L.E * ws->n[i] + L.r.cross(f_parent);
    }
  }
  const Eigen::MatrixXd& U = model.drive_directions();
  for (int k = 0; k < n; ++k) {
    const auto u = U.row(k);
    const double motor_qd = u.dot(qd);
    const double t = params.drive(1, k) * motor_qd +
                     params.drive(2, k) * Sign(motor_qd) + params.drive(3, k) +
                     params.drive(0, k) * u.dot(qdd);
    tau += t * u.transpose();
  }
}

}  // namespace ident::reference
