// MJCF in and out, checked against MuJoCo's own dynamics: a model read from
// an MJCF gives MuJoCo's inverse dynamics, an MJCF written by the toolkit
// loads in MuJoCo with our inverse dynamics and steps as our forward
// dynamics integrate.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "ident/estimation/identification.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/mjcf_writer.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/test_support.h"

namespace ident {
namespace {

struct MjModelFree {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataFree {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// A model MuJoCo compiled, with scratch data; the chain's dofs by the
// toolkit's joint names.
struct Mujoco {
  std::unique_ptr<mjModel, MjModelFree> m;
  std::unique_ptr<mjData, MjDataFree> d;
  std::vector<int> qpos, dof;

  Mujoco(const std::string& path, const RobotModel& model) {
    char error[1000] = "";
    m.reset(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
    if (!m) throw std::runtime_error(path + ": " + error);
    d.reset(mj_makeData(m.get()));
    for (const Joint& j : model.joints()) {
      const int id = mj_name2id(m.get(), mjOBJ_JOINT, j.name.c_str());
      if (id < 0) throw std::runtime_error("no joint " + j.name);
      qpos.push_back(m->jnt_qposadr[id]);
      dof.push_back(m->jnt_dofadr[id]);
    }
  }

  // mj_inverse with the constraints (limits, contacts, frictionloss) off:
  // M qdd + bias - passive, everything off the chain held still.
  Eigen::VectorXd Inverse(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                          const Eigen::VectorXd& qdd) {
    m->opt.disableflags |= mjDSBL_CONSTRAINT;
    mju_copy(d->qpos, m->qpos0, m->nq);
    mju_zero(d->qvel, m->nv);
    mju_zero(d->qacc, m->nv);
    for (size_t i = 0; i < dof.size(); ++i) {
      d->qpos[qpos[i]] = q(i);
      d->qvel[dof[i]] = qd(i);
      d->qacc[dof[i]] = qdd(i);
    }
    mj_inverse(m.get(), d.get());
    Eigen::VectorXd tau(dof.size());
    for (size_t i = 0; i < dof.size(); ++i) tau(i) = d->qfrc_inverse[dof[i]];
    return tau;
  }
};

// The parameters MuJoCo's inverse dynamics sees: no Coulomb friction
// (frictionloss is a constraint, off in Inverse) and no offsets.
DynamicParameters WithoutCoulomb(DynamicParameters p) {
  p.drive.row(2).setZero();
  p.drive.row(3).setZero();
  return p;
}

// Largest difference over 1000 random states, relative to the largest
// torque at that state (at least 1 N m).
double WorstRelativeDifference(const RobotModel& model,
                               const DynamicParameters& p, Mujoco* mujoco,
                               std::mt19937* rng) {
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, rng, &q, &qd, &qdd);
    const Eigen::VectorXd ours = InverseDynamics(model, p, q, qd, qdd);
    const Eigen::VectorXd theirs = mujoco->Inverse(q, qd, qdd);
    worst = std::max(worst, (ours - theirs).lpNorm<Eigen::Infinity>() /
                                std::max(1.0, theirs.lpNorm<Eigen::Infinity>()));
  }
  return worst;
}

std::string ArmPath() { return testing::DatasetPath("mjcf_arm/arm.xml"); }

TEST(MjcfReader, TheArmGivesMujocosInverseDynamics) {
  const RobotModel model = LoadRobotModel(testing::DatasetPath("mjcf_arm/model.yaml"));
  ASSERT_EQ(model.num_joints(), 5);
  Mujoco mujoco(ArmPath(), model);
  std::mt19937 rng(3);
  const DynamicParameters p = WithoutCoulomb(*model.parameters());
  const double worst = WorstRelativeDifference(model, p, &mujoco, &rng);
  std::printf("MJCF arm read: worst relative difference to mj_inverse %.2e\n",
              worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(MjcfReader, TheArmsFramesLimitsAndDrivesAreMujocos) {
  const RobotModel model = LoadRobotModel(testing::DatasetPath("mjcf_arm/model.yaml"));
  Mujoco mujoco(ArmPath(), model);
  mjModel* m = mujoco.m.get();
  mjData* d = mujoco.d.get();
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    mju_copy(d->qpos, m->qpos0, m->nq);
    for (int i = 0; i < model.num_joints(); ++i) d->qpos[mujoco.qpos[i]] = q(i);
    mj_kinematics(m, d);
    const Eigen::Isometry3d flange =
        model.base() * ForwardKinematics(model, q).end_effector;
    const int body = mj_name2id(m, mjOBJ_BODY, "flange");
    EXPECT_TRUE(testing::MatricesNear(
        flange.translation(), Eigen::Vector3d(d->xpos + 3 * body), 1e-12));
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = d->xmat[9 * body + 3 * r + c];
    }
    EXPECT_TRUE(testing::MatricesNear(flange.linear(), R, 1e-12));
  }
  // Degrees in the file, radians in the model; gear x force range.
  EXPECT_NEAR(model.joint(0).limits.q_max, 170 * M_PI / 180, 1e-12);
  EXPECT_NEAR(model.joint(1).limits.q_min, -100 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(model.joint(0).limits.tau_max, 150.0);
  EXPECT_DOUBLE_EQ(model.joint(2).limits.tau_max, 50.0);  // motor x ctrlrange
  EXPECT_DOUBLE_EQ(model.joint(3).limits.tau_max, 20.0);
  EXPECT_EQ(model.joint(4).limits.tau_max,
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(model.joint(4).type, JointType::kPrismatic);
  // Defaults and a class: armature, damping, frictionloss.
  const DynamicParameters& p = *model.parameters();
  EXPECT_DOUBLE_EQ(p.drive(0, 0), 0.02);
  EXPECT_DOUBLE_EQ(p.drive(1, 0), 0.3);
  EXPECT_DOUBLE_EQ(p.drive(0, 4), 0.004);
  EXPECT_DOUBLE_EQ(p.drive(2, 4), 0.1);
  EXPECT_TRUE(model.drive().rotor_inertia && model.drive().viscous &&
              model.drive().coulomb && !model.drive().offset);
  // The finger held, the loose box left out, the sensor merged.
  ASSERT_EQ(model.held_joints().size(), 1u);
  EXPECT_EQ(model.held_joints()[0].first, "finger_joint");
  EXPECT_EQ(model.links_outside(), std::vector<std::string>{"loose_box"});
  EXPECT_EQ(model.body_links()[4],
            (std::vector<std::string>{"forearm", "sensor"}));
  // One hull per collision geom: pedestal, shoulder, upper arm, forearm,
  // sensor, wrist mesh and ellipsoid, finger (not the floor or the box).
  EXPECT_EQ(model.collision_hulls().size(), 8u);
  // Neighbours across the frame between the forearm's two joints.
  EXPECT_EQ(model.collision_exclude(),
            (std::vector<std::pair<std::string, std::string>>{
                {"upper_arm", "forearm"}}));
  EXPECT_TRUE(model.collision_error().empty());
}

// Random physically valid parameters with non-negative drive terms, as
// MuJoCo requires of armature and damping.
DynamicParameters RandomMujocoParameters(const RobotModel& model,
                                         std::mt19937* rng) {
  DynamicParameters p = testing::RandomParameters(model, rng);
  p.drive = p.drive.cwiseAbs();
  return p;
}

TEST(MjcfWriter, ExportedModelsGiveOurInverseDynamicsInMujoco) {
  std::mt19937 rng(7);
  std::vector<RobotModel> models;
  for (const std::string& name : testing::ShippedModels()) {
    models.push_back(testing::LoadDataset(name));
  }
  // A URDF written by others, its fingers held, its damping read.
  const std::string panda_urdf =
      std::string(IDENT_SHARED_DATA_DIR) +
      "/../robots/example-robot-data/robots/panda_description/urdf/panda.urdf";
  if (std::filesystem::exists(panda_urdf)) {
    ModelLoadOptions panda;
    panda.tip_link = "panda_hand";
    models.push_back(LoadRobotModel(panda_urdf, panda));
    EXPECT_TRUE(models.back().drive().viscous);
  }
  // A tree: Baxter's 19 moving joints, and its arms and head with the
  // fingers held.
  const std::string baxter_urdf =
      std::string(IDENT_SHARED_DATA_DIR) +
      "/../robots/example-robot-data/robots/baxter_description/urdf/baxter.urdf";
  if (std::filesystem::exists(baxter_urdf)) {
    models.push_back(LoadRobotModel(baxter_urdf));
    ModelLoadOptions fifteen;
    fifteen.joints = "head_pan,left_*,right_*";
    RobotDescription d = LoadRobotModel(baxter_urdf, fifteen).description();
    d.name = "baxter15";
    models.push_back(RobotModel(d));
  }
  for (const RobotModel& model : models) {
    SCOPED_TRACE(model.name());
    const DynamicParameters p = RandomMujocoParameters(model, &rng);
    if (model.name() == "tx40") {  // its wrist couples joints 5 and 6
      EXPECT_THROW(MjcfWithParameters(model, p), InputError);
      continue;
    }
    const std::string path = testing::UniqueTempPath(model.name() + ".xml");
    std::ofstream(path) << MjcfWithParameters(model, p);
    Mujoco mujoco(path, model);
    const double worst =
        WorstRelativeDifference(model, WithoutCoulomb(p), &mujoco, &rng);
    std::printf("%s exported: worst relative difference to mj_inverse %.2e\n",
                model.name().c_str(), worst);
    EXPECT_LT(worst, 1e-9);
  }
}

// A tree written as MJCF (datasets/two_arms, exported) and read back:
// without a tip, all its jointed bodies in MuJoCo's order, which the
// export wrote as the model's; the same dynamics as the URDF tree and as
// mj_inverse; and the edited file (new parameters into it) in MuJoCo.
TEST(MjcfReader, ATreeReadsBackToItsJointsAndItsDynamics) {
  const RobotModel urdf = testing::LoadDataset("two_arms");
  ASSERT_FALSE(urdf.is_chain());
  std::mt19937 rng(17);
  DynamicParameters p = RandomMujocoParameters(urdf, &rng);
  p.drive.row(3).setZero();  // MJCF holds no offsets
  const std::string path = testing::UniqueTempPath("two_arms.xml");
  std::ofstream(path) << MjcfWithParameters(urdf, p);
  const RobotModel tree = LoadRobotModel(path);
  ASSERT_EQ(tree.num_joints(), urdf.num_joints());
  for (int i = 0; i < tree.num_joints(); ++i) {
    EXPECT_EQ(tree.joint(i).name, urdf.joint(i).name);
    EXPECT_EQ(tree.parent(i), urdf.parent(i));
  }
  EXPECT_EQ(tree.tip_link(), "");
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(urdf, &rng, &q, &qd, &qdd);
    EXPECT_TRUE(testing::MatricesNear(
        InverseDynamics(tree, *tree.parameters(), q, qd, qdd),
        InverseDynamics(urdf, p, q, qd, qdd), 1e-12));
  }
  Mujoco mujoco(path, tree);
  EXPECT_LT(WorstRelativeDifference(tree, WithoutCoulomb(*tree.parameters()),
                                    &mujoco, &rng),
            1e-9);
  // The MJCF tree edited with other parameters.
  const DynamicParameters p2 = RandomMujocoParameters(tree, &rng);
  const std::string edited = testing::UniqueTempPath("two_arms_edited.xml");
  std::ofstream(edited) << MjcfWithParameters(tree, p2);
  Mujoco mujoco2(edited, tree);
  const double worst =
      WorstRelativeDifference(tree, WithoutCoulomb(p2), &mujoco2, &rng);
  std::printf("MJCF tree edited: worst relative difference to mj_inverse %.2e\n",
              worst);
  EXPECT_LT(worst, 1e-9);
  // --hold takes a body's joint out of the tree; a tip makes a chain.
  ModelLoadOptions held;
  held.hold = {{"left_finger_joint", 0.01}};
  EXPECT_EQ(LoadRobotModel(path, held).num_joints(), 7);
  ModelLoadOptions chain;
  chain.tip_link = "left_hand";
  EXPECT_EQ(LoadRobotModel(path, chain).num_joints(), 3);
  ModelLoadOptions left;
  left.joints = "left_*";
  const RobotModel left_arm = LoadRobotModel(path, left);
  EXPECT_EQ(left_arm.num_joints(), 4);
  EXPECT_EQ(left_arm.held_joints().size(), 4u);  // the head and right arm
  left.joints = "lft_*";
  EXPECT_THAT([&] { LoadRobotModel(path, left); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(
                  "--joints 'lft_*': expected a name or pattern matching "
                  "moving joints of the MJCF, matched none")));
}

TEST(MjcfWriter, TheEditedArmKeepsItsBodiesAndGivesTheNewTorques) {
  const RobotModel model = LoadRobotModel(testing::DatasetPath("mjcf_arm/model.yaml"));
  std::mt19937 rng(9);
  // What the merged bodies (sensor, finger) weigh stays; the chain bodies
  // get new inertials on top.
  DynamicParameters p = RandomMujocoParameters(model, &rng);
  p.links += model.parameters()->links;  // j3's frame gets a mass too
  p.drive.row(3).setZero();
  const std::string path = testing::UniqueTempPath("arm_edited.xml");
  std::ofstream(path) << MjcfWithParameters(model, p);
  const std::string text = testing::FileContents(path);
  // Only values changed: the comment, the class and the loose box stay.
  EXPECT_NE(text.find("written by hand"), std::string::npos);
  EXPECT_NE(text.find("class=\"wrist\""), std::string::npos);
  EXPECT_NE(text.find("loose_box"), std::string::npos);
  // The forearm's two joints in two bodies, j3's frame holding its link.
  EXPECT_NE(text.find("name=\"forearm_j3\""), std::string::npos);
  Mujoco mujoco(path, model);
  EXPECT_LT(WorstRelativeDifference(model, WithoutCoulomb(p), &mujoco, &rng),
            1e-9);
  // Read back by the toolkit: the same parameters.
  const std::string yaml = testing::UniqueTempPath("arm_edited.yaml");
  std::ofstream(yaml) << "name: back\nmjcf: " << path << "\ntip: flange\n";
  const RobotModel back = LoadRobotModel(yaml);
  EXPECT_TRUE(testing::MatricesNear(back.parameters()->links, p.links, 1e-9));
  EXPECT_TRUE(testing::MatricesNear(back.parameters()->drive, p.drive, 1e-12));
}

// 1 s of free motion (no torques, constraints off) under RK4 at 1 ms in
// MuJoCo and in our forward dynamics: the same path within the
// integrators' rounding.
TEST(MjcfWriter, MujocoStepsTheExportedModelAsOurForwardDynamics) {
  for (const std::string name : {"puma560", "panda"}) {
    SCOPED_TRACE(name);
    const RobotModel model = testing::LoadDataset(name);
    std::mt19937 rng(13);
    const DynamicParameters p = WithoutCoulomb(RandomMujocoParameters(model, &rng));
    const std::string path = testing::UniqueTempPath(name + "_step.xml");
    std::ofstream(path) << MjcfWithParameters(model, p);
    Mujoco mujoco(path, model);
    mjModel* m = mujoco.m.get();
    mjData* d = mujoco.d.get();
    m->opt.disableflags |= mjDSBL_CONSTRAINT;
    m->opt.integrator = mjINT_RK4;
    m->opt.timestep = 1e-3;
    const int n = model.num_joints();
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    mj_resetData(m, d);
    for (int i = 0; i < n; ++i) {
      d->qpos[mujoco.qpos[i]] = q(i);
      d->qvel[mujoco.dof[i]] = qd(i);
    }
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    auto f = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd dx(2 * n);
      dx << x.tail(n), ForwardDynamics(model, p, x.head(n), x.tail(n), zero);
      return dx;
    };
    Eigen::VectorXd x(2 * n);
    x << q, qd;
    const double h = 1e-3;
    double worst = 0.0;
    for (int step = 0; step < 1000; ++step) {
      const Eigen::VectorXd k1 = f(x), k2 = f(x + h / 2 * k1),
                            k3 = f(x + h / 2 * k2), k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      mj_step(m, d);
      for (int i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(d->qpos[mujoco.qpos[i]] - x(i)));
      }
    }
    std::printf("%s: 1 s RK4, largest position difference %.2e rad\n",
                name.c_str(), worst);
    EXPECT_LT(worst, 1e-8);
    EXPECT_GT((x.head(n) - q).norm(), 0.1);  // it did move
  }
}

// MJCF -> simulated log -> identify --export-mjcf -> MuJoCo: the exported
// model's torques in MuJoCo (plus its frictionloss as Coulomb friction) are
// the true ones. The source is an MJCF the toolkit wrote (PUMA 560, random
// inertias, armature, damping and frictionloss), so that the edited path
// of the export is the one taken.
TEST(MjcfWriter, IdentifyExportsAnMjcfThatGivesTheTrueTorquesInMujoco) {
  std::mt19937 rng(19);
  const RobotModel dh = testing::LoadDataset("puma560");
  const DynamicParameters truth = RandomMujocoParameters(dh, &rng);
  const std::string source = testing::UniqueTempPath("puma_source.xml");
  std::ofstream(source) << MjcfWithParameters(dh, truth);
  const RobotModel model = LoadRobotModel(source);
  ASSERT_TRUE(model.drive().rotor_inertia && model.drive().viscous &&
              model.drive().coulomb);
  DynamicParameters model_truth = *model.parameters();
  model_truth.drive.row(3).setZero();
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 23);
  const SimulatedLog sim =
      SimulateMeasurements(model, model_truth, trajectory, {}, {});
  const std::string log = testing::UniqueTempPath("puma_mjcf_log.csv");
  WriteLogCsv(log, sim.log);
  const std::string out = testing::UniqueTempPath("puma_mjcf_out");
  const std::string exported = testing::UniqueTempPath("puma_identified.xml");
  const testing::ProgramRun run = testing::RunProgram(
      "identify", log + " --model " + source + " --method ols -o " + out +
                      " --export-mjcf " + exported);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Mujoco mujoco(exported, model);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    Eigen::VectorXd theirs = mujoco.Inverse(q, qd, qdd);
    for (int i = 0; i < model.num_joints(); ++i) {
      const int dof = mujoco.dof[i];
      theirs(i) += mujoco.m->dof_frictionloss[dof] * (qd(i) > 0 ? 1 : -1);
    }
    const Eigen::VectorXd tau = InverseDynamics(model, model_truth, q, qd, qdd);
    worst = std::max(worst, (theirs - tau).lpNorm<Eigen::Infinity>() /
                                std::max(1.0, tau.lpNorm<Eigen::Infinity>()));
  }
  std::printf("identified PUMA as MJCF: worst relative torque error in "
              "MuJoCo %.2e\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// The same round trip on noisy logs: the exported MJCF's base parameters,
// which give its torques in MuJoCo (above), err from the truth no more
// than the identification's sigma says.
TEST(MjcfWriter, TheExportedEstimateIsWithinTheIdentificationsSigma) {
  std::mt19937 rng(19);
  const RobotModel dh = testing::LoadDataset("puma560");
  const DynamicParameters source_truth = RandomMujocoParameters(dh, &rng);
  const std::string source = testing::UniqueTempPath("puma_noisy_source.xml");
  std::ofstream(source) << MjcfWithParameters(dh, source_truth);
  const RobotModel model = LoadRobotModel(source);
  const DynamicParameters truth = *model.parameters();
  const JointLog trajectory =
      testing::FourierTrajectory(model, 20.0, 100.0, 5, 23);
  const int n = model.num_joints();
  std::vector<double> per_seed;
  for (int seed = 1; seed <= 10; ++seed) {
    SimulationOptions simulation;
    simulation.seed = seed;
    MeasurementNoise noise;
    noise.torque_sigma = Eigen::VectorXd::Constant(n, 0.5);
    const SimulatedLog sim =
        SimulateMeasurements(model, truth, trajectory, simulation, noise);
    IdentificationOptions options;
    options.method = EstimationMethod::kOls;
    options.physically_consistent = true;
    const IdentificationResult result = Identify(model, sim.log, options);
    ASSERT_TRUE(result.consistent && result.consistent->converged);
    const std::string exported =
        testing::UniqueTempPath("puma_noisy_" + std::to_string(seed) + ".xml");
    std::ofstream(exported)
        << MjcfWithParameters(model, result.consistent->parameters);
    const RobotModel back = LoadRobotModel(exported);
    const Eigen::MatrixXd& K = result.base.K;
    const Eigen::VectorXd error = K * model.ToVector(*back.parameters()) -
                                  K * model.ToVector(truth);
    per_seed.push_back(testing::SeedZSquared(error, result.beta_std));
  }
  const testing::MeanZSquared z = testing::TestMeanZSquared(per_seed);
  std::printf("exported MJCF against the truth: mean z^2 %.3f +- %.3f\n",
              z.mean, z.standard_error);
  // The consistency bounds may narrow the errors; they must not widen them.
  EXPECT_LT(z.t, z.critical);
}

// The hand-written arm through identify --export-mjcf on a noisy log: the
// file MuJoCo loads gives the consistent estimate's torques, keeps the
// sensor's and the finger's inertials, and splits the forearm's two joints
// into two bodies. On this log the estimate's forearm is lighter in inertia
// than the sensor the file keeps on it: the export writes an equivalent
// estimate (the same base parameters) whose forearm is the sensor plus a
// body.
TEST(MjcfWriter, TheArmsExportKeepsItsMergedBodiesAndGivesTheEstimate) {
  const std::string yaml = testing::DatasetPath("mjcf_arm/model.yaml");
  const RobotModel model = LoadRobotModel(yaml);
  const JointLog trajectory =
      testing::FourierTrajectory(model, 10.0, 100.0, 5, 31);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(model.num_joints(), 0.05);
  const SimulatedLog sim = SimulateMeasurements(
      model, *model.parameters(), trajectory, {}, noise);
  const std::string log = testing::UniqueTempPath("arm_mjcf_log.csv");
  WriteLogCsv(log, sim.log);
  const std::string out = testing::UniqueTempPath("arm_mjcf_out");
  const std::string exported = testing::UniqueTempPath("arm_identified.xml");
  const testing::ProgramRun run = testing::RunProgram(
      "identify", log + " --model " + yaml + " -o " + out +
                      " --export-mjcf " + exported);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json consistent =
      testing::ReadJson(out + "/report.json")["physically_consistent"];
  DynamicParameters estimate = model.ZeroParameters();
  for (int i = 0; i < model.num_joints(); ++i) {
    for (int k = 0; k < 10; ++k) estimate.links(k, i) = consistent["links"][i][k];
    for (int k = 0; k < 4; ++k) estimate.drive(k, i) = consistent["drive"][i][k];
  }
  const Eigen::Matrix<double, 10, Eigen::Dynamic> merged =
      model.kept_in_file();
  int lighter = 0;
  for (int i = 0; i < model.num_joints(); ++i) {
    lighter += !IsPhysicallyValid(estimate.links.col(i) - merged.col(i), 1e-9);
  }
  EXPECT_GT(lighter, 0) << "no link needs the split any more: another seed";
  Mujoco mujoco(exported, model);
  std::mt19937 rng(37);
  // The equivalent's base parameters are the estimate's within 1e-3 of
  // their std (measured here: torques within 1.5e-6 relative).
  EXPECT_LT(WorstRelativeDifference(model, WithoutCoulomb(estimate), &mujoco,
                                    &rng),
            1e-5);
  const mjModel* m = mujoco.m.get();
  EXPECT_EQ(m->body_mass[mj_name2id(m, mjOBJ_BODY, "finger")], 0.05);
  EXPECT_EQ(m->body_mass[mj_name2id(m, mjOBJ_BODY, "sensor")], 0.15);
  EXPECT_GE(mj_name2id(m, mjOBJ_BODY, "forearm_j3"), 0);
}

TEST(MjcfWriter, RefusesWhatMjcfCannotHold) {
  RobotModel model = testing::LoadDataset("puma560");
  std::mt19937 rng(17);
  const DynamicParameters valid = RandomMujocoParameters(model, &rng);
  DynamicParameters p = valid;
  p.links.col(1).setZero();
  EXPECT_THROW(MjcfWithParameters(model, p), InputError);  // massless link
  p = valid;
  p.drive(1, 0) = -0.1;
  EXPECT_THROW(MjcfWithParameters(model, p), InputError);  // negative damping
  p = valid;
  p.drive(3, 2) = 0.25;  // an offset: written in a comment
  EXPECT_NE(MjcfWithParameters(model, p).find("j3 0.25"), std::string::npos);
}

}  // namespace
}  // namespace ident
