#include "ident/logs/log_checks.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <utility>

#include "ident/support/error.h"

namespace ident {
namespace {

// |fourth differences| of the torques are counted in bins of 1/32 of an
// octave from 2^-50 to 2^50 (about 1e-15 to 1e15), read off the double's
// exponent and top mantissa bits: no logarithm per sample, fixed memory,
// the median to well under 3 %.
constexpr int kLowestOctave = -50;
constexpr int kBinsPerOctave = 32;
constexpr Eigen::Index kBins = 100 * kBinsPerOctave;

Eigen::Index HistogramBin(double magnitude) {
  std::uint64_t bits;
  std::memcpy(&bits, &magnitude, sizeof bits);
  const std::int64_t octave =
      static_cast<std::int64_t>((bits >> 52) & 0x7FF) - 1023 - kLowestOctave;
  const std::int64_t bin =
      octave * kBinsPerOctave + static_cast<std::int64_t>((bits >> 47) & 31);
  return static_cast<Eigen::Index>(std::clamp<std::int64_t>(bin, 0, kBins - 1));
}

// The lower edge of a bin.
double BinValue(double bin) {
  const double octave = std::floor(bin / kBinsPerOctave);
  const double mantissa = 1.0 + (bin - octave * kBinsPerOctave) / kBinsPerOctave;
  return std::ldexp(mantissa, static_cast<int>(octave) + kLowestOctave);
}

// A mean time step outside these is a clock in other units than seconds
// (no robot's log samples slower than every 10 s or faster than 1 MHz).
constexpr double kLongestMeanStep = 10.0;
constexpr double kShortestMeanStep = 1e-6;

// Velocities this many times the positions' rate are in other units.
struct UnitFactor {
  double factor;
  const char* cause;
};
constexpr UnitFactor kUnitFactors[] = {
    {180.0 / M_PI, "velocities in degrees/s with positions in radians?"},
    {M_PI / 180.0, "positions in degrees with velocities in radians/s?"},
    {1000.0, "velocities in mm/s (or mrad/s) with positions in m (rad)?"},
    {1e-3, "positions in mm (or mrad) with velocities in m/s (rad/s)?"},
};

// One 64-bit word into an FNV-style hash (by word, not byte: it runs at
// the reader's rate).
void HashWord(double value, std::uint64_t* hash) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  *hash = (*hash ^ bits) * 1099511628211ull;
  *hash ^= *hash >> 29;
}

bool Within(double q, const JointLimits& l, double slack) {
  return q >= l.q_min - slack && q <= l.q_max + slack;
}

}  // namespace

LogChecks::LogChecks(const RobotModel& model, std::string name)
    : model_(model), name_(std::move(name)) {
  const int n = model.num_joints();
  vv_.setZero(n);
  ss_.setZero(n);
  vs_.setZero(n);
  histogram_.setZero(kBins, n);
  last_q_.setZero(n);
  last_qd_.setZero(n);
  for (Eigen::VectorXd& tau : tau_) tau.setZero(n);
}

// Above this a torque's square overflows a double.
constexpr double kLargestTorque = 1e150;

void LogChecks::CheckPositions(const JointLog& block) const {
  for (int j = 0; j < model_.num_joints(); ++j) {
    const Joint& joint = model_.joint(j);
    const JointLimits& l = joint.limits;
    const double range = l.q_max - l.q_min;
    if (!l.q_given || !(range > 0) || !std::isfinite(range)) continue;
    for (Eigen::Index k = 0; k < block.q.rows(); ++k) {
      const double q = block.q(k, j);
      if (Within(q, l, 0.5 * range)) continue;
      const bool prismatic = joint.type == JointType::kPrismatic;
      const char* cause =
          !prismatic && Within(q * M_PI / 180.0, l, 0.5 * range)
              ? "the log looks like degrees (--degrees)"
          : prismatic && Within(q * 1e-3, l, 0.5 * range)
              ? "the log looks like millimetres"
              : "a joint order, zero or offset other than the model's?";
      std::ostringstream message;
      message << std::setprecision(6) << name_ << ": joint '" << joint.name
              << "' at t = " << block.t(k) << " s: expected q within its "
              << "limits [" << l.q_min << ", " << l.q_max
              << "] by at most half their range, got " << q << "; " << cause;
      throw InputError(message.str());
    }
  }
}

void LogChecks::Add(const JointLog& block) {
  const Eigen::Index rows = block.num_samples();
  if (rows == 0) return;
  const int n = model_.num_joints();
  CheckPositions(block);
  clock_.Add(block.t);
  has_velocity_ = has_velocity_ && block.has_velocity;
  // Sample by sample, without allocating (a streamed log passes here at
  // the reader's rate); the fingerprint does not depend on the blocks.
  if (samples_ == 0) first_t_ = block.t(0);
  for (Eigen::Index k = 0; k < rows; ++k) {
    const double dt = block.t(k) - last_t_;
    for (int j = 0; j < n; ++j) {
      const double q = block.q(k, j);
      HashWord(q, &hash_);
      if (carried_ >= 1 && has_velocity_ && dt > 0) {
        const double s = (q - last_q_(j)) / dt;
        const double v = 0.5 * (block.qd(k, j) + last_qd_(j));
        vv_(j) += v * v;
        ss_(j) += s * s;
        vs_(j) += v * s;
      }
      last_q_(j) = q;
      if (has_velocity_) last_qd_(j) = block.qd(k, j);
      if (block.has_torque) {
        const double tau = block.tau(k, j);
        // A torque whose square overflows (a corrupt cell, a wrong scale)
        // would weigh its joint out of the fit: refused, not reported as
        // a lack of excitation.
        if (!(std::abs(tau) < kLargestTorque)) {
          std::ostringstream message;
          message << std::setprecision(6) << name_ << ": joint '"
                  << model_.joint(j).name << "' at t = " << block.t(k)
                  << " s: expected a torque below " << kLargestTorque
                  << " in magnitude (its square a double holds), got " << tau;
          throw InputError(message.str());
        }
        HashWord(tau, &hash_);
        if (carried_ >= 4) {
          // Fourth difference: blind to the smooth signal up to its cubic
          // terms, 70 sigma^2 for white noise.
          const double e = tau_[0](j) - 4 * tau_[1](j) + 6 * tau_[2](j) -
                           4 * tau_[3](j) + tau;
          ++histogram_(HistogramBin(std::abs(e)), j);
        }
        tau_[0](j) = tau_[1](j);
        tau_[1](j) = tau_[2](j);
        tau_[2](j) = tau_[3](j);
        tau_[3](j) = tau;
      }
    }
    if (block.has_torque && carried_ >= 4) ++torque_terms_;
    last_t_ = block.t(k);
    carried_ = std::min<Eigen::Index>(carried_ + 1, 4);
  }
  samples_ += rows;
}

void LogChecks::Finish(bool velocities_used) const {
  // Time in other units: a robot's log samples faster than every 10 s and
  // slower than 1 MHz.
  if (samples_ >= 3) {
    const double step =
        (last_t_ - first_t_) / static_cast<double>(samples_ - 1);
    if (step > kLongestMeanStep || step < kShortestMeanStep) {
      std::ostringstream message;
      message << std::setprecision(4) << name_
              << ": t: expected time stamps in seconds, got a mean step of "
              << step << " s over " << samples_ << " samples ("
              << (step > kLongestMeanStep
                      ? "nanoseconds, microseconds or milliseconds? give the "
                        "time in seconds"
                      : "seconds read as nanoseconds? a preset or format's "
                        "time_scale scales the time column")
              << ")";
      throw InputError(message.str());
    }
  }
  if (!has_velocity_ || !velocities_used) return;
  for (int j = 0; j < model_.num_joints(); ++j) {
    // The same signal in other units: strongly correlated, with the RMS
    // ratio of the velocities to the positions' rate near a unit factor.
    if (!(vv_(j) > 0 && ss_(j) > 0)) continue;
    const double correlation = vs_(j) / std::sqrt(vv_(j) * ss_(j));
    if (correlation < 0.9) continue;
    const double ratio = std::sqrt(vv_(j) / ss_(j));
    for (const UnitFactor& unit : kUnitFactors) {
      if (std::abs(std::log(ratio / unit.factor)) < std::log(1.25)) {
        std::ostringstream message;
        message << std::setprecision(4) << name_ << ": joint '"
                << model_.joint(j).name
                << "': expected velocities equal to the positions' rate of "
                   "change, got "
                << ratio << " times it; " << unit.cause;
        throw InputError(message.str());
      }
    }
  }
}

Eigen::VectorXd LogChecks::TorqueNoise() const {
  const Eigen::Index n = histogram_.cols();
  Eigen::VectorXd noise = Eigen::VectorXd::Zero(n);
  if (torque_terms_ == 0) return noise;
  // The median of |e| (0.6745 sigma_e for Gaussian e): a Coulomb step at a
  // reversal or a contact spoils the four differences it falls in, not the
  // estimate.
  for (Eigen::Index j = 0; j < n; ++j) {
    const double half = 0.5 * static_cast<double>(torque_terms_);
    double below = 0.0;
    for (Eigen::Index b = 0; b < histogram_.rows(); ++b) {
      const double count = static_cast<double>(histogram_(b, j));
      if (below + count >= half) {
        // Linear inside the bin (within an octave, mantissa is linear).
        const double fraction = count > 0 ? (half - below) / count : 0.0;
        const double median = BinValue(static_cast<double>(b) + fraction);
        noise(j) = median / (0.6745 * std::sqrt(70.0));
        break;
      }
      below += count;
    }
  }
  return noise;
}

void RefuseRepeatedLogs(const std::vector<const LogChecks*>& checks) {
  for (size_t a = 0; a < checks.size(); ++a) {
    for (size_t b = a + 1; b < checks.size(); ++b) {
      IDENT_THROW_UNLESS(checks[a]->fingerprint() != checks[b]->fingerprint() ||
                             checks[a]->samples() != checks[b]->samples(),
                         checks[b]->name(),
                         ": expected a log other than ",
                         checks[a]->name(),
                         ", got the same samples (a log given twice counts "
                         "its noise twice and halves its variance)");
    }
  }
}

void CheckLogs(const RobotModel& model,
               const std::vector<const JointLog*>& logs,
               const std::vector<std::string>& names,
               bool velocities_used) {
  IDENT_DEMAND(logs.size() == names.size());
  std::vector<LogChecks> checks;
  checks.reserve(logs.size());
  for (size_t i = 0; i < logs.size(); ++i) {
    checks.emplace_back(model, names[i]);
    checks.back().Add(*logs[i]);
    checks.back().Finish(velocities_used);
  }
  std::vector<const LogChecks*> pointers;
  for (const LogChecks& c : checks) pointers.push_back(&c);
  RefuseRepeatedLogs(pointers);
}

}  // namespace ident
