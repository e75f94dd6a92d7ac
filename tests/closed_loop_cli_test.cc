// identify --method tls|iv|didim on a closed-loop log written by simulate,
// run for real.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "ident/estimation/base_parameters.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

class ClosedLoopCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::UniqueTempPath("closed_loop_cli");
    fs::create_directories(dir_);
    model_ = testing::DatasetPath("puma560/model.yaml");
    // A 1 kHz reference, a controller whose model is 10 % light, the log
    // every 5th cycle with noise on q and tau.
    ASSERT_EQ(testing::RunProgram("excite",
                                  model_ + " --random --seed 3 --period 10 "
                                           "--rate 1000 -o " + dir_ + "/ref.csv")
                  .exit_code,
              0);
    const RobotModel truth = LoadRobotModel(model_);
    const std::string yaml = testing::FileContents(model_);
    std::ofstream out(dir_ + "/nominal.yaml");
    out << yaml.substr(0, yaml.find("parameters:")) << "parameters:\n  links:\n";
    for (int i = 0; i < truth.num_joints(); ++i) {
      out << "    - [";
      for (int k = 0; k < 10; ++k) {
        out << (k ? ", " : "") << 0.9 * truth.parameters()->links(k, i);
      }
      out << "]\n";
    }
    // The drive parameters too: without its rotor inertias the default
    // PD gains (from the nominal M) would leave the wrist stuck.
    out << "  drive:\n";
    for (int i = 0; i < truth.num_joints(); ++i) {
      out << "    - [";
      for (int k = 0; k < 4; ++k) {
        out << (k ? ", " : "") << 0.9 * truth.parameters()->drive(k, i);
      }
      out << "]\n";
    }
    out.close();
    const testing::ProgramRun sim = testing::RunProgram(
        "simulate",
        model_ + " " + dir_ + "/ref.csv --closed-loop --nominal " + dir_ +
            "/nominal.yaml --substeps 1 --log-every 5 --q-noise 1e-4 "
            "--tau-noise 0.5 --positions-only -o " + dir_ + "/log.csv");
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
  }
  void TearDown() override { fs::remove_all(dir_); }

  testing::ProgramRun Identify(const std::string& method,
                               const std::string& extra) {
    return testing::RunProgram(
        "identify",
        dir_ + "/log.csv --model " + model_ + " --method " + method +
            " --cutoff 20 --margin 40 --min-speed 0.05 --json " + extra +
            " -o " + dir_ + "/out_" + method);
  }

  std::string dir_, model_;
};

TEST_F(ClosedLoopCli, IvAndDidimReportTheirIterationsAndLandWithinSigma) {
  const RobotModel model = LoadRobotModel(model_);
  const BaseParameters base = ComputeBaseParameters(model);
  const Eigen::VectorXd truth = base.K * model.ToVector(*model.parameters());
  for (const std::string method : {"iv", "didim"}) {
    const testing::ProgramRun r = Identify(
        method,
        "--reference " + dir_ + "/ref.csv --nominal " + dir_ + "/nominal.yaml");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["method"], method);
    EXPECT_TRUE(j["estimator"]["converged"].get<bool>())
        << j["estimator"]["message"];
    EXPECT_GE(j["estimator"]["iterations"].get<int>(), 1);
    int outside = 0;
    for (int k = 0; k < base.rank; ++k) {
      const nlohmann::json& b = j["base_parameters"][k];
      outside += std::abs(b["value"].get<double>() - truth(k)) >
                 4 * b["std"].get<double>();
    }
    EXPECT_LE(outside, 2) << method;
  }
}

// TLS runs without the controller, and on this log (rates derived from
// noisy positions) it is biased as docs/validation.md says, like OLS: its
// errors far exceed its sigma (measured: mean z^2 9.9, OLS 4.0), and it is
// its own estimate, not OLS's under another name.
TEST_F(ClosedLoopCli, TlsNeedsNoControllerAndIsBiasedOnDerivedRates) {
  const RobotModel model = LoadRobotModel(model_);
  const BaseParameters base = ComputeBaseParameters(model);
  const Eigen::VectorXd truth = base.K * model.ToVector(*model.parameters());
  std::map<std::string, Eigen::VectorXd> estimates;
  for (const std::string method : {"tls", "ols"}) {
    const testing::ProgramRun r = Identify(method, "");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["method"], method);
    double mean_z2 = 0;
    Eigen::VectorXd beta(base.rank);
    for (int k = 0; k < base.rank; ++k) {
      const nlohmann::json& b = j["base_parameters"][k];
      beta(k) = b["value"].get<double>();
      const double z = (beta(k) - truth(k)) / b["std"].get<double>();
      mean_z2 += z * z / base.rank;
    }
    EXPECT_GT(mean_z2, 3.0) << method;
    estimates[method] = beta;
  }
  EXPECT_GT((estimates["tls"] - estimates["ols"]).cwiseAbs().maxCoeff(),
            1e-6 * estimates["ols"].cwiseAbs().maxCoeff());
}

TEST_F(ClosedLoopCli, ControllerOptionsAreRefusedWhereTheyDoNothing) {
  EXPECT_EQ(Identify("iv", "").exit_code, 2);
  EXPECT_EQ(Identify("wls", "--reference " + dir_ + "/ref.csv").exit_code, 2);
  EXPECT_EQ(Identify("tls", "--kp 1,2,3,4,5,6").exit_code, 2);
}

}  // namespace
}  // namespace ident
