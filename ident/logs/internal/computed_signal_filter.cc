#include "ident/logs/internal/computed_signal_filter.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "ident/support/error.h"
#include "ident/support/internal/avx2_clone.h"
#include "ident/support/internal/huge_pages.h"

namespace ident {
namespace {

// Waits for ready() on `changed` under `mutex`. (Spinning first, with
// PAUSE, was slower: under a hypervisor a pausing loop makes the virtual
// CPU exit to it.)
template <typename Ready>
void Await(const Ready& ready,
           std::mutex* mutex,
           std::condition_variable* changed) {
  std::unique_lock<std::mutex> lock(*mutex);
  changed->wait(lock, ready);
}

// Runs a function on the calling thread and on a second, persistent one at
// the same time: hundreds of jobs, one per chunk, would cost as many
// thread starts.
class TwoThreads {
 public:
  TwoThreads() : other_([this] { Serve(); }) {}
  ~TwoThreads() {
    quit_ = true;
    Notify();
    other_.join();
  }

  // job(0) here and job(1) on the other thread; when both are done,
  // rethrows job(0)'s error, else job(1)'s.
  void Run(const std::function<void(int)>& job) {
    job_ = &job;
    const long posted = posted_jobs_.load() + 1;
    posted_jobs_.store(posted);
    Notify();
    std::exception_ptr mine;
    try {
      job(0);
    } catch (...) {
      mine = std::current_exception();
    }
    Await([&] { return finished_jobs_.load() == posted; }, &mutex_,
          &changed_);
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // The waiter checks its condition under the mutex: taking it here, between
  // the change and the notification, means no wake-up is lost.
  void Notify() {
    { std::lock_guard<std::mutex> lock(mutex_); }
    changed_.notify_all();
  }

  void Serve() {
    for (long done = 0;;) {
      Await([&] { return quit_.load() || posted_jobs_.load() != done; },
            &mutex_, &changed_);
      if (quit_) return;
      std::exception_ptr error;
      try {
        (*job_)(1);
      } catch (...) {
        error = std::current_exception();
      }
      error_ = error;
      finished_jobs_.store(++done);
      Notify();
    }
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  // Written before posted_jobs_ (by Run) or finished_jobs_ (by Serve) is
  // stored and read after it is seen: the atomics order them.
  const std::function<void(int)>* job_ = nullptr;
  std::exception_ptr error_;
  std::atomic<long> posted_jobs_{0}, finished_jobs_{0};
  std::atomic<bool> quit_{false};
  std::thread other_;  // last: it starts once the rest is initialised
};

// The cascade's state for the signals: z1 and z2 of each, per section.
struct CascadeState {
  std::vector<double> z;
  bool started = false;
};

// Rows of `width` values, a whole number of 64-byte cache lines apart from
// a line boundary on: the two threads computing a chunk's rows never write
// the same line.
class RowBuffer {
 public:
  explicit RowBuffer(Eigen::Index width)
      : stride_((width + kLine - 1) / kLine * kLine) {}
  void Reserve(Eigen::Index rows) {
    if (rows <= rows_) return;
    storage_.assign(rows * stride_ + kLine, 0.0);
    const auto address = reinterpret_cast<std::uintptr_t>(storage_.data());
    base_ = storage_.data() + (64 - address % 64) % 64 / sizeof(double);
    rows_ = rows;
  }
  double* row(Eigen::Index k) { return base_ + k * stride_; }
  Eigen::Index stride() const { return stride_; }

 private:
  static constexpr Eigen::Index kLine = 64 / sizeof(double);
  Eigen::Index stride_, rows_ = 0;
  std::vector<double> storage_;
  double* base_ = nullptr;
};

// One sample of `width` signals through every section of the cascade, in
// place. The arithmetic is CausalPass's (signal_processing.cc) operation for
// operation, sample by sample instead of section by section, so the values
// are the same to the bit; on the first sample each section starts in the
// steady state of its input, as CausalPass does.
IDENT_ALSO_FOR_AVX2
void Step(const LowPassFilter& filter,
          double* __restrict u,
          Eigen::Index width,
          CascadeState* state) {
  double* z = state->z.data();
  for (const BiquadSection& s : filter.sections) {
    double* __restrict z1 = z;
    double* __restrict z2 = z + width;
    z += 2 * width;
    const double b0 = s.b0, b1 = s.b1, b2 = s.b2, a1 = s.a1, a2 = s.a2;
    if (!state->started) {
      for (Eigen::Index i = 0; i < width; ++i) {
        z2[i] = (b2 - a2) * u[i];
        z1[i] = (b1 - a1) * u[i] + z2[i];
      }
    }
    for (Eigen::Index i = 0; i < width; ++i) {
      const double x = u[i];
      const double y = b0 * x + z1[i];
      z1[i] = b1 * x - a1 * y + z2[i];
      z2[i] = b2 * x - a2 * y;
      u[i] = y;
    }
  }
  state->started = true;
}

}  // namespace

RowMajorMatrix ZeroPhaseFilterComputed(const LowPassFilter& filter,
                                       Eigen::Index length,
                                       Eigen::Index width,
                                       const ComputeSamples& compute,
                                       const std::vector<Eigen::Index>& kept,
                                       Eigen::Index chunk) {
  IDENT_DEMAND(length >= 1 && width >= 0 && chunk >= 1);
  const Eigen::Index N = length, W = width;
  RowMajorMatrix out = UntouchedMatrix<RowMajorMatrix>(
      static_cast<Eigen::Index>(kept.size()), W);
  if (W == 0) return out;
  const Eigen::Index P = ZeroPhasePadding(filter, N);
  TwoThreads threads;
  // Samples [first, first + count) into rows: the first part on this
  // thread, after `before` (filtering the chunk computed last), the rest
  // on the other. The filter runs on this thread alone: split between the
  // two, each would read half its rows from the other core's cache, which
  // measured slower than one thread. The share is rebalanced after each
  // chunk from the time both took; where the split falls does not change a
  // value.
  double other_share = 0.6;
  auto compute_rows = [&](Eigen::Index first, Eigen::Index count,
                          RowBuffer* rows,
                          const std::function<void()>& before) {
    rows->Reserve(count);
    const Eigen::Index mine = count - static_cast<Eigen::Index>(
                                          other_share * count);
    double seconds[2] = {0, 0};
    threads.Run([&](int t) {
      const auto start = std::chrono::steady_clock::now();
      const Eigen::Index a = t == 0 ? 0 : mine, b = t == 0 ? mine : count;
      if (t == 0 && before) before();
      if (b > a) compute(first + a, b - a, rows->row(a), rows->stride(), t);
      seconds[t] = std::chrono::duration<double>(
                       std::chrono::steady_clock::now() - start)
                       .count();
    });
    const Eigen::Index others = count - mine;
    if (others < 16 || !before) return;
    // Per sample computed; this thread's other work is what is left.
    const double per_sample = seconds[1] / static_cast<double>(others);
    const double filtering = std::max(0.0, seconds[0] - per_sample * mine);
    const double balanced =
        (per_sample * count + filtering) / (2.0 * per_sample * count);
    other_share = std::clamp(0.5 * (other_share + balanced), 0.05, 0.95);
  };
  // Rows [0, count) through a state, forward (in order) or backward.
  auto filter_rows = [&](RowBuffer* rows, Eigen::Index count,
                         CascadeState* state, bool backward) {
    for (Eigen::Index i = 0; i < count; ++i) {
      Step(filter, rows->row(backward ? count - 1 - i : i), W, state);
    }
  };
  // An end's padding: pad row k = 2 x(end) - x(end + step (k + 1)).
  auto reflect = [&](RowBuffer* ends, Eigen::Index end, Eigen::Index step,
                     RowBuffer* pad) {
    pad->Reserve(P);
    const double* x_end = ends->row(end);
    for (Eigen::Index k = 0; k < P; ++k) {
      const double* x = ends->row(end + step * (k + 1));
      double* p = pad->row(k);
      for (Eigen::Index i = 0; i < W; ++i) p[i] = 2.0 * x_end[i] - x[i];
    }
  };
  const auto fresh = [&] {
    CascadeState state;
    state.z.assign(2 * filter.sections.size() * W, 0.0);
    return state;
  };
  const Eigen::Index chunks = (N + chunk - 1) / chunk;
  auto first_of = [&](Eigen::Index c) { return c * chunk; };
  auto count_of = [&](Eigen::Index c) { return std::min(chunk, N - c * chunk); };

  // The forward pass over [front pad; samples; end pad], keeping the state
  // at the start of every chunk of samples, and the end pad's output.
  // ZeroPhaseSignalFilter's front pad is 2 x(0) - x(P - k) for k = 0 ..
  // P-1: reflect's rows from the last to the first.
  CascadeState forward = fresh(), backward = fresh();
  RowBuffer ends(W), pad(W), rows[2] = {RowBuffer(W), RowBuffer(W)};
  compute_rows(0, P + 1, &ends, {});  // x(0) .. x(P)
  reflect(&ends, 0, 1, &pad);
  filter_rows(&pad, P, &forward, true);
  std::vector<CascadeState> saved(chunks);
  compute_rows(first_of(0), count_of(0), &rows[0], {});
  for (Eigen::Index c = 0; c < chunks; ++c) {
    saved[c] = forward;
    RowBuffer* these = &rows[c % 2];
    const auto filter_these = [&] {
      filter_rows(these, count_of(c), &forward, false);
    };
    if (c + 1 < chunks) {
      compute_rows(first_of(c + 1), count_of(c + 1), &rows[(c + 1) % 2],
                   filter_these);
    } else {
      filter_these();
    }
  }
  compute_rows(N - 1 - P, P + 1, &ends, {});  // x(N-1-P) .. x(N-1)
  reflect(&ends, P, -1, &pad);  // row k: 2 x(N-1) - x(N-2-k)
  filter_rows(&pad, P, &forward, false);

  // The backward pass: the end pad, then each chunk from the last, its
  // forward output made again from its saved state.
  filter_rows(&pad, P, &backward, true);
  compute_rows(first_of(chunks - 1), count_of(chunks - 1),
               &rows[(chunks - 1) % 2], {});
  for (Eigen::Index c = chunks - 1; c >= 0; --c) {
    RowBuffer* these = &rows[c % 2];
    const auto filter_these = [&] {
      const Eigen::Index first = first_of(c), count = count_of(c);
      forward = saved[c];
      filter_rows(these, count, &forward, false);
      filter_rows(these, count, &backward, true);
      const auto from = std::lower_bound(kept.begin(), kept.end(), first);
      const auto to = std::lower_bound(from, kept.end(), first + count);
      for (auto it = from; it != to; ++it) {
        const double* z = these->row(*it - first);
        std::copy(z, z + W, out.row(it - kept.begin()).data());
      }
    };
    if (c > 0) {
      compute_rows(first_of(c - 1), count_of(c - 1), &rows[(c - 1) % 2],
                   filter_these);
    } else {
      filter_these();
    }
  }
  return out;
}

}  // namespace ident
