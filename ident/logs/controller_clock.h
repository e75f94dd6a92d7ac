#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "ident/logs/log_reader.h"

namespace ident {

/// How a real controller PC's clock departs from its nominal period.
struct ClockImperfections {
  /// Each sample is taken late by |N(0, jitter)| [s] (at most 0.45 of the
  /// period, so samples keep their order); its time stamp is the true time.
  double jitter = 0.0;
  /// After this fraction of samples, a run of missed cycles: between
  /// gap_min and gap_max samples are not taken.
  double gap_fraction = 0.0;
  int gap_min = 1, gap_max = 8;
  bool any() const { return jitter > 0 || gap_fraction > 0; }
};

/// @throws InputError for a jitter that is not a finite number >= 0, a gap
/// fraction outside [0, 1), or gap lengths not 1 <= min <= max (also where
/// they would have no effect, so that nonsense is never taken silently).
void CheckClockImperfections(const ClockImperfections& clock);

/// The trajectory (rows t, q, qd, qdd on a uniform grid) at the instants
/// such a clock samples it, by quintic Hermite interpolation between rows
/// (q, qd and qdd continuous, exact for quintic motions).
/// @throws InputError for bad imperfections or a non-uniform trajectory.
JointLog SampleOnClock(const JointLog& trajectory,
                       const ClockImperfections& clock,
                       std::uint32_t seed);

}  // namespace ident
