#pragma once

#include <Eigen/Core>
#include <functional>

#include "ident/estimation/internal/joint_factors.h"

namespace ident {
namespace internal {

/// A block of a log's samples to fold into joint factors: their states, from
/// which the rows are built where they fold, or (rows_given) their rows of
/// W_b and tau already built, for instance low-passed in parallel, packed a
/// sample a row (PackedRows). samples.t holds the samples' times either way.
struct FoldBlock {
  JointLog samples;
  bool rows_given = false;
  RowBlock packed;
  Eigen::Index num_samples() const { return samples.t.size(); }
};

/// The blocks of one log, in order.
class BlockSource {
 public:
  virtual ~BlockSource() = default;
  /// The next block (its buffers may be reused); false at the end.
  virtual bool Next(FoldBlock* block) = 0;
  /// Scale of the least-squares variance for correlated rows (see
  /// PreparedLog::noise_variance_factor), averaged over the rows.
  virtual double noise_variance_factor() const { return 1.0; }
};

/// Folds every block of `source` into *factors (fresh) on both cores. A
/// thread reads the blocks (the parsing) and hands them out in turn to two
/// lanes, the calling thread and another, which build their rows (the
/// regressor) and fold them into factors of their own; at the end the second
/// lane's factors fold into the first's. Which lane folds a block depends on
/// its place in the log only, so the estimate is the same from run to run.
///
/// `in_order` sees each block, with the index of its first sample, on the
/// reading thread and in log order (for plot samples); `progress` is told
/// on the calling thread how many samples have been folded. The first error
/// in log order, of the reading or of either lane, is rethrown.
void FoldInTwoLanes(
    BlockSource* source,
    const RobotModel& model,
    const BaseParameters& base,
    const std::function<void(const FoldBlock&, Eigen::Index)>& in_order,
    const std::function<void(Eigen::Index)>& progress,
    JointFactors* factors);

}  // namespace internal
}  // namespace ident
