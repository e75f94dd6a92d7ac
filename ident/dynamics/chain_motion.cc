#include "ident/dynamics/chain_motion.h"

#include <algorithm>

#include "ident/support/error.h"

namespace ident {

void ComputeChainMotion(const RobotModel& model,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        const Eigen::Ref<const Eigen::VectorXd>& qdd,
                        const Eigen::Vector3d& gravity,
                        std::vector<LinkMotion>* links) {
  const int n = model.num_joints();
  IDENT_DEMAND(static_cast<int>(links->size()) == n);
  // The base: at rest, accelerating at -gravity.
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const Eigen::Vector3d base_dv = -gravity;
  // The joints' sines, a batch at a time so that SinCos vectorises without
  // scratch memory sized by the chain.
  constexpr int kBatch = 8;
  double angle[kBatch], sine[kBatch], cosine[kBatch];
  for (int i = 0; i < n; ++i) {
    if (i % kBatch == 0) {
      const int count = std::min(kBatch, n - i);
      for (int k = 0; k < count; ++k) {
        angle[k] = q(i + k) + model.joint(i + k).offset;
      }
      SinCos(angle, count, sine, cosine);
    }
    LinkMotion& L = (*links)[i];
    const int k = i % kBatch;
    model.JointTransform(i, angle[k], cosine[k], sine[k], &L.E, &L.r);
    const Vector6d& S = model.motion_subspace(i);
    const auto sw = S.head<3>();
    const auto sv = S.tail<3>();
    // The parent's motion: the previous link's in a chain.
    const int p = model.parent(i);
    const Eigen::Vector3d& w_p = p < 0 ? zero : (*links)[p].w;
    const Eigen::Vector3d& v_p = p < 0 ? zero : (*links)[p].v;
    const Eigen::Vector3d& dw_p = p < 0 ? zero : (*links)[p].dw;
    const Eigen::Vector3d& dv_p = p < 0 ? base_dv : (*links)[p].dv;
    // Motion transform parent -> child: w' = E^T w, v' = E^T (v + w x r).
    L.w.noalias() = L.E.transpose() * w_p;
    L.v.noalias() = L.E.transpose() * (v_p + w_p.cross(L.r));
    L.dw.noalias() = L.E.transpose() * dw_p;
    L.dv.noalias() = L.E.transpose() * (dv_p + dw_p.cross(L.r));
    // a_i = X a_p + S qdd + (v_i x S) qd, with v_i x S taken with the
    // parent's transported velocity (the S qd part crosses to zero).
    const Eigen::Vector3d w_cross_sw = L.w.cross(sw);
    const Eigen::Vector3d v_cross = L.w.cross(sv) + L.v.cross(sw);
    L.w += sw * qd(i);
    L.v += sv * qd(i);
    L.dw += sw * qdd(i) + w_cross_sw * qd(i);
    L.dv += sv * qdd(i) + v_cross * qd(i);
  }
}

void CheckState(const RobotModel& model,
                const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd,
                const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(
      q.size() == n, "q: expected ", n, " values, got ", q.size());
  IDENT_THROW_UNLESS(
      qd.size() == n, "qd: expected ", n, " values, got ", qd.size());
  IDENT_THROW_UNLESS(
      qdd.size() == n, "qdd: expected ", n, " values, got ", qdd.size());
  IDENT_THROW_UNLESS(q.allFinite() && qd.allFinite() && qdd.allFinite(),
                     "state: expected finite q, qd, qdd");
}

}  // namespace ident
