#include "ident/logs/controller_clock.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "ident/logs/log_resampling.h"
#include "ident/support/error.h"

namespace ident {

void CheckClockImperfections(const ClockImperfections& clock) {
  IDENT_THROW_UNLESS(std::isfinite(clock.jitter) && clock.jitter >= 0,
                     "--time-jitter: expected a finite number >= 0 [s], got ",
                     clock.jitter);
  IDENT_THROW_UNLESS(clock.gap_fraction >= 0 && clock.gap_fraction < 1,
                     "--time-gaps: expected a fraction in [0, 1), got ",
                     clock.gap_fraction);
  IDENT_THROW_UNLESS(clock.gap_min >= 1 && clock.gap_max >= clock.gap_min,
                     "--time-gaps: expected 1 <= min <= max missed samples, "
                     "got ",
                     clock.gap_min,
                     " and ",
                     clock.gap_max);
}

JointLog SampleOnClock(const JointLog& trajectory,
                       const ClockImperfections& clock,
                       std::uint32_t seed) {
  const Eigen::Index N = trajectory.num_samples();
  const int n = static_cast<int>(trajectory.q.cols());
  CheckClockImperfections(clock);
  IDENT_THROW_UNLESS(N >= 2 && trajectory.has_velocity &&
                         trajectory.has_acceleration,
                     "trajectory: expected at least 2 rows with qd and qdd");
  const double dt = UniformStep(trajectory.t, "trajectory: row");
  // Which slots are sampled, and how late.
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  std::uniform_int_distribution<int> run(clock.gap_min, clock.gap_max);
  std::vector<std::pair<Eigen::Index, double>> samples;  // (row, delay)
  for (Eigen::Index k = 0; k < N; ++k) {
    const double late =
        k == 0 || k + 1 == N
            ? 0.0
            : std::min(std::abs(clock.jitter * normal(rng)), 0.45 * dt);
    samples.emplace_back(k, late);
    if (clock.gap_fraction > 0 && uniform(rng) < clock.gap_fraction) {
      k += run(rng);
    }
  }
  JointLog out;
  out.has_velocity = out.has_acceleration = true;
  const Eigen::Index M = static_cast<Eigen::Index>(samples.size());
  out.t.resize(M);
  out.q.resize(M, n);
  out.qd.resize(M, n);
  out.qdd.resize(M, n);
  for (Eigen::Index m = 0; m < M; ++m) {
    const auto [k, late] = samples[m];
    const Eigen::Index k1 = std::min(k + 1, N - 1);
    const double h = dt, s = late / dt;
    // p(s) = sum c_i s^i on [t_k, t_k + h], matching q, qd, qdd at both.
    for (int i = 0; i < n; ++i) {
      const double q0 = trajectory.q(k, i), v0 = trajectory.qd(k, i),
                   a0 = trajectory.qdd(k, i);
      const double q1 = trajectory.q(k1, i), v1 = trajectory.qd(k1, i),
                   a1 = trajectory.qdd(k1, i);
      const double c0 = q0, c1 = h * v0, c2 = 0.5 * h * h * a0;
      const double P = q1 - (c0 + c1 + c2), V = h * v1 - (c1 + 2 * c2),
                   A = h * h * a1 - 2 * c2;
      const double c3 = 10 * P - 4 * V + 0.5 * A, c4 = -15 * P + 7 * V - A,
                   c5 = 6 * P - 3 * V + 0.5 * A;
      out.q(m, i) =
          c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
      out.qd(m, i) =
          (c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))) / h;
      out.qdd(m, i) =
          (2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))) / (h * h);
    }
    out.t(m) = trajectory.t(k) + late;
  }
  return out;
}

}  // namespace ident
