#include "ident/dynamics/regressor.h"

#include <cstring>

#include "ident/support/error.h"

namespace ident {
namespace {

double Sign(double x) { return (x > 0.0) - (x < 0.0); }

// Without this GCC turns the short copies and stores below into memset and
// memcpy calls, which cost more than the stores themselves at these sizes
// (measured: 0.77 -> 0.83 of the reference's time on the Panda).
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-loop-distribute-patterns")))
#endif
void WriteRegressor(const RobotModel& model,
                    const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                    const Eigen::Ref<const Eigen::VectorXd>& qdd,
                    RegressorWorkspace* ws,
                    bool zeros_in_place,
                    Eigen::Ref<Eigen::MatrixXd> Y) {
  const int n = model.num_joints();
  // Most of Y is structurally zero (joint j after link i, motor k away from
  // joint j): clear it all in one pass of wide stores, then write the rest
  // (unless the zeros are already there).
  if (!zeros_in_place && Y.outerStride() == n) {
    std::memset(Y.data(), 0, sizeof(double) * Y.size());
  } else if (!zeros_in_place) {
    Y.setZero();
  }
  ComputeChainMotion(model, q, qd, qdd, model.gravity(), &ws->links);
  const Eigen::Index stride = Y.outerStride();
  for (int i = 0; i < n; ++i) {
    const LinkMotion& L = ws->links[i];
    // Newton-Euler of link i is linear in its parameters [m, h, I]:
    //   n = I dw + w x (I w) + h x ac,   f = m ac + (S(dw) + S(w)^2) h,
    // with ac = dv + w x v the classical acceleration of the origin; joint j
    // feels sw.n + sv.f. So Y(j, link i) = [sw; sv]^T K with K (6 x 10) the
    // same for every joint j <= i.
    const Eigen::Vector3d& w = L.w;
    const Eigen::Vector3d& dw = L.dw;
    const Eigen::Vector3d ac = L.dv + w.cross(L.v);
    // The coefficient of s_b in each column, K = [0 n_h n_I; ac f_h 0],
    // split by the columns each part feeds: KA for (m, hx, hy, hz) from all
    // six components, KB for the six inertias from sw only.
    // f_h = S(dw) + S(w)^2 = S(dw) + w w^T - |w|^2 1, n_h = -S(ac).
    // Both parts need only the six products w_a w_b.
    const double xx = w.x() * w.x(), yy = w.y() * w.y(), zz = w.z() * w.z();
    const double xy = w.x() * w.y(), xz = w.x() * w.z(), yz = w.y() * w.z();
    const double ww = w.squaredNorm();
    // clang-format off
    const double KA[6][4] = {
        {0,      0,            ac.z(),       -ac.y()},
        {0,      -ac.z(),      0,            ac.x()},
        {0,      ac.y(),       -ac.x(),      0},
        {ac.x(), xx - ww,      -dw.z() + xy, dw.y() + xz},
        {ac.y(), dw.z() + xy,  yy - ww,      -dw.x() + yz},
        {ac.z(), -dw.y() + xz, dw.x() + yz,  zz - ww}};
    // clang-format on
    // n_I = L(dw) + S(w) L(w), with I v = L(v) [Ixx Ixy Iyy Ixz Iyz Izz]
    // and L(v) = [vx vy 0 vz 0 0; 0 vx vy 0 vz 0; 0 0 0 vx vy vz], written
    // out.
    // clang-format off
    const double KB[3][6] = {
        {dw.x(), dw.y() - xz,  -yz,    dw.z() + xy, yy - zz,     yz},
        {xz,     dw.x() + yz,  dw.y(), zz - xx,     dw.z() - xy, -xz},
        {-xy,    xx - yy,      xy,     dw.x() - yz, dw.y() + xz, dw.z()}};
    // clang-format on

    // Row j of the block for each joint j carrying link i: [s_j]^T K,
    // with s_j the axis of joint j in frame i; the other rows stay zero.
    // The axes of the joints carrying the parent are carried from the
    // parent's frame into frame i on the way: sw' = E^T sw,
    // sv' = E^T (sv + sw x r). Component b of the e-th axis is s[b][e],
    // sp[b][e] in the parent's frame.
    const std::vector<int>& rows = model.support(i);
    const int count = static_cast<int>(rows.size());
    double* s[6];
    const double* sp[6];
    const int p = model.parent(i);
    for (int b = 0; b < 6; ++b) {
      s[b] = ws->axes.data() + ws->axes_start[i] + b * count;
      sp[b] = p < 0 ? nullptr
                    : ws->axes.data() + ws->axes_start[p] + b * (count - 1);
    }
    const Eigen::Matrix3d& E = L.E;
    const Eigen::Vector3d& r = L.r;
    const Vector6d& S = model.motion_subspace(i);
    double* y = &Y(0, 10 * i);
    for (int e = 0; e < count; ++e) {
      const int j = rows[e];
      double sj[6];
      if (e + 1 < count) {
        const double t0 = sp[3][e] + sp[1][e] * r.z() - sp[2][e] * r.y();
        const double t1 = sp[4][e] + sp[2][e] * r.x() - sp[0][e] * r.z();
        const double t2 = sp[5][e] + sp[0][e] * r.y() - sp[1][e] * r.x();
        const double w0 = sp[0][e], w1 = sp[1][e], w2 = sp[2][e];
        sj[0] = E(0, 0) * w0 + E(1, 0) * w1 + E(2, 0) * w2;
        sj[1] = E(0, 1) * w0 + E(1, 1) * w1 + E(2, 1) * w2;
        sj[2] = E(0, 2) * w0 + E(1, 2) * w1 + E(2, 2) * w2;
        sj[3] = E(0, 0) * t0 + E(1, 0) * t1 + E(2, 0) * t2;
        sj[4] = E(0, 1) * t0 + E(1, 1) * t1 + E(2, 1) * t2;
        sj[5] = E(0, 2) * t0 + E(1, 2) * t1 + E(2, 2) * t2;
      } else {
        for (int b = 0; b < 6; ++b) sj[b] = S(b);
      }
      for (int b = 0; b < 6; ++b) s[b][e] = sj[b];
      double c[10];
      // The products with KA's structural zeros left out.
      c[0] = sj[3] * KA[3][0] + sj[4] * KA[4][0] + sj[5] * KA[5][0];
      c[1] = sj[1] * KA[1][1] + sj[2] * KA[2][1] + sj[3] * KA[3][1] +
             sj[4] * KA[4][1] + sj[5] * KA[5][1];
      c[2] = sj[0] * KA[0][2] + sj[2] * KA[2][2] + sj[3] * KA[3][2] +
             sj[4] * KA[4][2] + sj[5] * KA[5][2];
      c[3] = sj[0] * KA[0][3] + sj[1] * KA[1][3] + sj[3] * KA[3][3] +
             sj[4] * KA[4][3] + sj[5] * KA[5][3];
      for (int k = 0; k < 6; ++k) {
        c[4 + k] = sj[0] * KB[0][k] + sj[1] * KB[1][k] + sj[2] * KB[2][k];
      }
      for (int k = 0; k < 10; ++k) y[j + k * stride] = c[k];
    }
  }

  const DriveModel& drive = model.drive();
  if (drive.num_per_joint() == 0) return;
  // Motor k acts along u_k (e_k without coupling): its columns are u_k
  // scaled by u_k.qdd, u_k.qd, sign(u_k.qd) or 1.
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
      for (const auto& [joint, weight] : u) y[joint] = scale[kind] * weight;
    }
  }
}

}  // namespace

RegressorWorkspace::RegressorWorkspace(const RobotModel& model)
    : links(model.num_joints()), axes_start(model.num_joints()) {
  int size = 0;
  for (int i = 0; i < model.num_joints(); ++i) {
    axes_start[i] = size;
    size += 6 * static_cast<int>(model.support(i).size());
  }
  axes.resize(size);
}

void ComputeRegressor(const RobotModel& model,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      RegressorWorkspace* ws,
                      Eigen::Ref<Eigen::MatrixXd> Y) {
  WriteRegressor(model, q, qd, qdd, ws, false, Y);
}

namespace internal {

void ComputeRegressorOverZeros(const RobotModel& model,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& qd,
                               const Eigen::Ref<const Eigen::VectorXd>& qdd,
                               RegressorWorkspace* ws,
                               Eigen::Ref<Eigen::MatrixXd> Y) {
  WriteRegressor(model, q, qd, qdd, ws, true, Y);
}

}  // namespace internal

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

void ComputeObservationMatrix(const RobotModel& model,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q,
                              const Eigen::Ref<const Eigen::MatrixXd>& Qd,
                              const Eigen::Ref<const Eigen::MatrixXd>& Qdd,
                              RegressorWorkspace* ws,
                              Eigen::Ref<Eigen::MatrixXd> W) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(Q.cols() == n && Qd.cols() == n && Qdd.cols() == n,
                     "states: expected ",
                     n,
                     " columns, got ",
                     Q.cols(),
                     ", ",
                     Qd.cols(),
                     ", ",
                     Qdd.cols());
  IDENT_THROW_UNLESS(Q.rows() == Qd.rows() && Q.rows() == Qdd.rows(),
                     "states: expected as many velocities and accelerations "
                     "as positions, got ",
                     Q.rows(),
                     ", ",
                     Qd.rows(),
                     ", ",
                     Qdd.rows());
  IDENT_THROW_UNLESS(Q.allFinite() && Qd.allFinite() && Qdd.allFinite(),
                     "states: expected finite values");
  IDENT_DEMAND(W.rows() == Q.rows() * n && W.cols() == model.num_parameters());
  // A tall W is written at memory bandwidth (7 x 98 doubles per Panda
  // state); batching through a cache-sized buffer was measured no faster.
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (Eigen::Index s = 0; s < Q.rows(); ++s) {
    q = Q.row(s).transpose();
    qd = Qd.row(s).transpose();
    qdd = Qdd.row(s).transpose();
    ComputeRegressor(model, q, qd, qdd, ws, W.middleRows(s * n, n));
  }
}

Eigen::MatrixXd ObservationMatrix(
    const RobotModel& model,
    const Eigen::Ref<const Eigen::MatrixXd>& Q,
    const Eigen::Ref<const Eigen::MatrixXd>& Qd,
    const Eigen::Ref<const Eigen::MatrixXd>& Qdd) {
  RegressorWorkspace ws(model);
  Eigen::MatrixXd W(Q.rows() * model.num_joints(), model.num_parameters());
  ComputeObservationMatrix(model, Q, Qd, Qdd, &ws, W);
  return W;
}

}  // namespace ident
