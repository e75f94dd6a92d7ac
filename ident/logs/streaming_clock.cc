#include "ident/logs/streaming_clock.h"

#include <algorithm>

namespace ident {
namespace {

constexpr size_t kSubsetSteps = 1 << 16;
constexpr Eigen::Index kStartSteps = 1000;
constexpr double kCandidateFactor = 3.0;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

void StreamingClock::Add(const Eigen::VectorXd& t) {
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    if (samples_ == 0) {
      first_ = t(k);
    } else {
      AddStep(last_, t(k) - last_);
    }
    last_ = t(k);
    ++samples_;
  }
}

void StreamingClock::AddStep(double time, double step) {
  largest_ = std::max(largest_, step);
  if (steps_ % stride_ == 0) {
    subset_.push_back(step);
    if (subset_.size() == kSubsetSteps) {  // keep every other one
      for (size_t k = 0; 2 * k < subset_.size(); ++k) subset_[k] = subset_[2 * k];
      subset_.resize(subset_.size() / 2);
      stride_ *= 2;
    }
  }
  ++steps_;
  if (steps_ == kStartSteps) {
    candidate_above_ = kCandidateFactor * Median(subset_);
    for (double s : subset_) {
      if (s > candidate_above_) candidates_.push_back(s);
    }
  } else if (steps_ > kStartSteps && step > candidate_above_) {
    candidates_.push_back(step);
  }
  if (in_bin_ == 0) {
    profile_t_.push_back(time);
    profile_step_.push_back(step);
  } else {
    profile_step_.back() = std::max(profile_step_.back(), step);
  }
  if (++in_bin_ == per_bin_) {
    in_bin_ = 0;
    if (profile_t_.size() == 2 * static_cast<size_t>(kClockProfileBins)) {
      for (size_t k = 0; k < profile_t_.size() / 2; ++k) {
        profile_t_[k] = profile_t_[2 * k];
        profile_step_[k] = std::max(profile_step_[2 * k], profile_step_[2 * k + 1]);
      }
      profile_t_.resize(kClockProfileBins);
      profile_step_.resize(kClockProfileBins);
      per_bin_ *= 2;
    }
  }
}

ClockSummary StreamingClock::Summary(double max_gap_steps) const {
  ClockSummary clock;
  clock.median_step = Median(subset_);
  clock.sample_period = clock.median_step;
  clock.largest_step = largest_;
  const double gap = max_gap_steps * clock.median_step;
  if (steps_ < kStartSteps) {
    for (double s : subset_) clock.gaps += s > gap;
  } else {
    for (double s : candidates_) clock.gaps += s > gap;
  }
  clock.profile_t = profile_t_;
  clock.profile_step = profile_step_;
  return clock;
}

}  // namespace ident
