// A tree through the whole pipeline, as a user runs it on Baxter (from
// ../shared/robots): both arms and the head excited together with
// self-collision on (arm against arm, arm against torso), the log
// simulated with noise, identified by WLS; the errors against the URDF's
// inertias over their reported sigma.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;

const std::string kRobots = std::string(IDENT_SHARED_DATA_DIR) + "/../robots";
const std::string kBaxter =
    kRobots +
    "/example-robot-data/robots/baxter_description/urdf/baxter.urdf";

const std::vector<std::string>& ArmAndHeadJoints() {
  static const std::vector<std::string> names = {
      "head_pan", "left_s0",  "left_s1",  "left_e0",  "left_e1",
      "left_w0",  "left_w1",  "left_w2",  "right_s0", "right_s1",
      "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"};
  return names;
}

class BaxterPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kBaxter)) return;
    dir_ = new std::string(testing::UniqueTempPath("baxter_tree"));
    std::filesystem::create_directories(*dir_);
    // The URDF has no acceleration limits: the model YAML gives them.
    std::ofstream yaml(*dir_ + "/baxter.yaml");
    yaml << "name: baxter\nurdf: " << kBaxter << "\n"
         << "joints: [head_pan, 'left_*', 'right_*']\n"
         << "gravity: [0, 0, -9.81]\nlimits:\n";
    for (const std::string& j : ArmAndHeadJoints()) {
      yaml << "  " << j << ": {qdd: 3}\n";
    }
    yaml.close();
    excite_ = new testing::ProgramRun(testing::RunProgram(
        "excite", *dir_ + "/baxter.yaml --package-path " + kRobots +
                      " --self-collision --period 8 --restarts 1 "
                      "--iterations 40 -o " + *dir_ + "/traj.csv"));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete excite_;
  }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << "../shared/robots is not beside this checkout";
    ASSERT_EQ(excite_->exit_code, 0) << excite_->err;
  }
  static std::string* dir_;
  static testing::ProgramRun* excite_;
};
std::string* BaxterPipeline::dir_ = nullptr;
testing::ProgramRun* BaxterPipeline::excite_ = nullptr;

TEST_F(BaxterPipeline, ExcitationKeepsTheArmsApartAndOffTheTorso) {
  const nlohmann::json traj = testing::ReadJson(*dir_ + "/traj.json");
  const nlohmann::json& sc = traj["self_collision"];
  // Pairs by link name, the torso being the base; bodies jointed to each
  // other (the torso and the shoulders) are never pairs.
  int arm_against_arm = 0, arm_against_torso = 0;
  for (const auto& pair : sc["link_pairs"]) {
    const std::string a = pair[0], b = pair[1];
    arm_against_arm += a.rfind("left_", 0) == 0 && b.rfind("right_", 0) == 0;
    arm_against_torso += a == "base" && (b.rfind("left_", 0) == 0 ||
                                         b.rfind("right_", 0) == 0);
  }
  EXPECT_GT(arm_against_arm, 0) << sc.dump();
  EXPECT_GT(arm_against_torso, 0) << sc.dump();
  EXPECT_GT(traj["margins_dense_grid"]["self_collision"].get<double>(), 0.0);
  EXPECT_GT(traj["margins_dense_grid"]["floor"].get<double>(), 0.0);
}

TEST_F(BaxterPipeline, WlsErrorsMatchTheirSigma) {
  ModelLoadOptions options;
  options.joints = "head_pan,left_*,right_*";
  const RobotModel baxter = LoadRobotModel(kBaxter, options);
  nlohmann::json truth;
  const std::vector<std::string> names = baxter.ParameterNames();
  const Eigen::VectorXd pi = baxter.ToVector(*baxter.parameters());
  for (size_t k = 0; k < names.size(); ++k) truth[names[k]] = pi(k);

  std::vector<double> per_seed;
  for (int seed = 1; seed <= 10; ++seed) {
    const std::string log = *dir_ + "/log" + std::to_string(seed) + ".csv";
    const testing::ProgramRun sim = testing::RunProgram(
        "simulate", *dir_ + "/baxter.yaml " + *dir_ + "/traj.csv -o " + log +
                        " --tau-noise 0.3 --seed " + std::to_string(seed));
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    const std::string out = *dir_ + "/out" + std::to_string(seed);
    const testing::ProgramRun id = testing::RunProgram(
        "identify", log + " --model " + *dir_ + "/baxter.yaml --method wls -o " +
                        out);
    ASSERT_EQ(id.exit_code, 0) << id.err;
    const nlohmann::json report = testing::ReadJson(out + "/report.json");
    EXPECT_EQ(report["rank"], 102);
    EXPECT_EQ(report["num_standard_parameters"], 165);
    const std::vector<double> z = testing::ReportZ(report, truth);
    double mean_z2 = 0.0;
    for (const double v : z) mean_z2 += v * v / z.size();
    per_seed.push_back(mean_z2);
  }
  const testing::MeanZSquared test = testing::TestMeanZSquared(per_seed);
  std::printf("Baxter tree, 10 seeds, WLS: mean z^2 %.3f +- %.3f\n", test.mean,
              test.standard_error);
  EXPECT_TRUE(test.Holds()) << test.mean << " +- " << test.standard_error;
}

// The same log with its columns named by joint (q_left_s0, tau_right_w2)
// and in another order: the same estimate.
TEST_F(BaxterPipeline, ALogWithColumnsByJointNameGivesTheSameEstimate) {
  const std::string log = *dir_ + "/by_number.csv";
  ASSERT_EQ(testing::RunProgram("simulate", *dir_ + "/baxter.yaml " + *dir_ +
                                                "/traj.csv -o " + log +
                                                " --tau-noise 0.3 --seed 3")
                .exit_code,
            0);
  // Rename q7 -> q_left_w1 and so on, and reverse the columns.
  std::ifstream in(log);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  for (std::string& name : rows[0]) {
    for (const std::string prefix : {"qdd", "qd", "q", "tau"}) {
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string number = name.substr(prefix.size());
      if (number.empty() ||
          number.find_first_not_of("0123456789") != std::string::npos) {
        continue;
      }
      name = prefix + "_" + ArmAndHeadJoints()[std::stoi(number) - 1];
      break;
    }
  }
  const std::string renamed = *dir_ + "/by_name.csv";
  std::ofstream out(renamed);
  for (const auto& cells : rows) {
    for (size_t c = cells.size(); c-- > 0;) {
      out << cells[c] << (c == 0 ? "\n" : ",");
    }
  }
  out.close();
  ASSERT_NE(testing::FileContents(renamed).find("tau_right_w2"), std::string::npos);
  nlohmann::json estimates[2];
  for (int k = 0; k < 2; ++k) {
    const std::string dir = *dir_ + (k ? "/by_name_out" : "/by_number_out");
    const testing::ProgramRun id = testing::RunProgram(
        "identify", (k ? renamed : log) + " --model " + *dir_ +
                        "/baxter.yaml -o " + dir);
    ASSERT_EQ(id.exit_code, 0) << id.err;
    estimates[k] = testing::ReadJson(dir + "/report.json")["base_parameters"];
  }
  ASSERT_EQ(estimates[0].size(), estimates[1].size());
  for (size_t b = 0; b < estimates[0].size(); ++b) {
    EXPECT_DOUBLE_EQ(estimates[0][b]["value"].get<double>(),
                     estimates[1][b]["value"].get<double>());
  }
}

// A payload on one gripper (--payload-link left_gripper, a link fixed in
// left_w2's body): simulated as part of the truth, identified in that
// link's frame; its mass and centre of mass against their sigma.
TEST_F(BaxterPipeline, APayloadOnOneGripperIsFoundWithinItsSigma) {
  const std::string payload = *dir_ + "/payload.yaml";
  std::ofstream(payload) << "payload:\n  frame: left_gripper\n  mass: 1.5\n"
                            "  com: [0.02, -0.01, 0.05]\n"
                            "  inertia: [0.004, 0, 0.005, 0, 0, 0.003]\n";
  const double truth[4] = {1.5, 0.02, -0.01, 0.05};
  std::vector<double> per_seed;
  for (int seed = 1; seed <= 8; ++seed) {
    const std::string log = *dir_ + "/loaded" + std::to_string(seed) + ".csv";
    const testing::ProgramRun sim = testing::RunProgram(
        "simulate", *dir_ + "/baxter.yaml " + *dir_ + "/traj.csv -o " + log +
                        " --payload " + payload +
                        " --payload-link left_gripper --tau-noise 0.3 --seed " +
                        std::to_string(seed));
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    const std::string out = *dir_ + "/payload_out" + std::to_string(seed);
    const testing::ProgramRun id = testing::RunProgram(
        "identify", log + " --model " + *dir_ +
                        "/baxter.yaml --payload --payload-link left_gripper -o " +
                        out);
    ASSERT_EQ(id.exit_code, 0) << id.err;
    const nlohmann::json report = testing::ReadJson(out + "/report.json");
    const nlohmann::json p = report["payload"];
    EXPECT_EQ(p["frame"], "the frame of link 'left_gripper' (--payload-link)");
    Eigen::VectorXd error(4), std(4);
    error(0) = p["mass"].get<double>() - truth[0];
    std(0) = p["mass_std"].get<double>();
    for (int k = 0; k < 3; ++k) {
      error(1 + k) = p["com"][k].get<double>() - truth[1 + k];
      std(1 + k) = p["com_std"][k].get<double>();
    }
    per_seed.push_back(testing::SeedZSquared(error, std));
  }
  const testing::MeanZSquared test = testing::TestMeanZSquared(per_seed);
  std::printf("Baxter payload on left_gripper, 8 seeds: mean z^2 %.3f +- %.3f\n",
              test.mean, test.standard_error);
  EXPECT_TRUE(test.Holds()) << test.mean << " +- " << test.standard_error;
}

// A log that records one arm only: the other's columns are missing, and
// the error names the first of them.
TEST_F(BaxterPipeline, ALogWithoutOneArmsJointsIsRefused) {
  std::ifstream in(*dir_ + "/traj.csv");
  std::string header;
  std::getline(in, header);
  const std::string log = *dir_ + "/left_only.csv";
  std::ofstream out(log);
  out << "t";
  for (int i = 1; i <= 8; ++i) out << ",q" << i << ",tau" << i;
  out << "\n0";
  for (int i = 1; i <= 8; ++i) out << ",0,0";
  out << "\n";
  out.close();
  const testing::ProgramRun id = testing::RunProgram(
      "identify", log + " --model " + *dir_ + "/baxter.yaml -o " + *dir_ +
                      "/left_only_out");
  EXPECT_EQ(id.exit_code, 1);
  EXPECT_THAT(id.err, HasSubstr("expected column 'q9' (joint 9 of 15, "
                                "'right_s0'), got none by that name"));
  EXPECT_FALSE(std::filesystem::exists(*dir_ + "/left_only_out/report.json"));
}

}  // namespace
}  // namespace ident
