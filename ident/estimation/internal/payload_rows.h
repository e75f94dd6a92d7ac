#pragma once

// What the payload and the drive-gain fits share: the kept rows of a
// prepared log (with its parallel filter), which payload parameters the
// arm's structure lets any motion determine, and the names for messages.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "ident/dynamics/regressor.h"
#include "ident/estimation/joint_weighted_fit.h"
#include "ident/estimation/payload.h"
#include "ident/logs/log_preparation.h"
#include "ident/support/error.h"

namespace ident {
namespace internal {

constexpr int kPayloadColumns = 10;

// The kept rows of one prepared segment, `cols` columns: fill(s, Y, block)
// writes the n x cols block of full-rate sample s of the segment's log
// `log` from its regressor Y.
// A segment with a parallel filter (decimation, torque cut-off) is
// low-passed over all its rows before the kept ones are taken, so that
// linear relations between the columns still hold.
template <typename Fill>
Eigen::MatrixXd SegmentRows(const RobotModel& model,
                            const PreparedLog& segment,
                            int cols,
                            const Fill& fill) {
  const int n = model.num_joints();
  // Scratch memory for each of the two threads that write samples.
  RegressorWorkspace ws[2] = {RegressorWorkspace(model),
                              RegressorWorkspace(model)};
  Eigen::MatrixXd Y[2], block[2];
  for (int t = 0; t < 2; ++t) {
    Y[t].resize(n, model.num_parameters());
    block[t].resize(n, cols);
  }
  return ParallelFilteredRows(
      segment, n, cols,
      [&](Eigen::Index s, Eigen::Ref<Eigen::MatrixXd> rows, int t) {
        ComputeRegressor(model,
                         segment.log.q.row(s).transpose(),
                         segment.log.qd.row(s).transpose(),
                         segment.log.qdd.row(s).transpose(),
                         &ws[t],
                         Y[t]);
        IDENT_THROW_UNLESS(Y[t].allFinite(),
                           "log: sample at t = ",
                           segment.log.t(s),
                           " s: expected states whose regressor is finite, ",
                           "got an overflow (|q|, |qd| or |qdd| too large)");
        fill(segment.log, s, Y[t], &block[t]);
        rows = block[t];
      });
}

// Kept samples of a prepared log, in time order: the time since the log's
// first sample, the positions, the rows, and the segment each belongs to.
struct KeptSamples {
  std::vector<double> t;
  std::vector<int> segment;
  Eigen::MatrixXd q;     // samples x n
  Eigen::MatrixXd rows;  // samples n x cols, sample-major
  double noise_variance_factor = 1.0;
};

template <typename Fill>
KeptSamples CollectRows(const RobotModel& model,
                        const JointLog& log,
                        const PreparedSegments& prepared,
                        int cols,
                        const Fill& fill) {
  const int n = model.num_joints();
  KeptSamples out;
  const Eigen::Index total = prepared.num_kept();
  out.q.resize(total, n);
  out.rows.resize(total * n, cols);
  Eigen::Index next = 0;
  double factor_sum = 0.0;
  const double t0 = log.num_samples() > 0 ? log.t(0) : 0.0;
  for (size_t k = 0; k < prepared.segments.size(); ++k) {
    const PreparedLog& segment = prepared.segments[k];
    const Eigen::Index kept = static_cast<Eigen::Index>(segment.kept.size());
    out.rows.middleRows(next * n, kept * n) =
        SegmentRows(model, segment, cols, fill);
    for (Eigen::Index c = 0; c < kept; ++c) {
      const Eigen::Index s = segment.kept[c];
      out.t.push_back(segment.log.t(s) - t0);
      out.segment.push_back(static_cast<int>(k));
      out.q.row(next + c) = segment.log.q.row(s);
    }
    factor_sum += segment.noise_variance_factor * static_cast<double>(kept);
    next += kept;
  }
  out.noise_variance_factor =
      total > 0 ? factor_sum / static_cast<double>(total) : 1.0;
  return out;
}

inline void RequireTorques(const JointLog& log, const char* which, int n) {
  IDENT_THROW_UNLESS(log.has_torque,
                     which,
                     ": expected torque columns tau1..tau",
                     n,
                     ", got none");
}

// Which of the payload's parameters the structure of the arm lets any
// motion determine: the payload regressor Y_n T at random states within
// the joint limits (seeded).
inline std::array<bool, 10> StructurallyDetermined(const RobotModel& model,
                                                   const Matrix10d& T) {
  const int n = model.num_joints();
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointWeightedFit fit(n, kPayloadColumns);
  RegressorWorkspace ws(model);
  Eigen::MatrixXd Y(n, model.num_parameters());
  Eigen::VectorXd q(n), qd(n), qdd(n);
  const int states = std::max(60, 200 / n);
  Eigen::MatrixXd A(n, kPayloadColumns);
  for (int s = 0; s < states; ++s) {
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model.joint(j).limits;
      const double lo = std::isfinite(l.q_min) ? l.q_min : -M_PI;
      const double hi = std::isfinite(l.q_max) ? l.q_max : M_PI;
      q(j) = lo + (hi - lo) * unit(rng);
      qd(j) = normal(rng);
      qdd(j) = normal(rng);
    }
    ComputeRegressor(model, q, qd, qdd, &ws, Y);
    A = Y.middleCols(10 * (n - 1), 10) * T;
    fit.AddRows(A, Eigen::VectorXd::Zero(n));
  }
  const JointWeightedSolution s = fit.Solve(false, 1e-8);
  std::array<bool, 10> determined{};
  for (int k = 0; k < 10; ++k) determined[k] = s.determined[k];
  return determined;
}

inline std::string PayloadParameterName(int k) { return LinkParameterNames()[k]; }

inline std::string Names(const std::vector<int>& indices,
                  const std::vector<std::string>& names) {
  std::string out;
  for (const int k : indices) out += (out.empty() ? "" : ", ") + names[k];
  return out;
}

}  // namespace internal
}  // namespace ident
