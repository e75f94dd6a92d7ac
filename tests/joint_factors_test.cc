#include "ident/estimation/internal/joint_factors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "tests/test_support.h"

namespace ident {
namespace internal {
namespace {

// The models as shipped and with every drive column on (rotor inertia and
// friction put values in the joint's own row only).
std::vector<RobotModel> ModelsToPack() {
  std::vector<RobotModel> models;
  for (const std::string& name : testing::ShippedModels()) {
    models.push_back(testing::LoadDataset(name));
    models.push_back(
        testing::WithDrive(models.back(), {true, true, true, true}));
  }
  return models;
}

// States other than the three ActiveColumns finds its columns from.
JointLog RandomLog(const RobotModel& model, int samples, std::uint32_t seed) {
  JointLog log;
  RandomStates(model, samples, seed, &log.q, &log.qd, &log.qdd);
  log.t = Eigen::VectorXd::LinSpaced(samples, 0.0, samples - 1.0);
  log.tau = Eigen::MatrixXd::Random(samples, model.num_joints());
  log.has_velocity = log.has_acceleration = log.has_torque = true;
  return log;
}

TEST(PackedRows, UnpackToTheBaseRowsExactly) {
  for (const RobotModel& model : ModelsToPack()) {
    SCOPED_TRACE(model.name());
    const BaseParameters base = ComputeBaseParameters(model);
    const PackedRows layout(base, ActiveColumns(model, base));
    const int n = model.num_joints();
    ASSERT_LT(layout.width(), n * base.rank + n);
    const JointLog log = RandomLog(model, 200, 777);
    SampleRegressor regressor(model, base);
    RowBlock expected(n, base.rank), unpacked(n, base.rank);
    Eigen::VectorXd expected_tau(n), unpacked_tau(n);
    Eigen::VectorXd packed(layout.width());
    double worst = 0.0;
    for (Eigen::Index s = 0; s < log.num_samples(); ++s) {
      regressor.WriteBaseRows(log, s, 0, &expected, &expected_tau);
      layout.Pack(regressor.Compute(log, s), log, s, packed.data());
      unpacked.setConstant(1.0);
      layout.Unpack(packed.data(), 0, &unpacked, &unpacked_tau);
      ASSERT_EQ(unpacked_tau, expected_tau) << "sample " << s;
      for (int j = 0; j < n; ++j) {
        const double scale = expected.row(j).cwiseAbs().maxCoeff();
        for (int k = 0; k < base.rank; ++k) {
          if (unpacked(j, k) == 0.0) {
            worst = std::max(worst, std::abs(expected(j, k)) / scale);
          } else {
            ASSERT_EQ(unpacked(j, k), expected(j, k)) << "sample " << s;
          }
        }
      }
    }
    // Not packed: zero, or the square of a DH twist's round-off (cos of
    // pi/2 is 6e-17), 9e-32 of the row for the Panda.
    EXPECT_LT(worst, 1e-28);
  }
}

TEST(PackedRows, FoldLikeTheRowsTheyPack) {
  const RobotModel model = testing::LoadDataset("panda");
  const BaseParameters base = ComputeBaseParameters(model);
  JointFactors from_rows(base, ActiveColumns(model, base));
  JointFactors from_packed = from_rows;
  const PackedRows& layout = from_packed.layout();
  const int n = model.num_joints();
  // More samples than a chunk, and not a multiple of one.
  const JointLog log = RandomLog(model, 300, 31);
  const Eigen::Index N = log.num_samples();
  SampleRegressor regressor(model, base);
  RowBlock A(N * n, base.rank), packed(N, layout.width());
  Eigen::VectorXd b(N * n);
  for (Eigen::Index s = 0; s < N; ++s) {
    regressor.WriteBaseRows(log, s, s, &A, &b);
    layout.Pack(regressor.Compute(log, s), log, s, packed.row(s).data());
  }
  from_rows.Add(A, b);
  from_packed.AddPacked(packed);
  from_rows.Finish();
  from_packed.Finish();
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(base.rank, -1, 1);
  // The same values reach the same chunks: the same bits.
  EXPECT_EQ(from_packed.ResidualSquares(beta), from_rows.ResidualSquares(beta));
  EXPECT_EQ(from_packed.tau_squared(), from_rows.tau_squared());
  EXPECT_EQ(from_packed.samples(), N);
}

// The overflow check runs on each chunk of samples as it is gathered: the
// error names the first sample that overflows, wherever it is in its
// chunk, whichever joint's values it spoils, and in a later chunk too.
TEST(JointFactors, NamesTheFirstSampleWhoseRegressorOverflows) {
  const RobotModel model = testing::LoadDataset("panda");
  const BaseParameters base = ComputeBaseParameters(model);
  SampleRegressor regressor(model, base);
  for (const std::vector<Eigen::Index>& overflows :
       std::vector<std::vector<Eigen::Index>>{
           {40, 10}, {0}, {63, 64}, {130, 200}, {255}}) {
    JointLog log = RandomLog(model, 256, 5);
    for (const Eigen::Index s : overflows) {
      // The last joint's speed reaches only the last links' columns.
      log.qd(s, model.num_joints() - 1) = 1e200;
    }
    const Eigen::Index first =
        *std::min_element(overflows.begin(), overflows.end());
    JointFactors factors(base, ActiveColumns(model, base));
    EXPECT_THAT([&] { factors.AddSamples(log, &regressor); },
                ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(
                    "t = " + std::to_string(first) + " s: expected states "
                    "whose regressor is finite")));
  }
}

}  // namespace
}  // namespace internal
}  // namespace ident
