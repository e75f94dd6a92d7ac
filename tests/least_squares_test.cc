#include "ident/estimation/least_squares.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

Eigen::MatrixXd RandomMatrix(Eigen::Index rows,
                             Eigen::Index cols,
                             std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(rows, cols);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = normal(*rng);
  return A;
}

class StreamingBlocks : public ::testing::TestWithParam<int> {};

// Manufactured solution (Ceres dense_cholesky_test): b = A x exactly.
TEST_P(StreamingBlocks, RecoversAManufacturedSolution) {
  std::mt19937 rng(70);
  const Eigen::MatrixXd A = RandomMatrix(2000, 40, &rng);
  const Eigen::VectorXd x = RandomMatrix(40, 1, &rng);
  const Eigen::VectorXd b = A * x;
  StreamingLeastSquares ls(40);
  for (Eigen::Index r = 0; r < A.rows(); r += GetParam()) {
    const Eigen::Index m = std::min<Eigen::Index>(GetParam(), A.rows() - r);
    ls.AddRows(A.middleRows(r, m), b.segment(r, m));
  }
  const LeastSquaresSolution s = ls.Solve();
  ASSERT_EQ(s.termination_type, TerminationType::kConverged);
  // Relative error within a few eps times the condition number (~3 here).
  EXPECT_LE((s.x - x).norm() / x.norm(),
            100 * std::numeric_limits<double>::epsilon());
  EXPECT_LT(s.residual_sum_of_squares, 1e-20);
}

INSTANTIATE_TEST_SUITE_P(BlockSizes,
                         StreamingBlocks,
                         ::testing::Values(1, 7, 100, 2000));

// The factor folded a few rows at a time is the R of one Householder QR
// of all the rows, up to the signs of its rows, including columns that are
// zero in some blocks (no reflection there) and blocks of fewer rows than
// unknowns.
TEST(StreamingLeastSquares, FoldedFactorIsTheQrOfAllTheRows) {
  std::mt19937 rng(71);
  Eigen::MatrixXd A = RandomMatrix(500, 25, &rng);
  A.block(0, 3, 200, 1).setZero();
  A.block(100, 20, 300, 5).setZero();
  const Eigen::VectorXd b = RandomMatrix(500, 1, &rng);
  Eigen::MatrixXd Ab(500, 26);
  Ab << A, b;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Ab);
  const Eigen::MatrixXd expected =
      qr.matrixQR().topRows(26).triangularView<Eigen::Upper>();
  for (const Eigen::Index step : {1, 10, 64, 500}) {
    StreamingLeastSquares ls(25);
    for (Eigen::Index r = 0; r < 500; r += step) {
      Eigen::MatrixXd rows =
          Ab.middleRows(r, std::min<Eigen::Index>(step, 500 - r));
      ls.FoldRows(rows);
    }
    Eigen::MatrixXd R = ls.factor();
    for (int i = 0; i < 26; ++i) {
      if ((R(i, i) < 0) != (expected(i, i) < 0)) R.row(i) *= -1.0;
    }
    EXPECT_TRUE(MatricesNear(R, expected, 1e-13)) << step << " rows at a time";
    EXPECT_EQ(ls.num_rows(), 500);
  }
}

TEST(StreamingLeastSquares, MatchesInMemoryQrOnNoisyData) {
  std::mt19937 rng(71);
  Eigen::MatrixXd A = RandomMatrix(5000, 30, &rng);
  // Badly scaled columns, as physical parameters are.
  for (int j = 0; j < 30; ++j) A.col(j) *= std::pow(10.0, (j % 7) - 3);
  const Eigen::VectorXd b = RandomMatrix(5000, 1, &rng);
  StreamingLeastSquares ls(30);
  for (Eigen::Index r = 0; r < 5000; r += 512) {
    const Eigen::Index m = std::min<Eigen::Index>(512, 5000 - r);
    ls.AddRows(A.middleRows(r, m), b.segment(r, m));
  }
  const LeastSquaresSolution s = ls.Solve();
  const Eigen::VectorXd x_ref = A.colPivHouseholderQr().solve(b);
  EXPECT_TRUE(MatricesNear(s.x, x_ref, 1e-10));
  EXPECT_NEAR(s.residual_sum_of_squares, (A * x_ref - b).squaredNorm(), 1e-8);
  // (A^T A)^-1 from the SVD of A, an independent route.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
  const Eigen::MatrixXd V = svd.matrixV();
  const Eigen::VectorXd inv_s2 =
      svd.singularValues().array().square().inverse();
  const Eigen::MatrixXd reference = V * inv_s2.asDiagonal() * V.transpose();
  EXPECT_LT((s.inverse_normal_matrix - reference).norm() / reference.norm(),
            1e-10);
  EXPECT_NEAR(
      s.residual_variance, s.residual_sum_of_squares / (5000 - 30), 1e-15);
  EXPECT_LT(s.condition_number, 10.0);  // random columns once scaled
}

TEST(StreamingLeastSquares, RankDeficiencyNamesTheUndeterminedUnknowns) {
  std::mt19937 rng(72);
  Eigen::MatrixXd A = RandomMatrix(300, 6, &rng);
  A.col(4) = 2.0 * A.col(1) - A.col(2);  // 1, 2, 4 are tied
  A.col(5).setZero();                    // 5 is not seen at all
  StreamingLeastSquares ls(6);
  ls.AddRows(A, RandomMatrix(300, 1, &rng));
  const LeastSquaresSolution s = ls.Solve();
  EXPECT_EQ(s.termination_type, TerminationType::kRankDeficient);
  EXPECT_EQ(s.undetermined, (std::vector<int>{1, 2, 4, 5}));
  EXPECT_EQ(s.x.size(), 0);  // no numbers for an undetermined problem
}

TEST(StreamingLeastSquares, NonFiniteRowsAreReported) {
  StreamingLeastSquares ls(2);
  Eigen::MatrixXd A(1, 2);
  A << 1, std::numeric_limits<double>::quiet_NaN();
  ls.AddRows(A, Eigen::VectorXd::Ones(1));
  EXPECT_EQ(ls.Solve().termination_type, TerminationType::kNonFinite);
}

}  // namespace
}  // namespace ident
