#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The finite Fourier series of Swevers et al. (1997), per joint i:
/// \f$ q_i(t) = q_{i0} + \sum_{l=1}^{L} \frac{a_{il}}{\omega_f l}
/// \sin(\omega_f l t) - \frac{b_{il}}{\omega_f l}\cos(\omega_f l t) \f$,
/// periodic with period 2 pi / omega_f, so that repeated periods can be
/// averaged.
struct FourierTrajectory {
  double omega_f = 2 * M_PI * 0.1;  // base frequency [rad/s]
  Eigen::VectorXd q0;               // n
  Eigen::MatrixXd a, b;             // n x L

  int num_joints() const { return static_cast<int>(q0.size()); }
  int num_harmonics() const { return static_cast<int>(a.cols()); }
  double period() const { return 2 * M_PI / omega_f; }

  /// q, qd, qdd at time t (analytic derivatives).
  void Evaluate(double t,
                Eigen::Ref<Eigen::VectorXd> q,
                Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;

  /// Samples one period at `rate_hz` (t = 0 .. period inclusive).
  JointLog Sample(double rate_hz) const;
};

/// Removes from a, b the part that moves at t = 0 (and so at every period
/// boundary): qd(0) = sum_l a_l = 0 and qdd(0) = omega_f sum_l l b_l = 0,
/// by the smallest change of the coefficients (a projection).
void MakeRestAtEnds(FourierTrajectory* trajectory);

/// Margins of a trajectory to the model's joint limits on a grid of
/// `samples` points per period: the smallest of (limit - |value|) for q
/// (to the nearer bound), qd and qdd; negative means violated.
struct LimitMargins {
  double q = 0, qd = 0, qdd = 0;
  int q_joint = -1, qd_joint = -1, qdd_joint = -1;  // where each is smallest
  bool Holds() const { return q >= 0 && qd >= 0 && qdd >= 0; }
};
LimitMargins CheckLimits(const RobotModel& model,
                         const FourierTrajectory& trajectory,
                         int samples);

/// A random (seeded) trajectory at rest at the ends, centred in the joint
/// ranges (or starting at `start` when it is given) and scaled down until
/// q, qd and qdd limits hold with 5 % margin on a grid of 40 points per
/// period of the highest harmonic.
/// @throws InputError if the limits are impossible (a zero velocity limit,
/// an empty range, a start outside the position limits).
FourierTrajectory RandomFeasibleTrajectory(
    const RobotModel& model,
    int harmonics,
    double omega_f,
    std::uint32_t seed,
    const Eigen::VectorXd& start = Eigen::VectorXd());

}  // namespace ident
