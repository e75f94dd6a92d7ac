// The `simulate` executable, run for real.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ident/logs/measurement_simulation.h"
#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A small trajectory CSV for the UArm II (t, q, qd, qdd).
std::string WriteTrajectory() {
  JointLog t;
  const int N = 200, n = 3;
  t.t.resize(N);
  t.q.resize(N, n);
  t.qd.resize(N, n);
  t.qdd.resize(N, n);
  t.has_velocity = t.has_acceleration = true;
  for (int k = 0; k < N; ++k) {
    t.t(k) = 0.01 * k;
    for (int i = 0; i < n; ++i) {
      const double w = 1.0 + i;
      t.q(k, i) = 0.5 * std::sin(w * t.t(k));
      t.qd(k, i) = 0.5 * w * std::cos(w * t.t(k));
      t.qdd(k, i) = -0.5 * w * w * std::sin(w * t.t(k));
    }
  }
  const std::string path = testing::UniqueTempPath("traj.csv");
  WriteLogCsv(path, t);
  return path;
}

// Files in a folder other than the given ones (e.g. temporaries left).
std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(SimulateCli, WritesTheLogAndItsSidecar) {
  const std::string dir = testing::UniqueTempPath("sim_ok");
  fs::create_directories(dir);
  const std::string traj = WriteTrajectory();
  const testing::ProgramRun r = testing::RunProgram(
      "simulate",
      testing::DatasetPath("uarm2/model.yaml") + " " + traj + " -o " + dir +
          "/log.csv --closed-loop --tau-noise 0.01 "
          "--q-noise 1e-4 --encoder-counts 4096 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Entries(dir), (std::vector<std::string>{"log.csv", "log.json"}));
  std::ifstream sidecar(dir + "/log.json");
  const nlohmann::json j = nlohmann::json::parse(sidecar);
  EXPECT_EQ(j["seed"].get<int>(), 3);
  EXPECT_EQ(j["samples"].get<int>(), 200);
  EXPECT_TRUE(j["simulation"]["closed_loop"].get<bool>());
  EXPECT_DOUBLE_EQ(j["true_parameters"]["m1"].get<double>(), 0.30);
  const JointLog log =
      ReadJointLog(dir + "/log.csv", testing::LoadDataset("uarm2"));
  EXPECT_EQ(log.num_samples(), 200);
}

TEST(SimulateCli, BadInputWritesNothing) {
  const std::string dir = testing::UniqueTempPath("sim_bad");
  fs::create_directories(dir);
  const std::string model = dir + "/no_parameters.yaml";
  std::ofstream(model)
      << "name: bare\ndh: standard\ngravity: [0, 0, -9.81]\n"
         "joints:\n"
         "  - {type: revolute, a: 0.2, alpha: 0, d: 0, theta: 0}\n"
         "  - {type: revolute, a: 0.2, alpha: 0, d: 0, theta: 0}\n"
         "  - {type: revolute, a: 0.2, alpha: 0, d: 0, theta: 0}\n";
  const testing::ProgramRun r = testing::RunProgram(
      "simulate", model + " " + WriteTrajectory() + " -o " + dir + "/log.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "simulate: error: " + model +
                ": parameters: expected the true parameters to "
                "simulate with, got none\n");
  EXPECT_EQ(Entries(dir), (std::vector<std::string>{"no_parameters.yaml"}));
}

TEST(SimulateCli, WrongModelForTheTrajectoryNamesTheColumn) {
  const std::string dir = testing::UniqueTempPath("sim_wrong");
  fs::create_directories(dir);
  const testing::ProgramRun r =
      testing::RunProgram("simulate",
                          testing::DatasetPath("planar2/model.yaml") + " " +
                              WriteTrajectory() + " -o " + dir + "/log.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              HasSubstr("column 'q3': expected 2 joints as in model "
                        "'planar2', got a column for joint 3"));
  EXPECT_TRUE(Entries(dir).empty());
}

TEST(SimulateCli, MissingOutputIsBadUsage) {
  EXPECT_EQ(testing::RunProgram("simulate",
                                testing::DatasetPath("uarm2/model.yaml") + " " +
                                    WriteTrajectory())
                .exit_code,
            2);
}

}  // namespace
}  // namespace ident

namespace ident {
namespace {

// Malformed trajectory files through the real executable: exit 1, one line
// on stderr naming the file, the line and the column, nothing written.
struct BadFileCase {
  const char* name;
  const char* text;
  const char* expected;
};

class SimulateBadTrajectory : public ::testing::TestWithParam<BadFileCase> {};

TEST_P(SimulateBadTrajectory, ExitsOneWithOneLine) {
  const BadFileCase& c = GetParam();
  const std::string dir = testing::UniqueTempPath(std::string("bad_") + c.name);
  std::filesystem::create_directories(dir);
  const std::string traj = dir + "/traj.csv";
  std::ofstream(traj) << c.text;
  const testing::ProgramRun r =
      testing::RunProgram("simulate",
                          testing::DatasetPath("planar2/model.yaml") + " " +
                              traj + " -o " + dir + "/log.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "simulate: error: " + traj + c.expected + "\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/log.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/log.json"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases,
    SimulateBadTrajectory,
    ::testing::Values(
        BadFileCase{"empty",
                    "",
                    ":1: expected a header row of column names, got an empty "
                    "file"},
        BadFileCase{"nan",
                    "t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n"
                    "0.1,0,0,nan,0,0,0\n",
                    ":3: column 'qd1': expected a finite number, got 'nan'"},
        BadFileCase{"time",
                    "t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n"
                    "0,0,0,0,0,0,0\n",
                    ":3: column 't': expected time to increase, got 0 after "
                    "0"},
        BadFileCase{"truncated",
                    "t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n"
                    "0.1,0,0",
                    ":3: truncated last line: expected 7 columns, got 3"},
        BadFileCase{"duplicate",
                    "t,q1,q2,q2\n0,0,0,0\n",
                    ":1: column 'q2': expected unique column names, got it "
                    "twice (columns 3 and 4)"}),
    [](const ::testing::TestParamInfo<BadFileCase>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace ident
