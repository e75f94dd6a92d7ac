#include "ident/estimation/internal/two_lane_fold.h"

#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>
#include <utility>

#include "ident/support/error.h"

namespace ident {
namespace internal {
namespace {

// The blocks on their way from the reading thread to the two lanes, at most
// kDepth waiting for each, and the first error in log order. After an
// error in block i, blocks past i are neither handed out nor folded, while
// those before it still are: one of them may hold an earlier error.
class Handoff {
 public:
  // Hands block `index` to its lane, taking back a used block's buffers;
  // false when the block comes after an error.
  bool Push(long index, Eigen::Index end_sample, FoldBlock* block) {
    const int lane = index % 2;
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return count_[lane] < kDepth || index > limit_; });
    if (index > limit_) return false;
    Slot& slot = slots_[lane][(first_[lane] + count_[lane]) % kDepth];
    std::swap(slot.block, *block);
    slot.index = index;
    slot.end_sample = end_sample;
    ++count_[lane];
    lock.unlock();
    changed_.notify_all();
    return true;
  }

  // The lane's next block; false at the end or past an error.
  bool Pop(int lane, FoldBlock* block, long* index, Eigen::Index* end_sample) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return count_[lane] > 0 || closed_; });
    if (count_[lane] == 0) return false;
    Slot& slot = slots_[lane][first_[lane]];
    if (slot.index > limit_) return false;
    std::swap(slot.block, *block);
    *index = slot.index;
    *end_sample = slot.end_sample;
    first_[lane] = (first_[lane] + 1) % kDepth;
    --count_[lane];
    lock.unlock();
    changed_.notify_all();
    return true;
  }

  // No more blocks.
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    changed_.notify_all();
  }

  // Block `index` failed; the earliest failure is the one reported.
  void Fail(long index, std::exception_ptr error) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (index < limit_) {
        limit_ = index;
        error_ = std::move(error);
      }
    }
    changed_.notify_all();
  }

  void RethrowFirstError() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Blocks alternate between the lanes, so a lane can run ahead of the
  // other only as far as the queues reach. Three threads share two cores:
  // the scheduler stops a lane for milliseconds at a time. With 3 blocks
  // a lane (1 ms of work) the other lane then starved and a core idled:
  // the 1M-sample Panda log took 1.60 s, with 32 (13 ms, 4 MB) 1.36 s.
  static constexpr int kDepth = 32;
  struct Slot {
    FoldBlock block;
    long index = 0;
    Eigen::Index end_sample = 0;
  };
  std::mutex mutex_;
  std::condition_variable changed_;
  Slot slots_[2][kDepth];
  int first_[2] = {0, 0};
  int count_[2] = {0, 0};
  bool closed_ = false;
  long limit_ = std::numeric_limits<long>::max();
  std::exception_ptr error_;
};

void ReadBlocks(
    BlockSource* source,
    const std::function<void(const FoldBlock&, Eigen::Index)>& in_order,
    Handoff* handoff) {
  FoldBlock block;
  long index = 0;
  Eigen::Index first_sample = 0;
  try {
    while (source->Next(&block)) {
      // Blocks that lost all their samples (the speed test) are skipped:
      // which lane folds a block still depends on the log alone.
      if (block.num_samples() == 0) continue;
      in_order(block, first_sample);
      first_sample += block.num_samples();
      if (!handoff->Push(index, first_sample, &block)) break;
      ++index;
    }
  } catch (...) {
    handoff->Fail(index, std::current_exception());
  }
  handoff->Close();
}

void FoldLane(int lane,
              Handoff* handoff,
              SampleRegressor* regressor,
              const std::function<void(Eigen::Index)>& progress,
              JointFactors* factors) {
  FoldBlock block;
  long index = 0;
  Eigen::Index end_sample = 0;
  while (handoff->Pop(lane, &block, &index, &end_sample)) {
    try {
      if (block.rows_given) {
        factors->AddPacked(block.packed);
      } else {
        factors->AddSamples(block.samples, regressor);
      }
      if (progress) progress(end_sample);
    } catch (...) {
      handoff->Fail(index, std::current_exception());
      return;
    }
  }
}

}  // namespace

void FoldInTwoLanes(
    BlockSource* source,
    const RobotModel& model,
    const BaseParameters& base,
    const std::function<void(const FoldBlock&, Eigen::Index)>& in_order,
    const std::function<void(Eigen::Index)>& progress,
    JointFactors* factors) {
  IDENT_DEMAND(factors->samples() == 0);
  Handoff handoff;
  JointFactors second = *factors;
  SampleRegressor first_regressor(model, base), second_regressor(model, base);
  std::thread reading(ReadBlocks, source, std::cref(in_order), &handoff);
  std::thread second_lane(FoldLane, 1, &handoff, &second_regressor,
                          std::function<void(Eigen::Index)>(), &second);
  FoldLane(0, &handoff, &first_regressor, progress, factors);
  reading.join();
  second_lane.join();
  handoff.RethrowFirstError();
  factors->Finish();
  second.Finish();
  factors->Merge(second);
  if (progress) progress(factors->samples());
}

}  // namespace internal
}  // namespace ident
