// Dynamics of kinematic trees: joints that hang from any earlier joint, not
// only from the previous one. Checked against what does not share the
// recursion over the parent array: two chains that a tree holds side by
// side, the energy balance, M(q) from unit accelerations, finite
// differences of M, and the rank of the stacked regressor by SVD.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

// A random joint: a placement up to 0.3 m away in a random orientation,
// a random axis, revolute or prismatic.
Joint RandomJoint(const std::string& name, int parent, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Joint j;
  j.name = name;
  j.parent = parent;
  j.type = u(*rng) > -0.5 ? JointType::kRevolute : JointType::kPrismatic;
  j.placement.linear() =
      Eigen::Quaterniond(u(*rng), u(*rng), u(*rng), u(*rng))
          .normalized()
          .toRotationMatrix();
  j.placement.translation() = 0.3 * Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  j.axis = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)).normalized();
  j.offset = u(*rng);
  j.limits.q_min = -1.0;
  j.limits.q_max = 1.0;
  return j;
}

// A tree of n joints, each on a random earlier joint or on the base, so
// that it branches at several depths.
RobotModel RandomTree(int n, unsigned seed, DriveModel drive = {}) {
  std::mt19937 rng(seed);
  RobotDescription d;
  d.name = "tree" + std::to_string(seed);
  d.gravity = Eigen::Vector3d(0.3, -1.2, -9.7);
  for (int i = 0; i < n; ++i) {
    const int parent =
        std::uniform_int_distribution<int>(-1, i - 1)(rng);
    d.joints.push_back(RandomJoint("j" + std::to_string(i + 1), parent, &rng));
  }
  d.drive = drive;
  return RobotModel(d);
}

// Whether a tree from RandomTree branches (some joint is not on the
// previous one), so that the tests below test a tree.
bool Branches(const RobotModel& model) { return !model.is_chain(); }

constexpr DriveModel kAllDrive{true, true, true, true};

TEST(TreeDynamics, RegressorTimesParametersIsInverseDynamics) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const RobotModel model = RandomTree(3 + seed % 9, seed, kAllDrive);
    ASSERT_TRUE(Branches(model) || model.num_joints() < 4) << seed;
    std::mt19937 rng(seed);
    const DynamicParameters p = testing::RandomParameters(model, &rng);
    const Eigen::VectorXd pi = model.ToVector(p);
    for (int k = 0; k < 5; ++k) {
      Eigen::VectorXd q, qd, qdd;
      testing::RandomState(model, &rng, &q, &qd, &qdd);
      const Eigen::VectorXd tau = InverseDynamics(model, p, q, qd, qdd);
      const Eigen::VectorXd y_pi = Regressor(model, q, qd, qdd) * pi;
      EXPECT_LT((y_pi - tau).norm(), 1e-12 * (1.0 + tau.norm()))
          << "seed " << seed << ": " << y_pi.transpose() << " vs "
          << tau.transpose();
    }
  }
}

TEST(TreeDynamics, RegressorIsZeroWhereAJointDoesNotCarryTheLink) {
  const RobotModel model = RandomTree(9, 3);
  ASSERT_TRUE(Branches(model));
  std::mt19937 rng(3);
  Eigen::VectorXd q, qd, qdd;
  testing::RandomState(model, &rng, &q, &qd, &qdd);
  const Eigen::MatrixXd Y = Regressor(model, q, qd, qdd);
  for (int i = 0; i < model.num_joints(); ++i) {
    for (int j = 0; j < model.num_joints(); ++j) {
      const double block = Y.block(j, 10 * i, 1, 10).norm();
      if (model.Supports(j, i)) {
        EXPECT_GT(block, 0.0) << "joint " << j << " link " << i;
      } else {
        EXPECT_EQ(block, 0.0) << "joint " << j << " link " << i;
      }
    }
  }
}

// Two chains a and b, and a tree whose branches are a and b with their
// joints interleaved: joint by joint, the tree's dynamics are the chains'.
TEST(TreeDynamics, TwoBranchesFromTheBaseAreTwoChainsSideBySide) {
  std::mt19937 rng(11);
  std::vector<Joint> a, b;
  for (int i = 0; i < 4; ++i) a.push_back(RandomJoint("a" + std::to_string(i), Joint::kPreviousJoint, &rng));
  for (int i = 0; i < 3; ++i) b.push_back(RandomJoint("b" + std::to_string(i), Joint::kPreviousJoint, &rng));
  auto chain = [](const std::vector<Joint>& joints) {
    RobotDescription d;
    d.name = "chain";
    d.joints = joints;
    d.drive = kAllDrive;
    return RobotModel(d);
  };
  const RobotModel chain_a = chain(a), chain_b = chain(b);
  // Tree order a0 b0 a1 b1 a2 b2 a3: where each joint of each chain went.
  const std::vector<int> at_a = {0, 2, 4, 6}, at_b = {1, 3, 5};
  RobotDescription d;
  d.name = "two arms";
  d.drive = kAllDrive;
  d.joints.resize(7);
  for (int i = 0; i < 4; ++i) {
    d.joints[at_a[i]] = a[i];
    d.joints[at_a[i]].parent = i == 0 ? Joint::kBase : at_a[i - 1];
  }
  for (int i = 0; i < 3; ++i) {
    d.joints[at_b[i]] = b[i];
    d.joints[at_b[i]].parent = i == 0 ? Joint::kBase : at_b[i - 1];
  }
  const RobotModel tree(d);
  ASSERT_FALSE(tree.is_chain());

  const DynamicParameters pa = testing::RandomParameters(chain_a, &rng);
  const DynamicParameters pb = testing::RandomParameters(chain_b, &rng);
  DynamicParameters pt = tree.ZeroParameters();
  for (int i = 0; i < 4; ++i) {
    pt.links.col(at_a[i]) = pa.links.col(i);
    pt.drive.col(at_a[i]) = pa.drive.col(i);
  }
  for (int i = 0; i < 3; ++i) {
    pt.links.col(at_b[i]) = pb.links.col(i);
    pt.drive.col(at_b[i]) = pb.drive.col(i);
  }
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(tree, &rng, &q, &qd, &qdd);
    auto pick = [](const Eigen::VectorXd& x, const std::vector<int>& at) {
      Eigen::VectorXd out(at.size());
      for (size_t i = 0; i < at.size(); ++i) out(i) = x(at[i]);
      return out;
    };
    const Eigen::VectorXd qa = pick(q, at_a), qda = pick(qd, at_a),
                          qdda = pick(qdd, at_a);
    const Eigen::VectorXd qb = pick(q, at_b), qdb = pick(qd, at_b),
                          qddb = pick(qdd, at_b);
    const Eigen::VectorXd tau = InverseDynamics(tree, pt, q, qd, qdd);
    EXPECT_TRUE(MatricesNear(pick(tau, at_a),
                             InverseDynamics(chain_a, pa, qa, qda, qdda),
                             1e-12));
    EXPECT_TRUE(MatricesNear(pick(tau, at_b),
                             InverseDynamics(chain_b, pb, qb, qdb, qddb),
                             1e-12));
    // M is the two chains' blocks, nothing between them.
    const Eigen::MatrixXd M = MassMatrix(tree, pt, q);
    const Eigen::MatrixXd Ma = MassMatrix(chain_a, pa, qa);
    const Eigen::MatrixXd Mb = MassMatrix(chain_b, pb, qb);
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) EXPECT_NEAR(M(at_a[i], at_a[j]), Ma(i, j), 1e-12);
      for (int j = 0; j < 3; ++j) EXPECT_EQ(M(at_a[i], at_b[j]), 0.0);
    }
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(M(at_b[i], at_b[j]), Mb(i, j), 1e-12);
    }
    // The end of the last joint's branch (a3) is chain a's end effector.
    const ForwardKinematicsResult fk = ForwardKinematics(tree, q);
    const ForwardKinematicsResult fka = ForwardKinematics(chain_a, qa);
    EXPECT_TRUE(MatricesNear(fk.end_effector.matrix(),
                             fka.end_effector.matrix(), 1e-14));
    EXPECT_TRUE(MatricesNear(fk.link_poses[at_b[2]].matrix(),
                             ForwardKinematics(chain_b, qb).link_poses[2].matrix(),
                             1e-14));
    const Eigen::MatrixXd J = GeometricJacobian(tree, q);
    const Eigen::MatrixXd Ja = GeometricJacobian(chain_a, qa);
    for (int i = 0; i < 4; ++i) {
      EXPECT_TRUE(MatricesNear(J.col(at_a[i]), Ja.col(i), 1e-14));
    }
    for (int i = 0; i < 3; ++i) EXPECT_EQ(J.col(at_b[i]).norm(), 0.0);
  }
  // The base parameters of the two are the chains' together.
  EXPECT_EQ(ComputeBaseParameters(tree).rank,
            ComputeBaseParameters(chain_a).rank +
                ComputeBaseParameters(chain_b).rank);
}

TEST(TreeDynamics, MassMatrixIsTheResponseToUnitAccelerations) {
  for (unsigned seed = 30; seed < 40; ++seed) {
    const RobotModel model = RandomTree(8, seed, kAllDrive);
    std::mt19937 rng(seed);
    const DynamicParameters p = testing::RandomParameters(model, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const int n = model.num_joints();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd bias = InverseDynamics(model, p, q, zero, zero);
    Eigen::MatrixXd M_columns(n, n);
    for (int k = 0; k < n; ++k) {
      M_columns.col(k) =
          InverseDynamics(model, p, q, zero, Eigen::VectorXd::Unit(n, k)) -
          bias;
    }
    const Eigen::MatrixXd M = MassMatrix(model, p, q);
    EXPECT_TRUE(MatricesNear(M, M_columns, 1e-12)) << seed;
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
  }
}

// dE/dt = qd^T (tau - tau_drive friction) with qdd from forward dynamics:
// E from M (composite bodies) and the link poses, dE/dt by central
// differences; forward dynamics from the Newton-Euler bias.
TEST(TreeDynamics, PowerBalanceAlongForwardDynamics) {
  for (unsigned seed = 50; seed < 60; ++seed) {
    const RobotModel model = RandomTree(7, seed, kAllDrive);
    std::mt19937 rng(seed);
    const DynamicParameters p = testing::RandomParameters(model, &rng);
    Eigen::VectorXd q, qd, unused;
    testing::RandomState(model, &rng, &q, &qd, &unused);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Eigen::VectorXd tau(model.num_joints());
    for (Eigen::Index i = 0; i < tau.size(); ++i) tau(i) = unit(rng);
    const Eigen::VectorXd qdd = ForwardDynamics(model, p, q, qd, tau);
    auto energy = [&](const Eigen::VectorXd& q_at,
                      const Eigen::VectorXd& qd_at) {
      return KineticEnergy(model, p, q_at, qd_at) +
             PotentialEnergy(model, p, q_at);
    };
    const double h = 1e-5;
    const double dE =
        (energy(q + h * qd + 0.5 * h * h * qdd, qd + h * qdd) -
         energy(q - h * qd + 0.5 * h * h * qdd, qd - h * qdd)) /
        (2 * h);
    const double power = qd.dot(tau - FrictionTorque(model, p, qd));
    EXPECT_NEAR(dE, power, 1e-6 * (1.0 + std::abs(power))) << seed;
  }
}

TEST(TreeDynamics, CoriolisMatrixMakesMdotMinus2CSkewAndTheBias) {
  for (unsigned seed = 70; seed < 76; ++seed) {
    const RobotModel model = RandomTree(7, seed);
    ASSERT_TRUE(Branches(model));
    std::mt19937 rng(seed);
    const DynamicParameters p = testing::RandomParameters(model, &rng);
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    const Eigen::MatrixXd C = CoriolisMatrix(model, p, q, qd);
    const double h = 1e-6;
    const Eigen::MatrixXd Mdot =
        (MassMatrix(model, p, q + h * qd) - MassMatrix(model, p, q - h * qd)) /
        (2 * h);
    const Eigen::MatrixXd N = Mdot - 2 * C;
    EXPECT_LT((N + N.transpose()).norm(), 1e-7 * (1.0 + N.norm())) << seed;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
    EXPECT_TRUE(MatricesNear(
        C * qd + GravityTorque(model, p, q) + FrictionTorque(model, p, qd),
        InverseDynamics(model, p, q, qd, zero), 1e-11))
        << seed;
  }
}

TEST(TreeDynamics, BaseParameterRankIsTheStackedRegressorsRank) {
  for (unsigned seed = 80; seed < 86; ++seed) {
    const RobotModel model = RandomTree(6 + seed % 5, seed, kAllDrive);
    const BaseParameters base = ComputeBaseParameters(model);
    // Other states, another algorithm: the SVD of the column-scaled stack.
    Eigen::MatrixXd Q, Qd, Qdd;
    RandomStates(model, 300, seed + 1000, &Q, &Qd, &Qdd);
    Eigen::MatrixXd W = ObservationMatrix(model, Q, Qd, Qdd);
    for (Eigen::Index c = 0; c < W.cols(); ++c) {
      if (W.col(c).norm() > 0) W.col(c).normalize();
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
    const Eigen::VectorXd s = svd.singularValues();
    int rank = 0;
    for (Eigen::Index k = 0; k < s.size(); ++k) rank += s(k) > 1e-8 * s(0);
    EXPECT_EQ(base.rank, rank) << seed;
    EXPECT_EQ(base.rank_spqr, rank) << seed;
    // Y pi = Y_b beta on states the base parameters never saw.
    std::mt19937 rng(seed);
    const Eigen::VectorXd pi =
        model.ToVector(testing::RandomParameters(model, &rng));
    const Eigen::MatrixXd W_raw = ObservationMatrix(model, Q, Qd, Qdd);
    EXPECT_LT((W_raw * pi - BaseRegressor(base, W_raw) * (base.K * pi)).norm(),
              1e-9 * (W_raw * pi).norm())
        << seed;
  }
}

TEST(TreeDynamics, ModelRefusesAParentAfterTheJointAndATwiceUsedName) {
  RobotDescription d;
  d.name = "bad";
  std::mt19937 rng(1);
  d.joints = {RandomJoint("a", Joint::kBase, &rng),
              RandomJoint("b", 2, &rng), RandomJoint("c", 0, &rng)};
  const auto refused = [&](const std::string& message) {
    EXPECT_THAT([&] { RobotModel model(d); },
                ::testing::ThrowsMessage<InputError>(::testing::StrEq(message)));
  };
  refused("model 'bad': joint 'b' parent: expected the base or an earlier "
          "joint (1..1), got joint 3");
  d.joints[1].parent = 0;
  d.joints[2].name = "a";
  refused("model 'bad': joint 'a': expected each joint name once, got it "
          "for joints 1 and 3");
}

// A URDF thousands of links deep, branching at its root, is read (an
// explicit stack, not recursion) with its joints in the documented order.
TEST(TreeDynamics, AUrdfThousandsOfLinksDeepIsRead) {
  constexpr int kDepth = 6000;
  std::string urdf = "<robot name=\"deep\"><link name=\"l0\"/><link name=\"side\"/>"
                     "<joint name=\"a_side\" type=\"revolute\"><parent link=\"l0\"/>"
                     "<child link=\"side\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  for (int i = 1; i <= kDepth; ++i) {
    const std::string k = std::to_string(i), p = std::to_string(i - 1);
    urdf += "<link name=\"l" + k + "\"/><joint name=\"j" + k +
            "\" type=\"" + (i % 3 ? "fixed" : "revolute") +
            "\"><parent link=\"l" + p + "\"/><child link=\"l" + k +
            "\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"0 1 0\"/>"
            "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  }
  urdf += "</robot>";
  const std::string path = testing::UniqueTempPath("deep.urdf");
  std::ofstream(path) << urdf;
  const RobotModel model = LoadRobotModel(path);
  ASSERT_EQ(model.num_joints(), 1 + kDepth / 3);
  EXPECT_EQ(model.joint(0).name, "a_side");
  EXPECT_EQ(model.parent(1), -1);
  EXPECT_EQ(model.parent(model.num_joints() - 1), model.num_joints() - 2);
}

// Baxter as a user brings it (../shared/robots): two 7-joint arms and a
// head pan joint on a fixed torso, two prismatic fingers per gripper.
const std::string kBaxter =
    std::string(IDENT_SHARED_DATA_DIR) +
    "/../robots/example-robot-data/robots/baxter_description/urdf/baxter.urdf";

RobotModel LoadBaxter(const ModelLoadOptions& options = {}) {
  return LoadRobotModel(kBaxter, options);
}

TEST(Baxter, IsATreeOfItsNineteenMovingJointsInNameOrder) {
  if (!std::filesystem::exists(kBaxter)) GTEST_SKIP() << "no ../shared/robots";
  const RobotModel baxter = LoadBaxter();
  ASSERT_EQ(baxter.num_joints(), 19);
  const std::vector<std::string> order = {
      "head_pan", "left_s0", "left_s1", "left_e0", "left_e1", "left_w0",
      "left_w1", "left_w2", "l_gripper_l_finger_joint",
      "l_gripper_r_finger_joint", "right_s0", "right_s1", "right_e0",
      "right_e1", "right_w0", "right_w1", "right_w2",
      "r_gripper_l_finger_joint", "r_gripper_r_finger_joint"};
  for (int i = 0; i < 19; ++i) EXPECT_EQ(baxter.joint(i).name, order[i]);
  EXPECT_EQ(baxter.parent(0), -1);   // head_pan on the torso (the base)
  EXPECT_EQ(baxter.parent(1), -1);   // left_s0 too
  EXPECT_EQ(baxter.parent(8), 7);    // a left finger on left_w2
  EXPECT_EQ(baxter.parent(9), 7);    // and the other
  EXPECT_EQ(baxter.parent(10), -1);  // right_s0
  EXPECT_EQ(baxter.joint(8).type, JointType::kPrismatic);
  EXPECT_TRUE(baxter.held_joints().empty());

  // Y pi = inverse dynamics with the URDF's inertias and with random ones.
  std::mt19937 rng(19);
  // Y carries the drive terms the model has (viscous: the URDF's damping).
  for (const DynamicParameters& p :
       {*baxter.parameters(),
        baxter.FromVector(
            baxter.ToVector(testing::RandomParameters(baxter, &rng)))}) {
    for (int k = 0; k < 10; ++k) {
      Eigen::VectorXd q, qd, qdd;
      testing::RandomState(baxter, &rng, &q, &qd, &qdd);
      const Eigen::VectorXd tau = InverseDynamics(baxter, p, q, qd, qdd);
      EXPECT_LT((Regressor(baxter, q, qd, qdd) * baxter.ToVector(p) - tau)
                    .norm(),
                1e-12 * tau.norm());
    }
  }
}

// The arms, the head: parts on a fixed torso that share no parameter, so
// that the tree's base parameters are the chains' together.
TEST(Baxter, BaseParametersAreTheArmsAndTheHeadTogether) {
  if (!std::filesystem::exists(kBaxter)) GTEST_SKIP() << "no ../shared/robots";
  ModelLoadOptions fifteen;
  fifteen.joints = "head_pan,left_*,right_*";
  const RobotModel baxter = LoadBaxter(fifteen);
  ASSERT_EQ(baxter.num_joints(), 15);
  EXPECT_EQ(baxter.held_joints().size(), 4u);  // the fingers
  auto rank_to = [](const std::string& tip) {
    ModelLoadOptions chain;
    chain.tip_link = tip;
    return ComputeBaseParameters(LoadBaxter(chain)).rank;
  };
  const int left = rank_to("left_gripper"), right = rank_to("right_gripper"),
            head = rank_to("head");
  const BaseParameters base = ComputeBaseParameters(baxter);
  EXPECT_EQ(base.rank, left + right + head);
  EXPECT_EQ(base.rank_pivoted_qr, base.rank);
  EXPECT_EQ(base.rank_spqr, base.rank);
  EXPECT_TRUE(base.spqr_same_span);
  // The arms mirror each other; the head pan turns about the vertical, so
  // that only its Izz and (the URDF gives damping) fv act.
  EXPECT_EQ(left, right);
  EXPECT_EQ(head, 2);
}

}  // namespace
}  // namespace ident
