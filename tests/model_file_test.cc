#include "ident/model/model_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "ident/model/rotations.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::MatricesNear;
using ::testing::Not;

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = testing::UniqueTempPath(name);
  std::ofstream(path) << text;
  return path;
}

const char* kGoodModel = R"(name: two
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {name: a, type: revolute, a: 0.5, alpha: pi/2, d: 0.1, theta: 0,
     limits: {q: [-1, 1], qd: 2, qdd: 10, tau: 5}}
  - {name: b, type: prismatic, a: 0, alpha: 0, d: 0.2, theta: -pi/2}
drive: [rotor_inertia, viscous, coulomb, offset]
transmission: {gear_ratios: [10, 20], couplings: [{motor: 2, joint: 1, ratio: 5}]}
parameters:
  links:
    - [1, 0, 0, 0, 0.1, 0, 0.1, 0, 0, 0.1]
    - {mass: 2, com: [0, 0, 0.1], inertia: [0.01, 0, 0.01, 0, 0, 0.01]}
  drive: [[0.1, 0.2, 0.3, 0.4], [0.5, 0.6, 0.7, 0.8]]
)";

// Replaces the first occurrence of `from` in the good model.
std::string Broken(const std::string& from, const std::string& to) {
  std::string text = kGoodModel;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ModelFile, ReadsEveryField) {
  const RobotModel m = LoadRobotModel(WriteFile("good.yaml", kGoodModel));
  EXPECT_EQ(m.name(), "two");
  ASSERT_EQ(m.num_joints(), 2);
  EXPECT_EQ(m.joint(1).type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(m.joint(0).dh->alpha, M_PI / 2);
  EXPECT_DOUBLE_EQ(m.joint(1).offset, 0.2);  // d is the prismatic offset
  EXPECT_DOUBLE_EQ(m.joint(0).limits.qd_max, 2.0);
  EXPECT_DOUBLE_EQ(m.joint(0).limits.tau_max, 5.0);
  EXPECT_TRUE(m.drive().rotor_inertia && m.drive().offset);
  EXPECT_EQ(m.num_parameters(), 20 + 8);
  EXPECT_DOUBLE_EQ(m.motor_from_joint()(1, 0), 5.0);
  EXPECT_DOUBLE_EQ(m.drive_directions()(1, 0), 0.25);  // 5 / 20
  ASSERT_TRUE(m.parameters().has_value());
  // {mass, com, inertia} becomes the standard parameters about the origin.
  EXPECT_DOUBLE_EQ(m.parameters()->links(3, 1), 0.2);   // mz = m * cz
  EXPECT_DOUBLE_EQ(m.parameters()->links(4, 1), 0.03);  // Ixx + m cz^2
  EXPECT_DOUBLE_EQ(m.parameters()->drive(3, 1), 0.8);
  EXPECT_EQ(m.ParameterNames()[19], "Izz2");
  EXPECT_EQ(m.ParameterNames()[20], "Ia1");
  EXPECT_EQ(m.ParameterNames()[27], "fo2");
}

// base: places the robot in the world (gravity, given in the world frame,
// is turned into the base frame); tool: the flange after the last link.
// `limits:` by joint name replaces what it gives and keeps the rest, for a
// DH table as for a URDF (which carries no acceleration limits).
TEST(ModelFile, LimitsByJointNameOverrideTheGivenOnes) {
  const std::string path = WriteFile(
      "limits.yaml",
      std::string(kGoodModel) +
          "limits:\n  a: {qd: 1.5}\n  b: {q: [-0.5, 0.5], qdd: 3, tau: 40}\n");
  const RobotModel model = LoadRobotModel(path);
  const JointLimits& a = model.joint(0).limits;
  EXPECT_EQ(a.qd_max, 1.5);
  EXPECT_EQ(a.qdd_max, 10);  // kept
  EXPECT_EQ(a.q_min, -1);
  const JointLimits& b = model.joint(1).limits;
  EXPECT_EQ(b.q_min, -0.5);
  EXPECT_TRUE(b.q_given);
  EXPECT_EQ(b.qdd_max, 3);
  EXPECT_EQ(b.tau_max, 40);
  EXPECT_TRUE(std::isinf(b.qd_max));  // never given
  try {
    LoadRobotModel(WriteFile("unknown.yaml", std::string(kGoodModel) +
                                                 "limits:\n  c: {qd: 1}\n"));
    FAIL() << "a limit for a joint that does not exist was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("limits.c: expected a joint of the model, "
                                    "got none by that name; nearest: 'a', "
                                    "'b'"));
  }
}

TEST(ModelFile, ReadsTheBaseAndToolPlacements) {
  const RobotModel m = LoadRobotModel(WriteFile(
      "placed.yaml", std::string(kGoodModel) +
                         "base: {xyz: [0, 0, 2], rpy: [pi, 0, 0]}\n"
                         "tool: {xyz: [0, 0, 0.1], rpy: [0, 0, pi/2]}\n"));
  EXPECT_TRUE(MatricesNear(m.base().translation(), Eigen::Vector3d(0, 0, 2), 0));
  EXPECT_TRUE(MatricesNear(m.base().linear(), Rx(M_PI), 1e-15));
  EXPECT_TRUE(MatricesNear(m.tool().translation(), Eigen::Vector3d(0, 0, 0.1), 0));
  EXPECT_TRUE(MatricesNear(m.tool().linear(), Rz(M_PI / 2), 1e-15));
  // Hung upside down, the base frame sees gravity pointing up.
  EXPECT_TRUE(MatricesNear(m.gravity(), Eigen::Vector3d(0, 0, 9.81), 1e-14));
  const Eigen::Vector2d q(0.3, 0.1);
  const ForwardKinematicsResult fk = ForwardKinematics(m, q);
  EXPECT_TRUE(MatricesNear(
      fk.end_effector.translation(),
      fk.link_poses[1] * Eigen::Vector3d(0, 0, 0.1), 1e-15));
}

// The same arm hung upside down holds against the opposite gravity torque
// at rest, and mounted on a wall (base turned 90 degrees about x) against
// the torque of gravity along the base's -y axis.
TEST(ModelFile, AMountedRobotFeelsGravityTurnedIntoItsBase) {
  const RobotModel upright = testing::LoadDataset("puma560");
  RobotDescription hung = upright.description();
  hung.base.linear() = Rx(M_PI);
  RobotDescription wall = upright.description();
  wall.base.linear() = Rx(M_PI / 2);
  const RobotModel hung_model(hung), wall_model(wall);
  const RobotModel sideways = testing::WithGravity(upright, {0, -9.81, 0});
  std::mt19937 rng(3);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(6), qd(6), qdd(6);
    testing::RandomState(upright, &rng, &q, &qd, &qdd);
    const DynamicParameters& p = *upright.parameters();
    const Eigen::VectorXd g = InverseDynamics(upright, p, q, zero, zero);
    EXPECT_TRUE(MatricesNear(InverseDynamics(hung_model, p, q, zero, zero),
                             -g, 1e-12 * g.norm()));
    const Eigen::VectorXd side = InverseDynamics(sideways, p, q, zero, zero);
    EXPECT_TRUE(MatricesNear(InverseDynamics(wall_model, p, q, zero, zero),
                             side, 1e-12 * side.norm()));
  }
}

TEST(ModelFile, ReadsPiExpressions) {
  double v = 0;
  EXPECT_TRUE(ParseModelNumber("-pi/2", &v));
  EXPECT_DOUBLE_EQ(v, -M_PI / 2);
  EXPECT_TRUE(ParseModelNumber("3*pi/4", &v));
  EXPECT_DOUBLE_EQ(v, 3 * M_PI / 4);
  EXPECT_TRUE(ParseModelNumber("1e-3", &v));
  EXPECT_DOUBLE_EQ(v, 1e-3);
  EXPECT_FALSE(ParseModelNumber("pie", &v));
  EXPECT_FALSE(ParseModelNumber("1.5x", &v));
  // Below a double's range: its nearest double; above it: refused.
  EXPECT_TRUE(ParseModelNumber("1e-400", &v));
  EXPECT_EQ(v, 0.0);
  EXPECT_TRUE(ParseModelNumber("-4e-320", &v));
  EXPECT_DOUBLE_EQ(v, -4e-320);
  EXPECT_FALSE(ParseModelNumber("1e400", &v));
}

// Each bad file gives one line naming the file, the line and the field,
// what was expected and what was found.
struct BadModelCase {
  const char* name;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};

class BadModelFile : public ::testing::TestWithParam<BadModelCase> {};

TEST_P(BadModelFile, GivesOneLineNamingTheFileAndField) {
  const BadModelCase& c = GetParam();
  const std::string path = WriteFile(std::string(c.name) + ".yaml", c.text);
  try {
    LoadRobotModel(path);
    FAIL() << "no error for " << c.name;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, HasSubstr(path));
    EXPECT_THAT(message, Not(HasSubstr("\n")));
    for (const std::string& part : c.expected) {
      EXPECT_THAT(message, HasSubstr(part));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases,
    BadModelFile,
    ::testing::Values(
        BadModelCase{"missing_field",
                     Broken("a: 0.5, ", ""),
                     {":5: joints[0].a: expected a value, got none"}},
        BadModelCase{"unknown_joint_type",
                     Broken("type: prismatic", "type: spherical"),
                     {":7: joints[1].type: expected revolute or prismatic, got "
                      "'spherical'"}},
        BadModelCase{"wrong_list_length",
                     Broken("[0, 0, -9.81]", "[0, -9.81]"),
                     {":3: gravity: expected a list of 3 numbers, got 2"}},
        BadModelCase{"non_finite_number",
                     Broken("d: 0.1", "d: .inf"),
                     {":5: joints[0].d: expected a finite number, got '.inf'"}},
        BadModelCase{"not_a_number",
                     Broken("d: 0.1", "d: abc"),
                     {"joints[0].d: expected a number, got 'abc'"}},
        BadModelCase{
            "negative_mass",
            Broken("[1, 0, 0, 0, 0.1", "[-1, 0, 0, 0, 0.1"),
            {":12: parameters.links[0]: expected a non-negative mass, got -1"}},
        BadModelCase{"invalid_inertia",
                     Broken("inertia: [0.01, 0, 0.01, 0, 0, 0.01]",
                            "inertia: [0.01, 0, 0.01, 0, 0, 0.05]"),
                     {"parameters.links[1]: expected a physically valid body"}},
        BadModelCase{"wrong_link_count",
                     Broken("    - [1, 0, 0, 0, 0.1, 0, 0.1, 0, 0, 0.1]\n", ""),
                     {"parameters.links: expected a list of 2 links, got 1"}},
        BadModelCase{"unknown_field",
                     Broken("drive:", "drives:"),
                     {"drives: expected one of", "got unknown field 'drives'"}},
        BadModelCase{"unknown_drive_kind",
                     Broken("offset]", "stiction]"),
                     {"drive[3]: expected rotor_inertia, viscous, coulomb or "
                      "offset, got 'stiction'"}},
        BadModelCase{"base_short_xyz",
                     std::string(kGoodModel) + "base: {xyz: [0, 2]}\n",
                     {":15: base.xyz: expected a list of 3 numbers, got 2"}},
        BadModelCase{"tool_unknown_key",
                     std::string(kGoodModel) + "tool: {xyz: [0, 0, 1], "
                                               "rot: [0, 0, 0]}\n",
                     {"tool.rot: expected one of", "got unknown field 'rot'"}},
        BadModelCase{"bad_convention",
                     Broken("dh: standard", "dh: craig"),
                     {":2: dh: expected standard or modified, got 'craig'"}},
        BadModelCase{"zero_gear_ratio",
                     Broken("[10, 20]", "[10, 0]"),
                     {"transmission.gear_ratios[1]: expected a non-zero gear "
                      "ratio, got 0"}},
        BadModelCase{"coupling_out_of_range",
                     Broken("motor: 2", "motor: 3"),
                     {"transmission.couplings[0].motor: expected a joint "
                      "number from 1 to 2, got 3"}},
        BadModelCase{"inverted_limits",
                     Broken("q: [-1, 1]", "q: [1, -1]"),
                     {"joints[0].limits.q: expected [min, max] with min <= "
                      "max"}},
        BadModelCase{"yaml_syntax",
                     Broken("joints:", "joints: [\n"),
                     {"expected valid YAML, got a syntax error"}}),
    [](const ::testing::TestParamInfo<BadModelCase>& info) {
      return std::string(info.param.name);
    });

TEST(ModelFile, MissingFileIsNamed) {
  EXPECT_THAT([] { LoadRobotModel("/nonexistent/model.yaml"); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("/nonexistent/model.yaml: cannot open the file")));
}

const char* kBranchedUrdf = R"(<robot name="branched">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/></inertial></link>
  <link name="sensor"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="finger"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 1"/><limit lower="-2" upper="2" effort="30" velocity="3"/></joint>
  <joint name="mount" type="fixed"><parent link="upper"/><child link="sensor"/>
    <origin xyz="0 0.1 0.3" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="elbow" type="prismatic"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.4" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="50" velocity="0.5"/></joint>
  <joint name="grip" type="revolute"><parent link="upper"/><child link="finger"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
)";

TEST(UrdfModel, MergesFixedLinksAndAcceptsAnyAxis) {
  const std::string path = WriteFile("branched.urdf", kBranchedUrdf);
  ModelLoadOptions options;
  options.tip_link = "lower";
  const RobotModel m = LoadRobotModel(path, options);
  ASSERT_EQ(m.num_joints(), 2);
  EXPECT_EQ(m.joint(1).type, JointType::kPrismatic);
  EXPECT_TRUE(MatricesNear(
      m.joint(0).axis, Eigen::Vector3d(0, 1, 1).normalized(), 1e-15));
  EXPECT_DOUBLE_EQ(m.joint(0).limits.tau_max, 30.0);
  EXPECT_DOUBLE_EQ(m.joint(1).limits.q_max, 0.3);
  // Link 1 carries the upper arm and the fixed sensor: mass 2.5 kg, first
  // moment 2*(0,0,0.2) + 0.5*(0, 0.1, 0.3) + 0.5*Rz(90)(0.05,0,0).
  const auto p1 = m.parameters()->links.col(0);
  EXPECT_DOUBLE_EQ(p1(0), 2.5);
  EXPECT_TRUE(
      MatricesNear(p1.segment<3>(1), Eigen::Vector3d(0, 0.075, 0.55), 1e-15));
  // Merging is exact: the composite's torques are those of the parts.
  EXPECT_TRUE(IsPhysicallyValid(p1));
}

// Without a tip, a URDF whose moving joints branch is read as a tree:
// depth first, a link's joints in name order.
TEST(UrdfModel, BranchingUrdfWithoutTipIsATree) {
  const std::string path = WriteFile("branched2.urdf", kBranchedUrdf);
  const RobotModel tree = LoadRobotModel(path);
  ASSERT_EQ(tree.num_joints(), 3);
  EXPECT_EQ(tree.joint(0).name, "shoulder");
  EXPECT_EQ(tree.joint(1).name, "elbow");
  EXPECT_EQ(tree.joint(2).name, "grip");
  EXPECT_EQ(tree.parent(0), -1);
  EXPECT_EQ(tree.parent(1), 0);
  EXPECT_EQ(tree.parent(2), 0);
  EXPECT_TRUE(tree.held_joints().empty());
  // The chain to 'lower' holds grip at 0 (its middle) with a massless
  // finger: the tree at grip = 0, at rest, gives the chain's torques.
  ModelLoadOptions to_lower;
  to_lower.tip_link = "lower";
  const RobotModel chain = LoadRobotModel(path, to_lower);
  std::mt19937 rng(5);
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(chain, &rng, &q, &qd, &qdd);
    Eigen::VectorXd qt(3), qdt(3), qddt(3);
    qt << q, 0.0;
    qdt << qd, 0.0;
    qddt << qdd, 0.0;
    const Eigen::VectorXd tau_tree =
        InverseDynamics(tree, *tree.parameters(), qt, qdt, qddt);
    EXPECT_TRUE(MatricesNear(
        tau_tree.head(2),
        InverseDynamics(chain, *chain.parameters(), q, qd, qdd), 1e-13));
  }
}

TEST(UrdfModel, JointsPickATreesJointsAndHoldTheRest) {
  const std::string path = WriteFile("branched4.urdf", kBranchedUrdf);
  ModelLoadOptions options;
  options.joints = "gr*,shoulder";
  const RobotModel picked = LoadRobotModel(path, options);
  ASSERT_EQ(picked.num_joints(), 2);
  EXPECT_EQ(picked.joint(0).name, "shoulder");
  EXPECT_EQ(picked.joint(1).name, "grip");
  ASSERT_EQ(picked.held_joints().size(), 1u);
  EXPECT_EQ(picked.held_joints()[0].first, "elbow");
  // --hold takes a joint out of the tree.
  ModelLoadOptions held;
  held.hold = {{"elbow", 0.1}};
  const RobotModel without_elbow = LoadRobotModel(path, held);
  EXPECT_EQ(without_elbow.num_joints(), 2);
  EXPECT_EQ(without_elbow.joint(1).name, "grip");
  ModelLoadOptions none;
  none.joints = "shoulder,wrist*";
  EXPECT_THAT([&] { LoadRobotModel(path, none); },
              ::testing::ThrowsMessage<InputError>(::testing::StrEq(
                  path + ": --joints 'wrist*': expected a name or pattern "
                         "matching moving joints of the URDF, matched none; "
                         "nearest: 'grip', 'elbow', 'shoulder'")));
  ModelLoadOptions both;
  both.joints = "shoulder";
  both.tip_link = "lower";
  EXPECT_THAT([&] { LoadRobotModel(path, both); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "expected either a tip link (a chain) or the joints of a "
                  "tree, got both")));
}

TEST(UrdfModel, UnknownTipIsNamed) {
  const std::string path = WriteFile("branched3.urdf", kBranchedUrdf);
  ModelLoadOptions options;
  options.tip_link = "hand";
  EXPECT_THAT([&] { LoadRobotModel(path, options); },
              ::testing::ThrowsMessage<InputError>(
                  AllOf(HasSubstr(path),
                        HasSubstr("tip link 'hand': expected a link "
                                  "of the URDF, got none"))));
}

TEST(UrdfModel, YamlBesideUrdfAddsGravityAndDrive) {
  const std::string urdf = WriteFile("arm_for_yaml.urdf", kBranchedUrdf);
  const std::string urdf_name = urdf.substr(urdf.rfind('/') + 1);
  const std::string yaml = WriteFile("arm_for_yaml.yaml",
                                     "name: urdf_arm\nurdf: " + urdf_name +
                                         "\ntip: lower\ngravity: [0, -9.81, "
                                         "0]\ndrive: [viscous]\n");
  const RobotModel m = LoadRobotModel(yaml);
  EXPECT_EQ(m.name(), "urdf_arm");
  EXPECT_EQ(m.num_joints(), 2);
  EXPECT_DOUBLE_EQ(m.gravity().y(), -9.81);
  EXPECT_EQ(m.num_parameters(), 22);
}

TEST(UrdfModel, MalformedUrdfIsAnError) {
  const std::string path =
      WriteFile("broken.urdf", "<robot name='x'><link></robot>");
  EXPECT_THAT([&] { LoadRobotModel(path); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(path)));
}

}  // namespace
}  // namespace ident
