#include "ident/dynamics/dynamic_bounds.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/support/error.h"

namespace ident {

DynamicBounds EstimateDynamicBounds(const RobotModel& model,
                                    const DynamicParameters& params,
                                    int num_samples,
                                    std::uint32_t seed) {
  IDENT_THROW_UNLESS(num_samples > 0,
                     "bounds: expected a positive number of ",
                     "samples, got ",
                     num_samples);
  const int n = model.num_joints();
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  DynamicBounds b;
  b.mu1 = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd q(n), qd(n);
  for (int s = 0; s < num_samples; ++s) {
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.joint(i).limits;
      q(i) = std::uniform_real_distribution<double>(l.q_min, l.q_max)(rng);
      qd(i) = normal(rng);
    }
    qd.normalize();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(
        MassMatrix(model, params, q), Eigen::EigenvaluesOnly);
    b.mu1 = std::min(b.mu1, eig.eigenvalues().minCoeff());
    b.mu2 = std::max(b.mu2, eig.eigenvalues().maxCoeff());
    b.g_b = std::max(b.g_b, GravityTorque(model, params, q).norm());
    // C(q, qd) qd is quadratic in qd: with |qd| = 1 the ratio is the norm.
    const Eigen::VectorXd v = RigidBodyInverseDynamics(
        model, params, q, qd, zero, Eigen::Vector3d::Zero());
    b.v_b = std::max(b.v_b, v.norm());
  }
  b.num_samples = num_samples;
  return b;
}

}  // namespace ident
