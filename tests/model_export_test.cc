// Exported models read back to what was exported: the model YAML with new
// parameters, and a URDF with new inertials (fixed links merged).
#include "reports/model_export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "ident/model/urdf_reader.h"
#include "ident/model/urdf_writer.h"
#include "tests/test_support.h"

namespace ident {
namespace {

std::vector<std::string> JointNames(const RobotModel& model) {
  std::vector<std::string> names;
  for (const Joint& j : model.joints()) names.push_back(j.name);
  return names;
}

// Fixed links in the chain and a fixed side branch (a sensor), whose
// inertia the reader merges into the moving links.
const char* kUrdf = R"(<robot name="exported">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0 0 0.1"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="sensor"><inertial><mass value="0.2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="b"/>
  <link name="c"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="flange"><inertial><mass value="0.1"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.2" rpy="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="to_sensor" type="fixed"><parent link="a"/><child link="sensor"/>
    <origin xyz="0.05 0 0"/></joint>
  <joint name="to_b" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.3" rpy="0 0.3 0"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="tool" type="fixed"><parent link="c"/><child link="flange"/>
    <origin xyz="0.2 0 0"/></joint>
</robot>
)";

TEST(ModelExport, AUrdfWithNewInertialsReadsBackToThemAndTheirTorques) {
  const std::string path = testing::UniqueTempPath("export_in.urdf");
  std::ofstream(path) << kUrdf;
  ModelLoadOptions chain;
  chain.tip_link = "flange";
  const RobotModel model = LoadRobotModel(path, chain);
  std::mt19937 rng(11);
  DynamicParameters p = testing::RandomParameters(model, &rng);
  p.drive.setZero();
  const std::string exported = testing::UniqueTempPath("export_out.urdf");
  std::ofstream(exported) << UrdfWithInertials(path, JointNames(model), p.links);
  const RobotModel back = LoadRobotModel(exported, chain);
  ASSERT_EQ(back.num_joints(), model.num_joints());
  EXPECT_TRUE(testing::MatricesNear(back.parameters()->links, p.links, 1e-12));
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    EXPECT_TRUE(testing::MatricesNear(
        InverseDynamics(back, *back.parameters(), q, qd, qdd),
        InverseDynamics(model, p, q, qd, qdd),
        1e-12));
  }
}

// A tree (Baxter's arms and head, the fingers held): every link's
// inertial is its own body's in the URDF, the fingers keep theirs.
TEST(ModelExport, ATreesUrdfWithNewInertialsReadsBackToThem) {
  const std::string path =
      std::string(IDENT_SHARED_DATA_DIR) +
      "/../robots/example-robot-data/robots/baxter_description/urdf/baxter.urdf";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no ../shared/robots";
  ModelLoadOptions fifteen;
  fifteen.joints = "head_pan,left_*,right_*";
  const RobotModel model = LoadRobotModel(path, fifteen);
  ASSERT_FALSE(model.is_chain());
  std::mt19937 rng(13);
  DynamicParameters p = testing::RandomParameters(model, &rng);
  p.drive.setZero();
  const std::string exported = testing::UniqueTempPath("baxter_out.urdf");
  // The links' own inertials; the wrists carry the held fingers too.
  std::ofstream(exported) << UrdfWithInertials(path, JointNames(model), p.links);
  const RobotModel back = LoadRobotModel(exported, fifteen);
  ASSERT_EQ(back.num_joints(), 15);
  for (int i = 0; i < 15; ++i) EXPECT_EQ(back.parent(i), model.parent(i));
  EXPECT_GT(model.kept_in_file().norm(), 0.0);
  EXPECT_TRUE(testing::MatricesNear(back.parameters()->links,
                                    p.links + model.kept_in_file(), 1e-12));
}

TEST(ModelExport, AModelYamlWithNewParametersReadsBackToThem) {
  const RobotModel model = testing::LoadDataset("puma560");
  std::mt19937 rng(12);
  DynamicParameters p = testing::RandomParameters(model, &rng);
  p.drive = p.drive.cwiseAbs();
  const std::string exported = testing::UniqueTempPath("export.yaml");
  std::ofstream(exported) << ModelYamlWithParameters(
      testing::DatasetPath("puma560/model.yaml"), p);
  const RobotModel back = LoadRobotModel(exported);
  EXPECT_EQ(back.parameters()->links, p.links);
  EXPECT_EQ(back.parameters()->drive, p.drive);
  EXPECT_EQ(back.num_joints(), model.num_joints());
}

// URDF's joint dynamics both ways: damping and friction read as the
// nominal viscous and Coulomb friction, written back from the parameters;
// rotor inertia and offsets, which URDF cannot hold, in a comment.
TEST(ModelExport, AUrdfWithNewFrictionReadsBackToItsTorques) {
  std::string urdf = kUrdf;
  urdf.replace(urdf.find("<axis xyz=\"0 0 1\"/>"), 0,
               "<dynamics damping=\"0.5\" friction=\"0.2\"/>");
  const std::string path = testing::UniqueTempPath("friction_in.urdf");
  std::ofstream(path) << urdf;
  ModelLoadOptions chain;
  chain.tip_link = "flange";
  const RobotModel model = LoadRobotModel(path, chain);
  // The terms the file gives are the model's, at the file's values.
  EXPECT_TRUE(model.drive().viscous && model.drive().coulomb);
  EXPECT_FALSE(model.drive().rotor_inertia || model.drive().offset);
  EXPECT_EQ(model.parameters()->drive(1, 0), 0.5);
  EXPECT_EQ(model.parameters()->drive(2, 0), 0.2);
  EXPECT_EQ(model.parameters()->drive(1, 1), 0.0);
  std::mt19937 rng(29);
  DynamicParameters p = testing::RandomParameters(model, &rng);
  p.drive = p.drive.cwiseAbs();
  DriveModel all;
  all.rotor_inertia = all.viscous = all.coulomb = all.offset = true;
  const std::string exported = testing::UniqueTempPath("friction_out.urdf");
  std::ofstream(exported) << UrdfWithDynamics(path, JointNames(model), p, all);
  const std::string text = testing::FileContents(exported);
  EXPECT_NE(text.find("j2 Ia "), std::string::npos) << text;
  EXPECT_NE(text.find("j1 fo "), std::string::npos) << text;
  const RobotModel back = LoadRobotModel(exported, chain);
  EXPECT_TRUE(back.drive().viscous && back.drive().coulomb);
  DynamicParameters held = p;  // what URDF holds
  held.drive.row(0).setZero();
  held.drive.row(3).setZero();
  EXPECT_TRUE(testing::MatricesNear(back.parameters()->drive, held.drive, 1e-15));
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    EXPECT_TRUE(testing::MatricesNear(
        InverseDynamics(back, *back.parameters(), q, qd, qdd),
        InverseDynamics(model, held, q, qd, qdd), 1e-12));
  }
  // A YAML's drive: decides; terms it leaves out are not simulated.
  const std::string yaml = testing::UniqueTempPath("friction_in.yaml");
  std::ofstream(yaml) << "name: f\nurdf: " << path
                      << "\ntip: flange\ngravity: [0, 0, -9.81]\n"
                         "drive: [viscous]\n";
  const RobotModel viscous_only = LoadRobotModel(yaml);
  EXPECT_TRUE(viscous_only.drive().viscous && !viscous_only.drive().coulomb);
  EXPECT_EQ(viscous_only.parameters()->drive(1, 0), 0.5);
  EXPECT_EQ(viscous_only.parameters()->drive(2, 0), 0.0);
}

// identify --export-urdf on a log of the URDF arm: the URDF read back gives
// the consistent estimate's torques, and so fits the log as well as it.
TEST(ModelExport, IdentifyWritesAUrdfOfTheConsistentEstimate) {
  const std::string urdf = testing::UniqueTempPath("arm_identify.urdf");
  std::ofstream(urdf) << kUrdf;
  const std::string yaml = testing::UniqueTempPath("arm_identify.yaml");
  std::ofstream(yaml) << "name: exported\nurdf: " << urdf
                      << "\ntip: flange\ngravity: [0, 0, -9.81]\n";
  const RobotModel model = LoadRobotModel(yaml);
  std::mt19937 rng(13);
  DynamicParameters truth = testing::RandomParameters(model, &rng);
  truth.drive.setZero();
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 11);
  const SimulatedLog sim =
      SimulateMeasurements(model, truth, trajectory, {}, {});
  const std::string log = testing::UniqueTempPath("arm_identify_log.csv");
  WriteLogCsv(log, sim.log);
  const std::string out = testing::UniqueTempPath("arm_identify_out");
  const std::string exported = testing::UniqueTempPath("arm_identified.urdf");
  const testing::ProgramRun run =
      testing::RunProgram("identify",
                          log + " --model " + yaml + " --method ols -o " + out +
                              " --export-urdf " + exported);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ModelLoadOptions chain;
  chain.tip_link = "flange";
  const RobotModel back = LoadRobotModel(exported, chain);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    // Noise-free: the consistent estimate reproduces the true torques.
    EXPECT_TRUE(testing::MatricesNear(
        InverseDynamics(back, *back.parameters(), q, qd, qdd),
        InverseDynamics(model, truth, q, qd, qdd),
        1e-6));
  }
}

// A held finger keeps its inertial in the exported URDF: the hand gets the
// estimate less the finger (an equivalent estimate where it is lighter),
// and the file read back gives the estimate's torques.
TEST(ModelExport, IdentifyKeepsAHeldFingerInTheUrdf) {
  std::string text = kUrdf;
  text.replace(text.find("</robot>"), 0,
               R"(<link name="finger"><inertial><origin xyz="0 0.02 0"/><mass value="0.3"/>
    <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0004"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="c"/><child link="finger"/>
    <origin xyz="0.15 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="5" velocity="0.1"/></joint>
)");
  const std::string urdf = testing::UniqueTempPath("finger.urdf");
  std::ofstream(urdf) << text;
  const std::string yaml = testing::UniqueTempPath("finger.yaml");
  std::ofstream(yaml) << "name: finger\nurdf: " << urdf
                      << "\ntip: flange\ngravity: [0, 0, -9.81]\n";
  const RobotModel model = LoadRobotModel(yaml);
  EXPECT_DOUBLE_EQ(model.kept_in_file()(0, 1), 0.3);  // on link c
  std::mt19937 rng(41);
  DynamicParameters truth = testing::RandomParameters(model, &rng);
  truth.links += model.kept_in_file();  // the hand carries the finger
  truth.drive.setZero();
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 43);
  const SimulatedLog sim =
      SimulateMeasurements(model, truth, trajectory, {}, {});
  const std::string log = testing::UniqueTempPath("finger_log.csv");
  WriteLogCsv(log, sim.log);
  const std::string out = testing::UniqueTempPath("finger_out");
  const std::string exported = testing::UniqueTempPath("finger_identified.urdf");
  const testing::ProgramRun run = testing::RunProgram(
      "identify", log + " --model " + yaml + " --method ols -o " + out +
                      " --export-urdf " + exported);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(testing::FileContents(exported).find("<mass value=\"0.3\""),
            std::string::npos);  // the finger as it was
  ModelLoadOptions chain;
  chain.tip_link = "flange";
  const RobotModel back = LoadRobotModel(exported, chain);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    // The consistent fit stops at a relative error of 4.6e-7 on this
    // noise-free log (a thin random link near the consistency bound).
    EXPECT_TRUE(testing::MatricesNear(
        InverseDynamics(back, *back.parameters(), q, qd, qdd),
        InverseDynamics(model, truth, q, qd, qdd), 1e-5));
  }
}

}  // namespace
}  // namespace ident
