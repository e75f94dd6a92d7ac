#pragma once

#include <cstdint>

#include "ident/model/robot_model.h"

namespace ident {

/// The lecture's bounds on the dynamic model, estimated by sampling:
/// \f$ \mu_1 I \le M(q) \le \mu_2 I \f$, \f$ \|G(q)\| \le g_b \f$,
/// \f$ \|C(q,\dot q)\dot q\| \le v_b \|\dot q\|^2 \f$.
/// These are sample extremes over the joint limits, so the true bounds are
/// at least as wide (mu1 no larger, the others no smaller).
struct DynamicBounds {
  double mu1 = 0.0;
  double mu2 = 0.0;
  double g_b = 0.0;
  double v_b = 0.0;
  int num_samples = 0;
};

/// Samples q uniformly within the joint position limits and qd uniformly on
/// the unit sphere, from an explicit seed.
DynamicBounds EstimateDynamicBounds(const RobotModel& model,
                                    const DynamicParameters& params,
                                    int num_samples,
                                    std::uint32_t seed);

}  // namespace ident
