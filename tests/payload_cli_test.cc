// identify --payload and --known-payload-mass, simulate --payload and
// --torque-constants, run for real on the Panda.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ident/estimation/payload.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

using testing::ReadJson;

class PayloadCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::UniqueTempPath("payload_cli");
    fs::create_directories(dir_);
    model_ = testing::DatasetPath("panda/model.yaml");
    trajectory_ = testing::DatasetPath("panda/trajectory.csv");
    std::ofstream(dir_ + "/truth.yaml")
        << "payload:\n  mass: 2.5\n  com: [0.02, -0.03, 0.08]\n"
           "  inertia: [0.006, 0.0002, 0.007, -0.0003, 0.0001, 0.004]\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Simulate(const std::string& extra, const std::string& out) {
    const testing::ProgramRun r = testing::RunProgram(
        "simulate",
        model_ + " " + trajectory_ + " --tau-noise 0.2 " + extra + " -o " +
            dir_ + "/" + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  std::string dir_, model_, trajectory_;
};

TEST_F(PayloadCli, ExportsAPayloadThatLoadsBackAndComesBackWithinSigma) {
  Simulate("--seed 3 --payload " + dir_ + "/truth.yaml", "loaded.csv");
  const testing::ProgramRun r = testing::RunProgram(
      "identify",
      dir_ + "/loaded.csv --model " + model_ + " --payload --export-payload " +
          dir_ + "/found.yaml -o " + dir_ + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json report = ReadJson(dir_ + "/out/report.json");
  const nlohmann::json& p = report["payload"];
  EXPECT_EQ(report["task"], "payload");
  EXPECT_EQ(p["determined"].size(), 10u);
  EXPECT_NEAR(p["mass"].get<double>(), 2.5, 3 * p["mass_std"].get<double>());
  const double com[] = {0.02, -0.03, 0.08};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p["com"][k].get<double>(),
                com[k],
                3 * p["com_std"][k].get<double>());
  }
  EXPECT_TRUE(report["consistent_payload"]["physically_valid"].get<bool>());
  // The export reads back as the consistent payload.
  const Vector10d found = LoadPayloadFile(dir_ + "/found.yaml");
  EXPECT_NEAR(found(0),
              report["consistent_payload"]["mass"].get<double>(),
              1e-12);
  EXPECT_TRUE(fs::exists(dir_ + "/out/report.html"));
}

TEST_F(PayloadCli, TwoLogsCancelAWrongRobotModel) {
  Simulate("--seed 3 --payload " + dir_ + "/truth.yaml", "loaded.csv");
  Simulate("--seed 4", "unloaded.csv");
  // The robot's model 10 % heavy.
  const std::string yaml = testing::FileContents(model_);
  const std::string wrong = dir_ + "/wrong.yaml";
  {
    const RobotModel truth = LoadRobotModel(model_);
    std::ofstream out(wrong);
    // Keep the kinematics, scale every parameter (list form).
    out << yaml.substr(0, yaml.find("parameters:")) << "parameters:\n  links:\n";
    for (int i = 0; i < truth.num_joints(); ++i) {
      out << "    - [";
      for (int k = 0; k < 10; ++k) {
        out << (k ? ", " : "") << 1.1 * truth.parameters()->links(k, i);
      }
      out << "]\n";
    }
    out << "  drive:\n";
    for (int i = 0; i < truth.num_joints(); ++i) {
      out << "    - [";
      for (int k = 0; k < 4; ++k) {
        out << (k ? ", " : "") << 1.1 * truth.parameters()->drive(k, i);
      }
      out << "]\n";
    }
  }
  auto mass_z = [&](const std::string& extra) {
    const testing::ProgramRun r = testing::RunProgram(
        "identify",
        dir_ + "/loaded.csv --model " + wrong + " --payload --json " + extra +
            " -o " + dir_ + "/out");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    return (j["payload"]["mass"].get<double>() - 2.5) /
           j["payload"]["mass_std"].get<double>();
  };
  EXPECT_LT(std::abs(mass_z("--unloaded " + dir_ + "/unloaded.csv")), 3.0);
  EXPECT_GT(std::abs(mass_z("")), 10.0);
}

TEST_F(PayloadCli, DriveGainsFromCurrentLogsWithAKnownMass) {
  const std::string k_true = "0.9,0.8,1.1,1.2,0.5,0.6,0.7";
  Simulate("--seed 5 --payload " + dir_ + "/truth.yaml --torque-constants " +
               k_true,
           "loaded.csv");
  Simulate("--seed 6 --torque-constants " + k_true, "unloaded.csv");
  // Nominal constants off by up to 30 %.
  const testing::ProgramRun r = testing::RunProgram(
      "identify",
      dir_ + "/loaded.csv --model " + model_ + " --unloaded " + dir_ +
          "/unloaded.csv --known-payload-mass 2.5 --current-columns i{i} "
          "--torque-constants 1,1,1,1,0.6,0.6,0.6 --json -o " + dir_ + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double truth[] = {0.9, 0.8, 1.1, 1.2, 0.5, 0.6, 0.7};
  for (int i = 0; i < 7; ++i) {
    const nlohmann::json& g = j["drive_gains"][i];
    EXPECT_NEAR(g["value"].get<double>(), truth[i], 3 * g["std"].get<double>())
        << "joint " << i + 1;
    EXPECT_NEAR(g["value"].get<double>(),
                g["scale"].get<double>() * g["nominal"].get<double>(),
                1e-12);
  }
}

}  // namespace
}  // namespace ident
