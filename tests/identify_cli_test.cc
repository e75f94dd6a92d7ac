// The `identify` executable on the shipped simulated logs, run for real.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ident/estimation/base_parameters.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/identification_report.h"
#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::ReadJson;

class ShippedLog : public ::testing::TestWithParam<std::string> {};

// Known-answer test: the shipped log's estimate against the shipped truth.
TEST_P(ShippedLog, IdentifiesWithinTheReportedUncertainty) {
  const std::string out = testing::UniqueTempPath("id_" + GetParam());
  const testing::ProgramRun r = testing::RunProgram(
      "identify", testing::DatasetPath(GetParam() + "/log.csv") + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("base parameters of"));
  ASSERT_TRUE(fs::exists(out + "/report.html"));
  const nlohmann::json report = ReadJson(out + "/report.json");
  for (const char* key : {"model",
                          "samples",
                          "method",
                          "num_standard_parameters",
                          "rank",
                          "condition_number",
                          "base_parameters",
                          "residual_rms",
                          "relative_error"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  EXPECT_EQ(report["method"], "wls");
  // The truth from the model the log was simulated with (its sidecar).
  const nlohmann::json sidecar =
      ReadJson(testing::DatasetPath(GetParam() + "/log.json"));
  const auto& truth = sidecar["true_parameters"];
  int within = 0, total = 0;
  for (const double z : testing::ReportZ(report, truth)) {
    within += std::abs(z) < 3.5;
    ++total;
  }
  EXPECT_GE(within, total - 1) << within << " of " << total;
  // Residuals at the simulated noise level.
  const double sigma = sidecar["noise"]["torque_sigma"][0].get<double>();
  for (const auto& rms : report["residual_rms"]) {
    EXPECT_NEAR(rms.get<double>(), sigma, 0.1 * sigma);
  }
}

INSTANTIATE_TEST_SUITE_P(Datasets,
                         ShippedLog,
                         ::testing::Values("uarm2", "puma560", "panda"));

// A report folder that holds a folder named like one of identify's
// outputs (a user's notes in report.html/): refused, nothing of it lost;
// and the commit itself refuses to replace it (not only identify's check).
TEST(IdentifyCli, AFolderNamedLikeAnOutputIsNotReplaced) {
  namespace fs = std::filesystem;
  const fs::path out = testing::UniqueTempPath("user_folder");
  fs::create_directories(out / "report.html");
  std::ofstream(out / "report.html" / "notes.txt") << "mine\n";
  const testing::ProgramRun r = testing::RunProgram(
      "identify", testing::DatasetPath("puma560/log.csv") + " -o " +
                      out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("report.html: expected a regular file or a "
                               "new path to write, got a directory"));
  EXPECT_EQ(testing::FileContents((out / "report.html" / "notes.txt").string()),
            "mine\n");
  {
    OutputFolder folder(out.string());
    folder.Write("report.html", "<html/>");
    EXPECT_THROW(CommitTogether({}, &folder), InputError);
  }
  EXPECT_EQ(testing::FileContents((out / "report.html" / "notes.txt").string()),
            "mine\n");
  fs::remove_all(out);
}

// Outputs named through symbolic links are written where the links point:
// a report folder's link and a file's link both stay links, and their
// targets get the new outputs (a rename onto the link would replace it and
// leave the target's old report).
TEST(IdentifyCli, OutputsThroughSymbolicLinksReachTheirTargets) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::UniqueTempPath("output_links");
  fs::create_directories(dir / "reports" / "run1");
  std::ofstream(dir / "reports" / "run1" / "report.json") << "old\n";
  std::ofstream(dir / "model_target.yaml") << "old\n";
  fs::create_directory_symlink("reports/run1", dir / "latest");
  fs::create_symlink("model_target.yaml", dir / "model.yaml");
  const testing::ProgramRun r = testing::RunProgram(
      "identify", testing::DatasetPath("puma560/log.csv") + " -o " +
                      (dir / "latest").string() + " --export-model " +
                      (dir / "model.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "latest"));
  EXPECT_TRUE(fs::is_symlink(dir / "model.yaml"));
  EXPECT_NE(testing::FileContents(
                (dir / "reports" / "run1" / "report.json").string()),
            "old\n");
  EXPECT_THAT(testing::FileContents((dir / "model_target.yaml").string()),
              HasSubstr("parameters:\n  links:"));
  fs::remove_all(dir);
}

TEST(IdentifyCli, JsonOnStdoutAndValidation) {
  const std::string out = testing::UniqueTempPath("id_json");
  const testing::ProgramRun r = testing::RunProgram(
      "identify",
      testing::DatasetPath("uarm2/log.csv") + " --method ols --json -o " + out +
          " --validate " + testing::DatasetPath("uarm2/log.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "ols");
  EXPECT_TRUE(j.contains("validation"));
}

TEST(IdentifyCli, ALogThatDoesNotExciteNamesTheParametersAndWritesNothing) {
  const RobotModel model = testing::LoadDataset("uarm2");
  JointLog trajectory = testing::FourierTrajectory(model, 10.0, 100.0, 5, 11);
  trajectory.q.col(2).setConstant(0.2);  // joint 3 never moves
  trajectory.qd.col(2).setZero();
  trajectory.qdd.col(2).setZero();
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, SimulationOptions{}, {});
  const std::string log = testing::UniqueTempPath("still.csv");
  WriteLogCsv(log, sim.log);
  const std::string out = testing::UniqueTempPath("id_still");
  const testing::ProgramRun r = testing::RunProgram(
      "identify",
      log + " --model " + testing::DatasetPath("uarm2/model.yaml") + " -o " +
          out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              HasSubstr("does not excite the robot enough to determine"));
  EXPECT_THAT(r.err, HasSubstr("Ia3"));
  EXPECT_FALSE(fs::exists(out + "/report.json"));
}

// The UArm II log has plain Coulomb friction: a Stribeck curve's speed and
// shape are not determined by it, the fit runs into its iteration limit, and
// identify must say so rather than report the point it stopped at as an
// estimate. Its residuals are still those of the point reached.
TEST(IdentifyCli, AStribeckFitWithoutABreakawayIsReportedAsNotConverged) {
  const std::string out = testing::UniqueTempPath("id_stribeck");
  const testing::ProgramRun r = testing::RunProgram(
      "identify",
      testing::DatasetPath("uarm2/log.csv") + " --friction stribeck -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("friction (stribeck): relative error"));
  EXPECT_THAT(r.out, HasSubstr("DID NOT CONVERGE"));
  const nlohmann::json report = ReadJson(out + "/report.json");
  EXPECT_FALSE(report["friction"]["converged"].get<bool>());
  const double stopped = report["friction"]["relative_error"];
  EXPECT_GT(stopped, 0.0);
  EXPECT_LE(stopped, 1.01 * report["relative_error"].get<double>());
}

TEST(IdentifyCli, MissingModelIsNamed) {
  const std::string log = testing::UniqueTempPath("orphan.csv");
  std::ofstream(log) << "t,q1,tau1\n0,0,0\n";
  const testing::ProgramRun r = testing::RunProgram("identify", log);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("expected a model (--model, model.yaml beside"));
}

TEST(IdentifyCli, BadUsageExitsTwo) {
  EXPECT_EQ(testing::RunProgram("identify", "").exit_code, 2);
  EXPECT_EQ(
      testing::RunProgram(
          "identify", testing::DatasetPath("uarm2/log.csv") + " --method lasso")
          .exit_code,
      2);
}

}  // namespace
}  // namespace ident

namespace ident {
namespace {

// --export-model: the identified model YAML loads back, every link valid,
// and gives the torques of the consistent parameters in the report; the
// report gives the cost of consistency beside the unconstrained fit.
TEST(IdentifyCli, ExportsAPhysicallyConsistentModelThatLoadsBack) {
  const std::string out = testing::UniqueTempPath("consistent_out");
  const std::string exported = testing::UniqueTempPath("identified.yaml");
  const testing::ProgramRun run =
      testing::RunProgram("identify",
                          testing::DatasetPath("puma560/log.csv") + " -o " +
                              out + " --export-model " + exported);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // Trial steps the fit cannot evaluate stay quiet (Ceres would print each
  // residual block).
  EXPECT_EQ(run.err, "");
  std::ifstream in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& c = report["physically_consistent"];
  EXPECT_TRUE(c["all_links_valid"].get<bool>());
  const double consistent = c["relative_error"],
               free = report["relative_error"];
  EXPECT_LE(consistent, 1.01 * free);
  // The summary line says how the consistent fit went, and says it loudly
  // when it did not converge.
  EXPECT_THAT(run.out, HasSubstr("physically consistent: relative error"));
  EXPECT_THAT(run.out, Not(HasSubstr("DID NOT CONVERGE")));
  nlohmann::json stalled = report;
  stalled["physically_consistent"]["converged"] = false;
  stalled["physically_consistent"]["message"] = "iteration limit";
  EXPECT_THAT(IdentificationSummary(stalled),
              HasSubstr("DID NOT CONVERGE: iteration limit"));
  const RobotModel model = LoadRobotModel(exported);
  ASSERT_TRUE(model.parameters().has_value());
  const DynamicParameters& p = *model.parameters();
  for (int i = 0; i < model.num_joints(); ++i) {
    EXPECT_TRUE(
        IsPhysicallyValid(Eigen::Matrix<double, 10, 1>(p.links.col(i)), 1e-9));
    for (int k = 0; k < 10; ++k) {
      EXPECT_EQ(p.links(k, i), c["links"][i][k].get<double>());
    }
  }
  // Its base projection is the report's consistent base values.
  const BaseParameters base = ComputeBaseParameters(model);
  const Eigen::VectorXd beta = base.K * model.ToVector(p);
  for (int k = 0; k < base.rank; ++k) {
    EXPECT_NEAR(beta(k),
                c["base_values"][k].get<double>(),
                1e-12 * std::max(1.0, std::abs(beta(k))));
  }
}

}  // namespace
}  // namespace ident
