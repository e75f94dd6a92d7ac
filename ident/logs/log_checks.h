#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ident/logs/log_reader.h"
#include "ident/logs/streaming_clock.h"
#include "ident/model/robot_model.h"

namespace ident {

/// What a log must show before it is fitted, checked as it passes block by
/// block (streamed or whole), so that a log in other units is refused
/// rather than fitted:
/// - positions within each joint's limits, by at most half their range
///   (joints whose model gives no position limits are not checked);
/// - logged velocities equal to the positions' rate of change, not that
///   rate times 180/pi, pi/180, 1000 or 1/1000 (other units);
/// - time in seconds: a mean step between 1 us and 10 s;
/// and what it shows of itself: the noise of its own torques, and a
/// fingerprint of its samples (the same log given twice).
class LogChecks {
 public:
  /// `name` is the log as messages name it (its path).
  LogChecks(const RobotModel& model, std::string name);

  /// The next samples, in order.
  /// @throws InputError for a position beyond its joint's limits by more
  /// than half their range, naming the joint, the time and the likely cause.
  void Add(const JointLog& block);

  /// After the last block; `velocities_used` false (rates derived from the
  /// positions) skips the velocity check.
  /// @throws InputError for velocities in other units than the positions,
  /// or a mean time step above 10 s.
  void Finish(bool velocities_used = true) const;

  /// Of the positions and torques of every sample (not of the clock).
  std::uint64_t fingerprint() const { return hash_; }
  Eigen::Index samples() const { return samples_; }
  const std::string& name() const { return name_; }
  /// The clock of the samples so far.
  const StreamingClock& clock() const { return clock_; }

  /// Per joint, the white noise the torques show against their neighbours:
  /// their fourth difference has 70 sigma^2 of variance where the signal
  /// itself is smooth at the sample rate (cubic over five samples); from
  /// their median magnitude, so that steps (Coulomb friction at a reversal)
  /// do not count [N m]. Zero without torques or with fewer than 5 samples.
  Eigen::VectorXd TorqueNoise() const;

 private:
  void CheckPositions(const JointLog& block) const;

  const RobotModel& model_;
  std::string name_;
  Eigen::Index samples_ = 0;
  std::uint64_t hash_ = 1469598103934665603ull;  // FNV-1a offset basis
  // The last samples before this block: t, q and qd of one, tau of four.
  Eigen::Index carried_ = 0;
  double first_t_ = 0.0, last_t_ = 0.0;
  Eigen::VectorXd last_q_, last_qd_, tau_[4];
  // Per joint: velocity against position rate, sums of v^2, s^2 and v s.
  Eigen::VectorXd vv_, ss_, vs_;
  // Per joint (column), counts of |fourth difference| by magnitude.
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic> histogram_;
  Eigen::Index torque_terms_ = 0;
  bool has_velocity_ = true;
  StreamingClock clock_;
};

/// LogChecks over whole logs, then the same samples given twice refused.
/// @throws InputError as LogChecks, or naming both logs of a pair whose
/// samples are equal.
void CheckLogs(const RobotModel& model,
               const std::vector<const JointLog*>& logs,
               const std::vector<std::string>& names,
               bool velocities_used = true);

/// Refuses two checked logs with the same samples.
void RefuseRepeatedLogs(const std::vector<const LogChecks*>& checks);

}  // namespace ident
