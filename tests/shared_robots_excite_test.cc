// Robot descriptions written by others (../shared/robots: the UR5, the
// Panda to its flange with its fingers held, the Kinova with DAE meshes),
// as a new user runs them: `excite --self-collision` with the default
// floor, the torque limits and the SRDF found beside the URDF designs a
// trajectory whose every constraint holds on the dense grid against the
// meshes' hulls, and the preview names the closest link pairs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/test_support.h"

namespace ident {
namespace {

struct SharedRobot {
  const char* name;
  const char* urdf;  // under ../shared/robots/example-robot-data/robots
  const char* tip;
  const char* qdd;   // the limits: block of the wrapper YAML
};

const SharedRobot kRobots[] = {
    {"ur5", "ur_description/urdf/ur5_robot.urdf", "tool0",
     "  shoulder_pan_joint: {qdd: 5}\n  shoulder_lift_joint: {qdd: 5}\n"
     "  elbow_joint: {qdd: 5}\n  wrist_1_joint: {qdd: 8}\n"
     "  wrist_2_joint: {qdd: 8}\n  wrist_3_joint: {qdd: 8}\n"},
    {"panda", "panda_description/urdf/panda.urdf", "panda_link8",
     "  panda_joint1: {qdd: 15}\n  panda_joint2: {qdd: 7.5}\n"
     "  panda_joint3: {qdd: 10}\n  panda_joint4: {qdd: 12.5}\n"
     "  panda_joint5: {qdd: 15}\n  panda_joint6: {qdd: 20}\n"
     "  panda_joint7: {qdd: 20}\n"},
    {"kinova", "kinova_description/robots/kinova.urdf",
     "j2s6s200_end_effector",
     "  j2s6s200_joint_1: {qdd: 2}\n  j2s6s200_joint_2: {qdd: 2}\n"
     "  j2s6s200_joint_3: {qdd: 2}\n  j2s6s200_joint_4: {qdd: 3}\n"
     "  j2s6s200_joint_5: {qdd: 3}\n  j2s6s200_joint_6: {qdd: 3}\n"},
};

class SharedRobotExcitation : public ::testing::TestWithParam<SharedRobot> {};

TEST_P(SharedRobotExcitation, DesignsWithFloorSelfCollisionAndTorques) {
  const SharedRobot& robot = GetParam();
  const std::string robots = std::string(IDENT_SHARED_DATA_DIR) +
                             "/../robots/example-robot-data/robots";
  if (!std::filesystem::exists(robots)) {
    GTEST_SKIP() << "../shared/robots is not beside this checkout";
  }
  const std::string dir = testing::UniqueTempPath(
      std::string("shared_robot_") + robot.name);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/model.yaml")
      << "name: " << robot.name << "\nurdf: " << robots << "/" << robot.urdf
      << "\ntip: " << robot.tip << "\ngravity: [0, 0, -9.81]\nlimits:\n"
      << robot.qdd;
  const testing::ProgramRun run = testing::RunProgram(
      "excite", dir + "/model.yaml --self-collision --iterations 60 --html -o " +
                    dir + "/t.csv");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  using ::testing::HasSubstr;
  EXPECT_THAT(run.err, HasSubstr("(found beside the URDF"));
  const nlohmann::json j =
      nlohmann::json::parse(testing::FileContents(dir + "/t.json"));
  // Every constraint was on, and holds on the dense grid.
  const nlohmann::json& margins = j["margins_dense_grid"];
  for (const char* limit :
       {"q", "qd", "qdd", "floor", "self_collision", "tau"}) {
    ASSERT_TRUE(margins.contains(limit)) << limit;
    EXPECT_GE(margins[limit].get<double>(), 0.0) << limit;
  }
  EXPECT_THAT(j["workspace"]["floor_source"].get<std::string>(),
              HasSubstr("default: the mounting plane"));
  // The closest pairs, by link name, at mesh-hull distances no smaller
  // than their capsules' (the capsules bound the hulls).
  const nlohmann::json& closest = j["self_collision"]["closest"];
  ASSERT_FALSE(closest.empty());
  EXPECT_NEAR(closest[0]["distance"].get<double>(),
              margins["self_collision"].get<double>(), 1e-12);
  for (const auto& pair : closest) {
    if (!pair["checked"].get<bool>()) continue;
    EXPECT_GE(pair["distance"].get<double>(),
              pair["capsule_distance"].get<double>() - 1e-9);
  }
  const std::string html = testing::FileContents(dir + "/t.html");
  EXPECT_THAT(html, HasSubstr(closest[0]["links"][0].get<std::string>()));
  EXPECT_THAT(html, HasSubstr(closest[0]["links"][1].get<std::string>()));
  std::printf("%s: margins floor %.4f m, self-collision %.4f m (%s, %s), "
              "tau %.2f N m\n",
              robot.name, margins["floor"].get<double>(),
              margins["self_collision"].get<double>(),
              closest[0]["links"][0].get<std::string>().c_str(),
              closest[0]["links"][1].get<std::string>().c_str(),
              margins["tau"].get<double>());
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Robots, SharedRobotExcitation, ::testing::ValuesIn(kRobots),
    [](const ::testing::TestParamInfo<SharedRobot>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace ident
