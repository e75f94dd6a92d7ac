#include "ident/estimation/least_squares.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/support/error.h"
#include "ident/support/internal/all_finite.h"
#include "ident/support/internal/avx2_clone.h"
#include "ident/support/internal/dense_svd.h"
#include "ident/support/internal/quad.h"

namespace ident {

StreamingLeastSquares::StreamingLeastSquares(int num_unknowns)
    : P_(num_unknowns),
      R_(Eigen::MatrixXd::Zero(num_unknowns + 1, num_unknowns + 1)) {
  IDENT_DEMAND(num_unknowns > 0);
}

// Rows folded in at a time by AddRows: 64 rows of fifty unknowns stay in
// the L1 cache through the update.
constexpr Eigen::Index kFoldRows = 64;

namespace {

using internal::quad::Broadcast;
using internal::quad::Load;
using internal::quad::Quad;
using internal::quad::Store;
using internal::quad::Sum;

// x / divisor four at a time: a division is exact to the last bit, so this
// is what Eigen's x /= divisor gives, at twice its two-wide rate (the
// divisions of the reflections' vectors took an eighth of FoldRows).
inline void DivideInPlace(double* x, Eigen::Index m, double divisor) {
  const Quad d = {divisor, divisor, divisor, divisor};
  Eigen::Index i = 0;
  for (; i + 4 <= m; i += 4) Store(x + i, Load(x + i) / d);
  for (; i < m; ++i) x[i] /= divisor;
}

inline bool AllFiniteColumns(const Eigen::Ref<Eigen::MatrixXd>& B) {
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    if (!internal::AllFinite(B.col(j).data(), B.rows())) return false;
  }
  return true;
}

// The reflection I - tau [1; x][1; x]^T of [R's row k; B] needs, for each
// column c of B to its right, the dot product x.c. FoldRows takes the
// columns kGroup = 4 at a time: their dot products in one pass over x,
// each column's summed four lanes wide and then across them (Sum), so that
// each value of x is loaded once per four columns. The L1 cache's load
// rate, not the arithmetic, bounds these kernels.
constexpr int kGroup = 4;

inline void DotColumns(const double* x,
                       Eigen::Index m,
                       const double* c,
                       Eigen::Index column_stride,
                       double* d) {
  Quad s[kGroup];
  for (int l = 0; l < kGroup; ++l) s[l] = Quad{0, 0, 0, 0};
  Eigen::Index i = 0;
  for (; i + 4 <= m; i += 4) {
    const Quad xi = Load(x + i);
    for (int l = 0; l < kGroup; ++l) {
      s[l] += xi * Load(c + l * column_stride + i);
    }
  }
  for (int l = 0; l < kGroup; ++l) d[l] = Sum(s[l]);
  for (; i < m; ++i) {
    for (int l = 0; l < kGroup; ++l) d[l] += x[i] * c[l * column_stride + i];
  }
}

// Reflection k applied to kGroup neighbouring columns, given their dot
// products d with its x, and in the same pass over the updated values
// their dot products with the next reflection's x_next (written to d; none
// when x_next is null). Each value is computed as by a pass of its own,
// in the same order, so the results are those of DotColumns on the
// updated columns: the fusion only saves the second pass's loads.
inline void ReflectColumns(const double* x,
                           Eigen::Index m,
                           double tau,
                           const double* x_next,
                           double* c,
                           Eigen::Index column_stride,
                           double* r,
                           Eigen::Index r_stride,
                           double* d) {
  double w[kGroup];
  Quad v[kGroup];
  for (int l = 0; l < kGroup; ++l) {
    w[l] = tau * (r[l * r_stride] + d[l]);
    r[l * r_stride] -= w[l];
    v[l] = Broadcast(w[l]);
  }
  Eigen::Index i = 0;
  if (x_next == nullptr) {
    for (; i + 4 <= m; i += 4) {
      const Quad xi = Load(x + i);
      for (int l = 0; l < kGroup; ++l) {
        double* cl = c + l * column_stride + i;
        Store(cl, Load(cl) - v[l] * xi);
      }
    }
  } else {
    Quad s[kGroup];
    for (int l = 0; l < kGroup; ++l) s[l] = Quad{0, 0, 0, 0};
    for (; i + 4 <= m; i += 4) {
      const Quad xi = Load(x + i), ni = Load(x_next + i);
      for (int l = 0; l < kGroup; ++l) {
        double* cl = c + l * column_stride + i;
        const Quad u = Load(cl) - v[l] * xi;
        Store(cl, u);
        s[l] += ni * u;
      }
    }
    for (int l = 0; l < kGroup; ++l) d[l] = Sum(s[l]);
  }
  for (Eigen::Index t = i; t < m; ++t) {
    for (int l = 0; l < kGroup; ++l) c[l * column_stride + t] -= w[l] * x[t];
  }
  if (x_next == nullptr) return;
  for (; i < m; ++i) {
    for (int l = 0; l < kGroup; ++l) {
      d[l] += x_next[i] * c[l * column_stride + i];
    }
  }
}

}  // namespace

void StreamingLeastSquares::AddRows(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::VectorXd>& b,
                                    Eigen::Index represented_rows) {
  IDENT_DEMAND(A.cols() == P_ && A.rows() == b.size());
  if (A.rows() == 0) return;
  chunk_.resize(std::min(kFoldRows, A.rows()), P_ + 1);
  for (Eigen::Index first = 0; first < A.rows(); first += kFoldRows) {
    const Eigen::Index m = std::min(kFoldRows, A.rows() - first);
    chunk_.topLeftCorner(m, P_) = A.middleRows(first, m);
    chunk_.block(0, P_, m, 1) = b.segment(first, m);
    FoldRows(chunk_.topRows(m), 0);
  }
  rows_ += represented_rows >= 0 ? represented_rows : A.rows();
}

void StreamingLeastSquares::AddFactor(const StreamingLeastSquares& other) {
  IDENT_DEMAND(other.P_ == P_);
  if (!other.finite_) finite_ = false;
  chunk_ = other.R_;
  FoldRows(chunk_, other.rows_);
}

// Also compiled for AVX2, which takes the four-wide kernels in one register.
IDENT_ALSO_FOR_AVX2
void StreamingLeastSquares::FoldRows(Eigen::Ref<Eigen::MatrixXd> B,
                                     Eigen::Index represented_rows) {
  IDENT_DEMAND(B.cols() == P_ + 1);
  rows_ += represented_rows >= 0 ? represented_rows : B.rows();
  if (B.rows() == 0 || !finite_) return;
  if (!AllFiniteColumns(B)) {
    finite_ = false;
    return;
  }
  // The QR of [R; B] with R upper triangular: reflection k mixes row k of
  // R with the rows of B only (R's rows below k are zero in column k), so
  // it costs 4 m (P+1-k) flops instead of touching all P+1+m rows. The
  // reflections follow Eigen's makeHouseholder convention, so R, signs
  // included, is that of a HouseholderQR of the stacked matrix. With m of
  // tens, B stays in the L1 cache (a compact-WY blocked form measured no
  // faster at these sizes).
  //
  // Each reflection is applied to a column as a dot product with x and an
  // update of the same m values. Column k+1 is updated first, which gives
  // reflection k+1; the other columns' updates then also take their dot
  // products with it, so each reflection passes over the columns once.
  const Eigen::Index q = P_ + 1, m = B.rows(), stride = B.outerStride();
  using Column = Eigen::Map<Eigen::VectorXd>;
  dots_.resize(q);
  // Reflection k from column k (after the reflections before it), its x
  // in place of the column; false, and no reflection, when it is zero.
  const auto reflection = [&](Eigen::Index k, double* tau) {
    Column x(B.col(k).data(), m);
    const double tail = x.squaredNorm();
    if (tail <= std::numeric_limits<double>::min()) return false;
    const double alpha = R_(k, k);
    double beta = std::sqrt(alpha * alpha + tail);
    if (alpha >= 0) beta = -beta;
    *tau = (beta - alpha) / beta;
    DivideInPlace(x.data(), m, alpha - beta);
    R_(k, k) = beta;
    return true;
  };
  double tau = 0.0;
  bool reflects = reflection(0, &tau);
  bool dots_known = false;  // dots_(j) = x_k.c_j for j > k
  for (Eigen::Index k = 0; k + 1 < q; ++k) {
    if (!reflects) {
      reflects = reflection(k + 1, &tau);
      dots_known = false;
      continue;
    }
    const Column x(B.col(k).data(), m);
    if (!dots_known) {
      // Four columns at a time from k+1, the last (q-k-1) % 4 one by one,
      // as the fused pass below groups them.
      Eigen::Index j = k + 1;
      for (; j + kGroup <= q; j += kGroup) {
        DotColumns(x.data(), m, &B(0, j), stride, &dots_(j));
      }
      for (; j < q; ++j) dots_(j) = x.dot(B.col(j));
    }
    {
      const double w = tau * (R_(k, k + 1) + dots_(k + 1));
      R_(k, k + 1) -= w;
      B.col(k + 1) -= w * x;
    }
    double tau_next = 0.0;
    const bool next_reflects = reflection(k + 1, &tau_next);
    const double* x_next = next_reflects ? &B(0, k + 1) : nullptr;
    Eigen::Index j = k + 2;
    for (; j + kGroup <= q; j += kGroup) {
      ReflectColumns(x.data(), m, tau, x_next, &B(0, j), stride,
                         &R_(k, j), R_.outerStride(), &dots_(j));
    }
    for (; j < q; ++j) {
      Column c(B.col(j).data(), m);
      const double w = tau * (R_(k, j) + dots_(j));
      R_(k, j) -= w;
      c -= w * x;
      if (next_reflects) dots_(j) = Column(B.col(k + 1).data(), m).dot(c);
    }
    tau = tau_next;
    reflects = next_reflects;
    dots_known = next_reflects;
  }
}

LeastSquaresSolution StreamingLeastSquares::Solve(double rank_tolerance) const {
  LeastSquaresSolution s;
  s.num_rows = rows_;
  if (!finite_) {
    s.termination_type = TerminationType::kNonFinite;
    s.message = "the rows contain non-finite values";
    return s;
  }
  const Eigen::MatrixXd R = R_.topLeftCorner(P_, P_);
  const Eigen::VectorXd z = R_.topRightCorner(P_, 1);
  s.residual_sum_of_squares = R_(P_, P_) * R_(P_, P_);
  // Column norms of A are those of R (Q is orthogonal).
  Eigen::VectorXd norms = R.colwise().norm();
  Eigen::MatrixXd Rs = R;
  for (int j = 0; j < P_; ++j) {
    if (norms(j) > 0) Rs.col(j) /= norms(j);
  }
  // Divide and conquer (JacobiSVD took minutes at a few thousand
  // unknowns), singular values only: V is needed only without full rank.
  const Eigen::VectorXd sv = SingularValues(Rs);
  s.singular_values = sv;
  s.condition_number = sv(P_ - 1) > 0 ? sv(0) / sv(P_ - 1)
                                      : std::numeric_limits<double>::infinity();
  if (rows_ < P_ || !(sv(P_ - 1) > rank_tolerance * sv(0))) {
    s.termination_type = TerminationType::kRankDeficient;
    const DenseSvd svd = ComputeSvd(Rs, SvdVectors::kFullV);
    // The null directions of the scaled A; an unknown with a share above
    // 1 % of a null vector's weight is not determined.
    for (int k = 0; k < P_; ++k) {
      if (sv(k) > rank_tolerance * sv(0) && rows_ >= P_) continue;
      const Eigen::VectorXd v = svd.V.col(k);
      for (int j = 0; j < P_; ++j) {
        if (v(j) * v(j) > 0.01 &&
            std::find(s.undetermined.begin(), s.undetermined.end(), j) ==
                s.undetermined.end()) {
          s.undetermined.push_back(j);
        }
      }
    }
    std::sort(s.undetermined.begin(), s.undetermined.end());
    s.message = internal::StrCat("rank deficient: ",
                                 s.undetermined.size(),
                                 " unknowns are not determined by the data");
    return s;
  }
  const auto U = R.triangularView<Eigen::Upper>();
  s.x = U.solve(z);
  const Eigen::MatrixXd R_inv = U.solve(Eigen::MatrixXd::Identity(P_, P_));
  s.inverse_normal_matrix = R_inv * R_inv.transpose();
  s.residual_variance =
      rows_ > P_ ? s.residual_sum_of_squares / static_cast<double>(rows_ - P_)
                 : 0.0;
  if (!s.x.allFinite()) {
    s.termination_type = TerminationType::kNonFinite;
    s.message = "the solution is not finite";
  } else {
    s.message = "converged";
  }
  return s;
}

void AddResidualSquares(const Eigen::VectorXd& residuals,
                        Eigen::VectorXd* squares_per_joint) {
  const Eigen::Index n = squares_per_joint->size();
  for (Eigen::Index i = 0; i < residuals.size(); ++i) {
    (*squares_per_joint)(i % n) += residuals(i) * residuals(i);
  }
}

ResidualFigures FiguresFromResidualSquares(
    const Eigen::VectorXd& squares_per_joint,
    double tau_squared,
    Eigen::Index samples) {
  ResidualFigures f;
  f.rms = (squares_per_joint /
           static_cast<double>(std::max<Eigen::Index>(1, samples)))
              .cwiseSqrt();
  f.relative_error =
      tau_squared > 0 ? std::sqrt(squares_per_joint.sum() / tau_squared) : 0.0;
  return f;
}

double CorrelatedResidualDof(double rows, double unknowns, double factor) {
  return std::max(1.0, rows - std::max(1.0, factor) * unknowns);
}

}  // namespace ident
