// The `robot` executable, run for real: exit codes, JSON keys, errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;

using RunResult = testing::ProgramRun;

RunResult RunRobot(const std::string& args) {
  return testing::RunProgram("robot", args);
}

// The harness itself: a program killed by a signal is not read as exit 0
// (WEXITSTATUS of a signalled status is 0).
TEST(Harness, ADeathBySignalIsNotAnExitCode) {
  const RunResult r = RunRobot("--help >/dev/null; kill -SEGV $$");
  EXPECT_TRUE(r.signaled);
  EXPECT_EQ(r.exit_code, 128 + SIGSEGV);
  const RunResult fine = RunRobot("--help");
  EXPECT_FALSE(fine.signaled);
  EXPECT_EQ(fine.exit_code, 0);
}

TEST(RobotCli, JsonHasTheDesignKeys) {
  const RunResult r =
      RunRobot(testing::DatasetPath("uarm2/model.yaml") +
               " --q 0.3,0.5,-0.4 --qd 0.1,0.2,0.3 --qdd 1,0,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"dh",
                          "transforms",
                          "T",
                          "jacobian",
                          "M",
                          "C",
                          "G",
                          "friction",
                          "tau",
                          "qdd",
                          "singular_values"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["transforms"].size(), 3u);
  EXPECT_EQ(j["jacobian"].size(), 6u);
  EXPECT_EQ(j["jacobian"][0].size(), 3u);
  // Forward dynamics of the inverse dynamics' tau gives back qdd.
  EXPECT_NEAR(j["qdd"][0].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["det_J"].get<double>(), 0.04 * std::sin(0.5), 1e-12);
  EXPECT_FALSE(j["singular"].get<bool>());
}

TEST(RobotCli, TextShowsTheLectureExercise) {
  const RunResult r =
      RunRobot(testing::DatasetPath("uarm2/model.yaml") + " --q 0,0,0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("DH table"));
  EXPECT_THAT(r.out, HasSubstr("H_2^3"));
  EXPECT_THAT(r.out, HasSubstr("M(q) qdd + C(q,qd) qd + F(qd) + G(q) = tau"));
  // Stretched out (q2 = 0) the planar arm is singular: det J = a1 a2 s2 = 0.
  EXPECT_THAT(r.out, HasSubstr("SINGULAR"));
}

TEST(RobotCli, BaseParametersAsJson) {
  const RunResult r =
      RunRobot(testing::DatasetPath("puma560/model.yaml") + " --base --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  // 36 inertial + 4 rotor inertias + 6 fv + 6 fc (the model's drive list).
  EXPECT_EQ(j["rank"].get<int>(), 52);
  EXPECT_EQ(j["num_standard_parameters"].get<int>(), 78);
  ASSERT_EQ(j["base_parameters"].size(), 52u);
  EXPECT_TRUE(j["base_parameters"][0].contains("combination"));
  EXPECT_TRUE(j["base_parameters"][0].contains("name"));
}

TEST(RobotCli, BadUsageExitsTwo) {
  EXPECT_EQ(RunRobot("").exit_code, 2);
  EXPECT_EQ(
      RunRobot(testing::DatasetPath("uarm2/model.yaml") + " --bogus").exit_code,
      2);
  EXPECT_EQ(RunRobot("/nonexistent.yaml").exit_code, 2);  // CLI::ExistingFile
}

TEST(RobotCli, BadInputExitsOneWithOneLine) {
  const RunResult wrong_size =
      RunRobot(testing::DatasetPath("uarm2/model.yaml") + " --q 1,2");
  EXPECT_EQ(wrong_size.exit_code, 1);
  EXPECT_EQ(wrong_size.err, "robot: error: --q: expected 3 values, got 2\n");
  EXPECT_TRUE(wrong_size.out.empty());

  const std::string bad = testing::UniqueTempPath("bad_model.yaml");
  std::ofstream(bad) << "name: x\ndh: standard\ngravity: [0, 0, -9.81]\n"
                        "joints:\n  - {type: helical, a: 0, alpha: 0, d: 0, "
                        "theta: 0}\n";
  const RunResult r = RunRobot(bad);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "robot: error: " + bad +
                ":5: joints[0].type: expected revolute or prismatic, "
                "got 'helical'\n");
}

TEST(RobotCli, HelpExitsZero) {
  const RunResult r = RunRobot("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--base"));
}

}  // namespace
}  // namespace ident

namespace ident {
namespace {

// Each kind of bad model file through the real executable: exit 1 and one
// stderr line naming the file and the field.
struct BadModelKind {
  const char* name;
  const char* extension;
  const char* text;
  const char* expected;  // after "<path>"
  const char* extra_args;
};

class RobotBadModel : public ::testing::TestWithParam<BadModelKind> {};

TEST_P(RobotBadModel, ExitsOneWithOneLineNamingFileAndField) {
  const BadModelKind& c = GetParam();
  const std::string path =
      testing::UniqueTempPath(std::string("kind_") + c.name + c.extension);
  std::ofstream(path) << c.text;
  const testing::ProgramRun r =
      testing::RunProgram("robot", path + " " + c.extra_args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("robot: error: " + path + c.expected, 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
}

INSTANTIATE_TEST_SUITE_P(
    Kinds,
    RobotBadModel,
    ::testing::Values(
        BadModelKind{"missing_field",
                     ".yaml",
                     "name: x\ndh: standard\ngravity: [0, 0, -9.81]\njoints:\n"
                     "  - {type: revolute, alpha: 0, d: 0, theta: 0}\n",
                     ":5: joints[0].a: expected a value, got none",
                     ""},
        BadModelKind{"unknown_joint_type",
                     ".yaml",
                     "name: x\ndh: standard\ngravity: [0, 0, -9.81]\njoints:\n"
                     "  - {type: ball, a: 0, alpha: 0, d: 0, theta: 0}\n",
                     ":5: joints[0].type: expected revolute or prismatic",
                     ""},
        BadModelKind{"wrong_length",
                     ".yaml",
                     "name: x\ndh: standard\ngravity: [0, -9.81]\njoints:\n"
                     "  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n",
                     ":3: gravity: expected a list of 3 numbers, got 2",
                     ""},
        BadModelKind{
            "non_finite",
            ".yaml",
            "name: x\ndh: standard\ngravity: [0, 0, -9.81]\njoints:\n"
            "  - {type: revolute, a: .nan, alpha: 0, d: 0, theta: 0}\n",
            ":5: joints[0].a: expected a finite number, got '.nan'",
            ""},
        BadModelKind{"negative_mass",
                     ".yaml",
                     "name: x\ndh: standard\ngravity: [0, 0, -9.81]\njoints:\n"
                     "  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n"
                     "parameters:\n  links:\n"
                     "    - {mass: -2, com: [0, 0, 0], inertia: [1, 0, 1, 0, "
                     "0, 1]}\n",
                     ":8: parameters.links[0]: expected a non-negative mass, "
                     "got -2",
                     ""},
        BadModelKind{"urdf_without_tip",
                     ".urdf",
                     "<robot name='r'><link name='base'/><link name='a'/>"
                     "<joint name='j' type='revolute'><parent link='base'/>"
                     "<child link='a'/><axis xyz='0 0 1'/><limit lower='-1' "
                     "upper='1' effort='1' velocity='1'/></joint></robot>",
                     ": tip link 'hand': expected a link of the URDF, got none",
                     "--tip hand"}),
    [](const ::testing::TestParamInfo<BadModelKind>& info) {
      return std::string(info.param.name);
    });

// A URDF written by others with branches (the UR5 of example-robot-data):
// the error lists the leaves, a misspelt tip gets the nearest names, robot
// prints the chain it took, and --tip works on excite, simulate and
// identify alike.
TEST(RobotCli, AChainOfABranchingUrdfIsChosenEverywhere) {
  const std::string urdf =
      std::string(IDENT_SHARED_DATA_DIR) +
      "/../robots/example-robot-data/robots/ur_description/urdf/"
      "ur5_robot.urdf";
  if (!std::filesystem::exists(urdf)) {
    GTEST_SKIP() << "../shared/robots is not beside this checkout";
  }
  const RunResult branched = RunRobot(urdf);
  EXPECT_EQ(branched.exit_code, 1);
  EXPECT_THAT(branched.err,
              HasSubstr("one of the leaves 'base', 'ee_link', 'tool0'"));
  EXPECT_THAT(RunRobot(urdf + " --tip tool").err,
              HasSubstr("nearest: 'tool0'"));
  const RunResult chosen = RunRobot(urdf + " --tip tool0");
  ASSERT_EQ(chosen.exit_code, 0) << chosen.err;
  EXPECT_THAT(chosen.out,
              HasSubstr("chain world -> tool0 (--root, --tip): "
                        "shoulder_pan_joint, shoulder_lift_joint, elbow_joint, "
                        "wrist_1_joint, wrist_2_joint, wrist_3_joint"));
  const std::string dir = testing::UniqueTempPath("ur5_tip");
  std::filesystem::create_directories(dir);
  // A URDF has no acceleration limits: excite names the joints and the way
  // to give them; a model YAML that names the URDF gives them by joint.
  const testing::ProgramRun bare = testing::RunProgram(
      "excite", urdf + " --tip tool0 --random -o " + dir + "/traj.csv");
  EXPECT_EQ(bare.exit_code, 1);
  EXPECT_THAT(bare.err, HasSubstr("expected an acceleration limit for every "
                                  "joint (a URDF has none), got none for "
                                  "'shoulder_pan_joint'"));
  std::ofstream(dir + "/ur5.yaml")
      << "name: ur5\nurdf: " << urdf << "\ngravity: [0, 0, -9.81]\n"
      << "limits:\n"
      << "  shoulder_pan_joint: {qdd: 4}\n  shoulder_lift_joint: {qdd: 4}\n"
      << "  elbow_joint: {qdd: 4}\n  wrist_1_joint: {qdd: 6, qd: 1.5}\n"
      << "  wrist_2_joint: {qdd: 6}\n  wrist_3_joint: {qdd: 6}\n";
  // Safe by default: a URDF's robot stands on its root link's plane, and
  // this random draw reaches 0.38 m below it.
  const testing::ProgramRun floored = testing::RunProgram(
      "excite", dir + "/ur5.yaml --tip tool0 --random --period 5 --rate 100 "
                "-o " + dir + "/traj.csv");
  EXPECT_EQ(floored.exit_code, 1);
  EXPECT_THAT(floored.err, HasSubstr("floor -0."));
  EXPECT_THAT(floored.err, HasSubstr("--no-floor"));
  // A design keeps the floor, and the JSON says where it came from.
  const testing::ProgramRun designed = testing::RunProgram(
      "excite", dir + "/ur5.yaml --tip tool0 --restarts 1 --iterations 20 "
                "--period 5 --rate 100 -o " + dir + "/designed.csv");
  ASSERT_EQ(designed.exit_code, 0) << designed.err;
  const nlohmann::json design = nlohmann::json::parse(
      testing::FileContents(dir + "/designed.json"));
  EXPECT_EQ(design["workspace"]["floor"].get<double>(), -0.01);
  EXPECT_EQ(design["workspace"]["first_link"].get<int>(), 2);
  EXPECT_THAT(design["workspace"]["floor_source"].get<std::string>(),
              HasSubstr("default: the mounting plane of the URDF's root link "
                        "'world'"));
  EXPECT_GE(design["margins_dense_grid"]["floor"].get<double>(), 0.0);
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", dir + "/ur5.yaml --tip tool0 --random --period 5 --rate 100 "
                "--acceleration-scale 0.5 --no-floor -o " + dir + "/traj.csv");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  EXPECT_THAT(excite.err, ::testing::Not(HasSubstr("inf")));
  const testing::ProgramRun simulate = testing::RunProgram(
      "simulate", urdf + " " + dir + "/traj.csv --tip tool0 --tau-noise 0.1 "
                  "-o " + dir + "/log.csv");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.err;
  const testing::ProgramRun identify = testing::RunProgram(
      "identify", dir + "/log.csv --model " + urdf + " --tip tool0 -o " + dir +
                      "/report");
  ASSERT_EQ(identify.exit_code, 0) << identify.err;
  EXPECT_THAT(identify.out, HasSubstr("identify: ur5, 501 samples"));
  std::filesystem::remove_all(dir);
}

// The pairs a planner never checks: from the robot's MoveIt SRDF, the
// model YAML's collision_exclude and --allow-pair, named by link; an
// unknown link gets the nearest names.
TEST(RobotCli, SrdfPairsAreLeftOutOfTheSelfCollisionCheck) {
  const std::string description =
      std::string(IDENT_SHARED_DATA_DIR) +
      "/../robots/example-robot-data/robots/ur_description";
  if (!std::filesystem::exists(description)) {
    GTEST_SKIP() << "../shared/robots is not beside this checkout";
  }
  const std::string dir = testing::UniqueTempPath("ur5_srdf");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/ur5.yaml")
      << "name: ur5\nurdf: " << description << "/urdf/ur5_robot.urdf\n"
      << "tip: tool0\ngravity: [0, 0, -9.81]\n"
      << "collision_exclude: [[forearm_link, wrist_3_link]]\nlimits:\n"
      << "  shoulder_pan_joint: {qdd: 5}\n  shoulder_lift_joint: {qdd: 5}\n"
      << "  elbow_joint: {qdd: 5}\n  wrist_1_joint: {qdd: 8}\n"
      << "  wrist_2_joint: {qdd: 8}\n  wrist_3_joint: {qdd: 8}\n";
  auto pairs_checked = [&](const std::string& extra) {
    const testing::ProgramRun run = testing::RunProgram(
        "excite", dir + "/ur5.yaml --self-collision --random --no-floor -o " +
                      dir + "/t.csv " + extra);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    const nlohmann::json j =
        nlohmann::json::parse(testing::FileContents(dir + "/t.json"));
    EXPECT_EQ(j["self_collision"]["link_pairs"].size(),
              j["self_collision"]["body_pairs"].size());
    std::set<std::pair<std::string, std::string>> names;
    for (const auto& p : j["self_collision"]["link_pairs"]) {
      names.insert({p[0].get<std::string>(), p[1].get<std::string>()});
    }
    return std::make_pair(names, run.err);
  };
  const auto [yaml_only, yaml_err] = pairs_checked("--no-srdf");
  EXPECT_THAT(yaml_err, HasSubstr("1 link pair left out"));
  EXPECT_EQ(yaml_only.count({"forearm_link", "wrist_3_link"}), 0u);
  const auto [with_srdf, srdf_err] =
      pairs_checked("--srdf " + description + "/srdf/ur5.srdf");
  EXPECT_LE(with_srdf.size(), yaml_only.size());
  EXPECT_EQ(with_srdf.count({"forearm_link", "wrist_3_link"}), 0u);
  EXPECT_EQ(with_srdf.count({"wrist_1_link", "wrist_3_link"}), 0u);  // SRDF
  // The SRDF of the description package is found beside its URDF.
  const auto [found, found_err] = pairs_checked("");
  EXPECT_EQ(found, with_srdf);
  EXPECT_THAT(found_err, HasSubstr("/srdf/ur5.srdf (found beside the URDF"));
  // A pair the check keeps, allowed by name: gone, and only it.
  ASSERT_FALSE(yaml_only.empty());
  const auto kept = *yaml_only.begin();
  const auto [allowed, allowed_err] =
      pairs_checked("--no-srdf --allow-pair " + kept.first + "," + kept.second);
  EXPECT_EQ(allowed.size(), yaml_only.size() - 1);
  EXPECT_EQ(allowed.count(kept), 0u);
  EXPECT_THAT(srdf_err, HasSubstr("link pairs left out of the self-collision "
                                  "check"));
  EXPECT_THAT(srdf_err, ::testing::Not(HasSubstr("bodies")));
  const testing::ProgramRun unknown = testing::RunProgram(
      "excite", dir + "/ur5.yaml --self-collision --random --no-floor "
                "--allow-pair forearm_lnk,wrist_3_link -o " + dir + "/t.csv");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("--allow-pair: link 'forearm_lnk': "
                                     "expected a link or joint of the model, "
                                     "got none by that name; nearest: "
                                     "'forearm_link'"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ident
