#include "ident/least_squares.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/avx2_clone.h"
#include "ident/dense_svd.h"
#include "ident/error.h"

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

// Four doubles (GCC and clang vector extensions), loaded and stored
// without alignment. Their arithmetic is lane by lane whatever the target:
// one AVX register where FoldRows runs its AVX2 clone, two SSE2 ones (or
// NEON) elsewhere, with the same results to the bit.
// (GCC warns that passing them by value changes the ABI without AVX; they
// never cross a call, the helpers are inlined. The warning comes at the end
// of the file, so it is off for all of it.)
#pragma GCC diagnostic ignored "-Wpsabi"
typedef double Quad __attribute__((vector_size(32)));
typedef double UnalignedQuad
    __attribute__((vector_size(32), aligned(8), may_alias));

inline Quad Load(const double* p) {
  return *reinterpret_cast<const UnalignedQuad*>(p);
}
inline void Store(double* p, Quad v) {
  *reinterpret_cast<UnalignedQuad*>(p) = v;
}
inline double Sum(Quad v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// The reflection I - tau [1; x][1; x]^T applied to four neighbouring
// columns of [R's row k; B]: the four dot products in one pass over x and
// the four updates in another, so that each value of x is loaded once per
// four columns. The L1 cache's load rate, not the arithmetic, bounds this
// kernel; one column at a time loads x twice for every two flops.
inline void ReflectFourColumns(const double* x,
                               Eigen::Index m,
                               double tau,
                               double* c,
                               Eigen::Index column_stride,
                               double* r,
                               Eigen::Index r_stride) {
  double* c0 = c;
  double* c1 = c + column_stride;
  double* c2 = c + 2 * column_stride;
  double* c3 = c + 3 * column_stride;
  Quad s0 = {0, 0, 0, 0}, s1 = s0, s2 = s0, s3 = s0;
  Eigen::Index i = 0;
  for (; i + 4 <= m; i += 4) {
    const Quad xi = Load(x + i);
    s0 += xi * Load(c0 + i);
    s1 += xi * Load(c1 + i);
    s2 += xi * Load(c2 + i);
    s3 += xi * Load(c3 + i);
  }
  const Eigen::Index whole = i;
  double d0 = Sum(s0), d1 = Sum(s1), d2 = Sum(s2), d3 = Sum(s3);
  for (; i < m; ++i) {
    d0 += x[i] * c0[i];
    d1 += x[i] * c1[i];
    d2 += x[i] * c2[i];
    d3 += x[i] * c3[i];
  }
  const double w0 = tau * (r[0] + d0), w1 = tau * (r[r_stride] + d1),
               w2 = tau * (r[2 * r_stride] + d2),
               w3 = tau * (r[3 * r_stride] + d3);
  r[0] -= w0;
  r[r_stride] -= w1;
  r[2 * r_stride] -= w2;
  r[3 * r_stride] -= w3;
  const Quad v0 = {w0, w0, w0, w0}, v1 = {w1, w1, w1, w1},
             v2 = {w2, w2, w2, w2}, v3 = {w3, w3, w3, w3};
  for (i = 0; i < whole; i += 4) {
    const Quad xi = Load(x + i);
    Store(c0 + i, Load(c0 + i) - v0 * xi);
    Store(c1 + i, Load(c1 + i) - v1 * xi);
    Store(c2 + i, Load(c2 + i) - v2 * xi);
    Store(c3 + i, Load(c3 + i) - v3 * xi);
  }
  for (; i < m; ++i) {
    c0[i] -= w0 * x[i];
    c1[i] -= w1 * x[i];
    c2[i] -= w2 * x[i];
    c3[i] -= w3 * x[i];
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

// Also compiled for AVX2, which takes the four-wide kernel in one register.
IDENT_ALSO_FOR_AVX2
void StreamingLeastSquares::FoldRows(Eigen::Ref<Eigen::MatrixXd> B,
                                     Eigen::Index represented_rows) {
  IDENT_DEMAND(B.cols() == P_ + 1);
  rows_ += represented_rows >= 0 ? represented_rows : B.rows();
  if (B.rows() == 0 || !finite_) return;
  if (!B.allFinite()) {
    finite_ = false;
    return;
  }
  // The QR of [R; B] with R upper triangular: reflection k mixes row k of
  // R with the rows of B only (R's rows below k are zero in column k), so
  // it costs 4 m (P+1-k) flops instead of touching all P+1+m rows. The
  // reflections follow Eigen's makeHouseholder convention, so R, signs
  // included, is that of a HouseholderQR of the stacked matrix. Each is
  // applied column by column, a dot product and an update of the same m
  // values: with m of tens, B stays in the L1 cache (a compact-WY blocked
  // form measured no faster at these sizes).
  const Eigen::Index q = P_ + 1, m = B.rows();
  using Column = Eigen::Map<Eigen::VectorXd>;
  for (Eigen::Index k = 0; k < q; ++k) {
    Column x(B.col(k).data(), m);
    const double tail = x.squaredNorm();
    if (tail <= std::numeric_limits<double>::min()) continue;
    const double alpha = R_(k, k);
    double beta = std::sqrt(alpha * alpha + tail);
    if (alpha >= 0) beta = -beta;
    const double tau = (beta - alpha) / beta;
    x /= alpha - beta;
    R_(k, k) = beta;
    Eigen::Index j = k + 1;
    for (; j + 4 <= q; j += 4) {
      ReflectFourColumns(x.data(), m, tau, &B(0, j), B.outerStride(),
                         &R_(k, j), R_.outerStride());
    }
    for (; j < q; ++j) {
      Column c(B.col(j).data(), m);
      const double w = tau * (R_(k, j) + x.dot(c));
      R_(k, j) -= w;
      c -= w * x;
    }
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

}  // namespace ident
