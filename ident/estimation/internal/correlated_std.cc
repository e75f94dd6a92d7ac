#include "ident/estimation/internal/correlated_std.h"

#include <algorithm>
#include <cmath>

namespace ident {
namespace internal {
namespace {

constexpr int kLevels = 8;           // batch lengths 8, 32, ..., 131072
constexpr Eigen::Index kShortest = 8;
constexpr Eigen::Index kBuffered = 64;  // batch sums per SYRK update
constexpr Eigen::Index kFewestBatches = 20;
// A level whose median variance exceeds the one below by this much is
// still short of the residuals' correlation.
constexpr double kStillGrowing = 1.2;

// Batches of one length on one grid: their score sums' outer products
// (through a buffer, as one symmetric rank-k update) and, per joint, the
// squares of their residual sums.
struct BatchGrid {
  Eigen::Index length = 0;
  Eigen::Index filled = 0;  // samples in the open batch
  Eigen::Index first = 0;   // samples of the first (partial) batch
  Eigen::VectorXd score, residual;  // sums over the open batch
  Eigen::MatrixXd buffer, outer;
  Eigen::Index buffered = 0;
  Eigen::VectorXd residual_squares;
  Eigen::Index batches = 0;

  BatchGrid(Eigen::Index length, Eigen::Index phase, Eigen::Index r, int n)
      : length(length),
        first(phase > 0 ? phase : length),
        score(Eigen::VectorXd::Zero(r)),
        residual(Eigen::VectorXd::Zero(n)),
        buffer(r, kBuffered),
        outer(Eigen::MatrixXd::Zero(r, r)),
        residual_squares(Eigen::VectorXd::Zero(n)) {}

  // Adds `count` samples whose sums are given; closes the batch when full.
  void Add(const Eigen::VectorXd& s, const Eigen::VectorXd& e,
           Eigen::Index count) {
    score += s;
    residual += e;
    filled += count;
    if (filled >= (batches == 0 ? first : length)) Close();
  }

  void Close() {
    if (filled == 0) return;
    buffer.col(buffered++) = score;
    if (buffered == kBuffered) Flush();
    residual_squares.array() += residual.array().square();
    score.setZero();
    residual.setZero();
    filled = 0;
    ++batches;
  }

  void Flush() {
    if (buffered == 0) return;  // (an empty product divides by zero in Eigen)
    outer.selfadjointView<Eigen::Lower>().rankUpdate(
        buffer.leftCols(buffered));
    buffered = 0;
  }
};

}  // namespace

CorrelatedStd EstimateCorrelatedStd(const std::vector<RowSource*>& sources,
                                    const Eigen::VectorXd& beta,
                                    const Eigen::VectorXd& weight,
                                    const Eigen::MatrixXd& P,
                                    const Eigen::VectorXd& scale,
                                    int n) {
  const Eigen::Index r = beta.size();
  // grids[2 l] on offset 0, grids[2 l + 1] offset by half a batch.
  std::vector<BatchGrid> grids;
  for (int level = 0; level < kLevels; ++level) {
    const Eigen::Index length = kShortest << (2 * level);
    grids.emplace_back(length, 0, r, n);
    grids.emplace_back(length, length / 2, r, n);
  }
  // Level 0 takes samples; the longer ones take its closed batches (all
  // their boundaries fall on multiples of 8).
  Eigen::VectorXd s(r), e(n);
  Eigen::VectorXd squares = Eigen::VectorXd::Zero(n);
  // The last kResidualLags residuals (a ring, column `latest` the newest)
  // and the sums of lagged products.
  Eigen::MatrixXd recent = Eigen::MatrixXd::Zero(n, kResidualLags);
  Eigen::MatrixXd lagged = Eigen::MatrixXd::Zero(n, kResidualLags);
  Eigen::Index latest = 0;
  Eigen::MatrixXi histogram = Eigen::MatrixXi::Zero(kHistogramBins, n);
  Eigen::VectorXi below = Eigen::VectorXi::Zero(n), above = below;
  Eigen::Index samples = 0;
  RowBlock A;
  Eigen::VectorXd b, t;
  for (RowSource* source : sources) {
    while (source->Next(&A, &b, &t)) {
      const Eigen::Index count = t.size();
      for (Eigen::Index c = 0; c < count; ++c) {
        s.setZero();
        for (int j = 0; j < n; ++j) {
          const Eigen::Index row = c * n + j;
          e(j) = weight(j) * (b(row) - A.row(row).dot(beta));
          s.noalias() += (weight(j) * e(j)) * A.row(row).transpose();
        }
        squares.array() += e.array().square();
        for (Eigen::Index lag = 1; lag <= std::min<Eigen::Index>(samples, kResidualLags);
             ++lag) {
          const Eigen::Index at = (latest - lag + 1 + kResidualLags) % kResidualLags;
          lagged.col(lag - 1).array() += e.array() * recent.col(at).array();
        }
        latest = (latest + 1) % kResidualLags;
        recent.col(latest) = e;
        for (int j = 0; j < n; ++j) {
          if (!(scale(j) > 0)) continue;  // an exact fit: no noise to bin
          // In units of the noise model's sigma, unweighted.
          const double z = e(j) / (weight(j) * scale(j));
          const double bin = (z + kHistogramSigmas) / (2 * kHistogramSigmas) *
                             kHistogramBins;
          if (!(bin >= 0)) {
            ++below(j);
          } else if (bin >= kHistogramBins) {
            ++above(j);
          } else {
            ++histogram(static_cast<Eigen::Index>(bin), j);
          }
        }
        ++samples;
        grids[1].Add(s, e, 1);
        BatchGrid& shortest = grids[0];
        shortest.score += s;
        shortest.residual += e;
        if (++shortest.filled == kShortest) {
          for (size_t g = 2; g < grids.size(); ++g) {
            grids[g].Add(shortest.score, shortest.residual, kShortest);
          }
          shortest.Close();
        }
      }
    }
  }
  // The last samples, short of a batch of 8, into the longer grids too.
  if (grids[0].filled > 0) {
    for (size_t g = 2; g < grids.size(); ++g) {
      grids[g].Add(grids[0].score, grids[0].residual, grids[0].filled);
    }
  }
  for (BatchGrid& grid : grids) {
    grid.Close();
    grid.Flush();
  }
  CorrelatedStd out;
  out.samples = samples;
  out.autocorrelation = Eigen::MatrixXd::Zero(kResidualLags + 1, n);
  for (int j = 0; j < n; ++j) {
    if (squares(j) == 0) continue;
    out.autocorrelation(0, j) = 1.0;
    for (int lag = 1; lag <= kResidualLags; ++lag) {
      out.autocorrelation(lag, j) = lagged(j, lag - 1) / squares(j);
    }
  }
  out.lag1 = out.autocorrelation.row(1).transpose();
  out.histogram = histogram;
  out.below = below;
  out.above = above;
  // Andrews (1991): the Bartlett bandwidth for AR(1) residuals of
  // coefficient rho is 1.1447 (alpha N)^(1/3); batches of twice that.
  const double rho = std::clamp(out.lag1.maxCoeff(), 0.0, 0.99);
  const double alpha =
      4 * rho * rho / std::pow((1 - rho) * (1 + rho), 2.0);
  const double wanted =
      2.0 * 1.1447 * std::cbrt(alpha * static_cast<double>(samples));
  // The long-run covariance by batch means at each level, and their median
  // diagonal (the parameters' variances).
  auto omega_at = [&](int level) {
    Eigen::MatrixXd omega =
        0.5 * (grids[2 * level].outer + grids[2 * level + 1].outer);
    return Eigen::MatrixXd(omega.selfadjointView<Eigen::Lower>());
  };
  auto median_variance = [&](int level) {
    const Eigen::VectorXd v = (P * omega_at(level) * P).diagonal();
    std::vector<double> values(v.data(), v.data() + v.size());
    std::nth_element(
        values.begin(), values.begin() + values.size() / 2, values.end());
    return values.empty() ? 0.0 : values[values.size() / 2];
  };
  auto enough_batches = [&](int level) {
    return samples / grids[2 * level].length >= kFewestBatches;
  };
  int level = 0;
  while (level + 1 < kLevels &&
         static_cast<double>(grids[2 * level].length) < wanted &&
         enough_batches(level + 1)) {
    ++level;
  }
  // Residuals of model error (a slow component under white noise) hide
  // from the lag-1 rule: longer batches while the variance still grows.
  while (level + 1 < kLevels && enough_batches(level + 1) &&
         median_variance(level + 1) > kStillGrowing * median_variance(level)) {
    ++level;
  }
  const BatchGrid& on = grids[2 * level];
  const BatchGrid& off = grids[2 * level + 1];
  out.batch = on.length;
  out.beta_std =
      (P * omega_at(level) * P).diagonal().cwiseMax(0.0).cwiseSqrt();
  out.effective_samples.resize(n);
  for (int j = 0; j < n; ++j) {
    const double long_run =
        0.5 * (on.residual_squares(j) + off.residual_squares(j));
    out.effective_samples(j) =
        long_run > 0 ? static_cast<double>(samples) * squares(j) / long_run
                     : static_cast<double>(samples);
  }
  return out;
}

}  // namespace internal
}  // namespace ident
