#include "excitation/self_collision.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <array>

#include "excitation/excitation_design.h"
#include "excitation/trajectory_quality.h"
#include "ident/estimation/base_parameters.h"
#include "ident/model/internal/mesh_file.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = testing::UniqueTempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The distance of two segments by brute force over a fine grid of their
// parameters, refined around the best cell: an independent check.
double BruteForceDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  double best = std::numeric_limits<double>::infinity();
  double s_best = 0, t_best = 0;
  constexpr int kSteps = 400;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      const double s = double(i) / kSteps, t = double(j) / kSteps;
      const double d = ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm();
      if (d < best) best = d, s_best = s, t_best = t;
    }
  }
  for (int i = -kSteps; i <= kSteps; ++i) {
    for (int j = -kSteps; j <= kSteps; ++j) {
      const double s = std::clamp(s_best + double(i) / (kSteps * kSteps), 0.0, 1.0);
      const double t = std::clamp(t_best + double(j) / (kSteps * kSteps), 0.0, 1.0);
      best = std::min(best,
                      ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm());
    }
  }
  return best;
}

TEST(ClosestPoints, AgreeWithABruteForceSearch) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  auto point = [&] { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)); };
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d p0 = point(), p1 = point(), q0 = point();
    // Every fifth pair parallel, every seventh a point against a segment.
    Eigen::Vector3d q1 = k % 5 == 0 ? q0 + 0.7 * (p1 - p0) : point();
    if (k % 7 == 0) q1 = q0;
    const SegmentClosestPoints c = ClosestPoints(p0, p1, q0, q1);
    EXPECT_NEAR(c.distance(), BruteForceDistance(p0, p1, q0, q1), 1e-6) << k;
    // The points lie on their segments.
    EXPECT_NEAR((c.on_p - p0).norm() + (p1 - c.on_p).norm(), (p1 - p0).norm(),
                1e-9);
    EXPECT_NEAR((c.on_q - q0).norm() + (q1 - c.on_q).norm(), (q1 - q0).norm(),
                1e-9);
  }
}

// Whether capsule c contains point x.
bool Contains(const Capsule& c, const Eigen::Vector3d& x,
              double tolerance = 1e-12) {
  return ClosestPoints(c.a, c.b, x, x).distance() <= c.radius + tolerance;
}

TEST(BoundingCapsules, ContainTheirShapes) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
                   .toRotationMatrix();
  X.translation() << 0.1, -0.2, 0.3;
  const Eigen::Vector3d sizes(0.1, 0.4, 0.06);
  const Capsule box = BoxCapsule(X, sizes);
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d local(corner & 1 ? 0.05 : -0.05, corner & 2 ? 0.2 : -0.2,
                                corner & 4 ? 0.03 : -0.03);
    EXPECT_TRUE(Contains(box, X * local)) << corner;
  }
  // Not much larger: the width is the cross-section's diagonal.
  EXPECT_NEAR(box.radius, std::hypot(0.05, 0.03), 1e-12);
  const Capsule cylinder = CylinderCapsule(X, 0.05, 0.3);
  for (int k = 0; k < 16; ++k) {
    const double angle = 2 * M_PI * k / 16;
    for (double z : {-0.15, 0.15}) {
      EXPECT_TRUE(Contains(
          cylinder, X * Eigen::Vector3d(0.05 * std::cos(angle),
                                        0.05 * std::sin(angle), z)));
    }
  }
  const Capsule sphere = SphereCapsule(X, 0.2);
  EXPECT_TRUE(Contains(sphere, X * Eigen::Vector3d(0, 0.2, 0)));
  EXPECT_FALSE(Contains(sphere, X * Eigen::Vector3d(0, 0.21, 0)));
}

// An ASCII STL of the box [x0, x1] x [-h, h] x [-h, h]: 12 triangles.
std::string BoxStl(double x0, double x1, double h) {
  const double x[2] = {x0, x1};
  auto corner = [&](int c) {
    std::ostringstream v;
    v << "vertex " << x[c & 1] << " " << ((c & 2) ? h : -h) << " "
      << ((c & 4) ? h : -h) << "\n";
    return v.str();
  };
  // Each face as two triangles of corner numbers (bit 0 x, 1 y, 2 z).
  const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  std::string text = "solid box\n";
  for (const auto& f : faces) {
    for (const auto& t : {std::array<int, 3>{f[0], f[1], f[2]},
                          std::array<int, 3>{f[0], f[2], f[3]}}) {
      text += "facet normal 0 0 0\nouter loop\n" + corner(t[0]) +
              corner(t[1]) + corner(t[2]) + "endloop\nendfacet\n";
    }
  }
  return text + "endsolid box\n";
}

TEST(MeshVertices, ReadsStlObjAndColladaInMetres) {
  // One triangle (0,0,0) (1,2,0) (0,-1,3) in each format.
  std::string binary(84 + 50, '\0');
  const std::uint32_t one = 1;
  std::memcpy(&binary[80], &one, 4);
  const float v[9] = {0, 0, 0, 1, 2, 0, 0, -1, 3};
  std::memcpy(&binary[84 + 12], v, sizeof v);
  const std::string ascii =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 2 0\n"
      "vertex 0 -1 3\nendloop\nendfacet\nendsolid t\n";
  const std::string obj = "# t\nv 0 0 0\nv 1 2 0\nv 0 -1 3\nf 1 2 3\n";
  // COLLADA in millimetres and Z_UP: read in metres, and not turned.
  const std::string dae = R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
 <library_geometries><geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="9">0 0 0 1000 2000 0 0 -1000 3000</float_array>
   <technique_common><accessor source="#pa" count="3" stride="3">
    <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
   </accessor></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n">
  <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>)";
  for (const auto& [name, text] :
       {std::pair<std::string, std::string>{"b.stl", binary},
        {"a.STL", ascii},
        {"o.obj", obj},
        {"c.dae", dae}}) {
    Eigen::AlignedBox3d box;
    for (const auto& p : MeshVertices(WriteFile(name, text))) box.extend(p);
    EXPECT_LT((box.min() - Eigen::Vector3d(0, -1, 0)).norm(), 1e-6) << name;
    EXPECT_LT((box.max() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-6) << name;
  }
  const std::string bad = WriteFile("m.dae", "<COLLADA/>");
  try {
    MeshVertices(bad);
    FAIL() << "an empty COLLADA file was read";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith(bad + ": expected"));
  }
}

// Two revolute joints about z, 0.5 m apart along x: a base with a box, link
// 1 with a cylinder and a fixed child with a sphere, link 2 with an STL mesh
// found through package://.
constexpr const char* kCollisionUrdf = R"(<robot name='caps'>
  <link name='base'><collision><origin xyz='0 0 -0.1'/>
    <geometry><box size='0.2 0.2 0.1'/></geometry></collision></link>
  <link name='l1'><inertial><mass value='1'/><origin xyz='0.25 0 0'/>
    <inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/>
    </inertial><collision><origin xyz='0.25 0 0' rpy='0 1.5707963267948966 0'/>
    <geometry><cylinder radius='0.04' length='0.5'/></geometry></collision></link>
  <link name='l1_sensor'><collision><geometry><sphere radius='0.03'/>
    </geometry></collision></link>
  <link name='l2'><inertial><mass value='1'/><origin xyz='0.2 0 0'/>
    <inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/>
    </inertial><collision><geometry>
    <mesh filename='package://caps_description/meshes/l2.stl' scale='2 1 1'/>
    </geometry></collision></link>
  <joint name='j1' type='revolute'><parent link='base'/><child link='l1'/>
    <axis xyz='0 0 1'/><limit lower='-2' upper='2' effort='10' velocity='2'/></joint>
  <joint name='s' type='fixed'><parent link='l1'/><child link='l1_sensor'/>
    <origin xyz='0.1 0 0.05'/></joint>
  <joint name='j2' type='revolute'><parent link='l1'/><child link='l2'/>
    <origin xyz='0.5 0 0'/><axis xyz='0 0 1'/>
    <limit lower='-2' upper='2' effort='10' velocity='2'/></joint>
</robot>)";

TEST(UrdfCollision, BoundsEveryShapeOnItsBody) {
  namespace fs = std::filesystem;
  const fs::path root = testing::UniqueTempPath("caps_ws");
  fs::create_directories(root / "caps_description" / "meshes");
  fs::create_directories(root / "caps_description" / "urdf");
  // An ASCII STL spanning x in [0, 0.2] (0.4 after scaling), y and z +-0.02.
  std::ofstream(root / "caps_description" / "meshes" / "l2.stl")
      << BoxStl(0.0, 0.2, 0.02);
  const fs::path urdf = root / "caps_description" / "urdf" / "caps.urdf";
  std::ofstream(urdf) << kCollisionUrdf;
  ModelLoadOptions to_l2;
  to_l2.tip_link = "l2";
  to_l2.collision_meshes = true;
  const RobotModel model = LoadRobotModel(urdf.string(), to_l2);
  ASSERT_TRUE(model.collision_error().empty()) << model.collision_error();
  ASSERT_EQ(model.collision().size(), 4u);
  std::vector<int> bodies;
  for (const Capsule& c : model.collision()) bodies.push_back(c.body);
  EXPECT_THAT(bodies, ::testing::UnorderedElementsAre(0, 1, 1, 2));
  for (const Capsule& c : model.collision()) {
    if (c.body == 0) {  // the box: 0.2 along x (or y), below the origin
      EXPECT_NEAR(c.a.z(), -0.1, 1e-12);
      EXPECT_NEAR(c.radius, std::hypot(0.1, 0.05), 1e-12);
    } else if (c.body == 2) {  // the mesh: from x = 0 to 0.4 in link 2
      // (STL stores floats: the corners are within 1e-8 of these.)
      for (int corner = 0; corner < 8; ++corner) {
        EXPECT_TRUE(Contains(c, Eigen::Vector3d(corner & 1 ? 0.4 : 0.0,
                                                corner & 2 ? 0.02 : -0.02,
                                                corner & 4 ? 0.02 : -0.02),
                             1e-8))
            << corner;
      }
      // The least volume has a radius a little over the cross-section's
      // half diagonal (a shorter segment pays for it).
      EXPECT_GE(c.radius, std::hypot(0.02, 0.02) - 1e-8);
      EXPECT_LE(c.radius, 1.01 * std::hypot(0.02, 0.02));
    } else if (c.radius == 0.03) {  // the sensor's sphere, fixed to link 1
      EXPECT_TRUE(c.a.isApprox(Eigen::Vector3d(0.1, 0, 0.05)));
    } else {  // the cylinder, turned along x
      EXPECT_NEAR(std::min(c.a.x(), c.b.x()), 0.0, 1e-9);
      EXPECT_NEAR(std::max(c.a.x(), c.b.x()), 0.5, 1e-9);
    }
  }
  // A mesh that cannot be found leaves the model loadable, and the
  // self-collision check names it.
  std::string missing = kCollisionUrdf;
  missing.replace(missing.find("l2.stl"), 6, "nowhere.stl");
  const std::string broken = (root / "broken.urdf").string();
  std::ofstream(broken) << missing;
  const RobotModel without = LoadRobotModel(broken, to_l2);
  try {
    SelfCollisionFromModel(without, 0.0);
    FAIL() << "a missing mesh went unnoticed";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("nowhere.stl"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'l2'"));
  }
}

// package:// as ROS resolves it: ROS_PACKAGE_PATH (a folder holding the
// package, or one level above it), then AMENT_PREFIX_PATH/share, then the
// URDF's own folders. Two copies of the mesh of different lengths tell
// which one was found.
TEST(UrdfCollision, PackagePathsAreSearchedAsRosDoes) {
  namespace fs = std::filesystem;
  const fs::path root = testing::UniqueTempPath("packages");
  auto mesh = [&](const fs::path& package, double length) {
    fs::create_directories(package / "meshes");
    std::ofstream(package / "meshes" / "l2.stl") << BoxStl(0.0, length, 0.02);
  };
  mesh(root / "ros1" / "src" / "caps_description", 0.1);
  mesh(root / "ros2" / "share" / "caps_description", 0.3);
  fs::create_directories(root / "alone");
  const fs::path urdf = root / "alone" / "caps.urdf";
  std::ofstream(urdf) << kCollisionUrdf;
  ModelLoadOptions to_l2;
  to_l2.tip_link = "l2";
  to_l2.collision_meshes = true;
  // The hull of link 2's mesh reaches x = 2 * length (the mesh's scale).
  auto reach = [&]() -> double {
    const RobotModel model = LoadRobotModel(urdf.string(), to_l2);
    if (!model.collision_error().empty()) return -1.0;
    double x = -2.0;
    for (const ConvexShape& s : model.collision_hulls()) {
      if (s.body != 2) continue;
      for (const auto& p : s.points) x = std::max(x, p.x());
    }
    return x;
  };
  const char* ros = std::getenv("ROS_PACKAGE_PATH");
  const char* ament = std::getenv("AMENT_PREFIX_PATH");
  const std::string saved_ros = ros ? ros : "", saved_ament = ament ? ament : "";
  unsetenv("ROS_PACKAGE_PATH");
  unsetenv("AMENT_PREFIX_PATH");
  EXPECT_EQ(reach(), -1.0);  // found nowhere
  setenv("AMENT_PREFIX_PATH", ("/nowhere:" + (root / "ros2").string()).c_str(), 1);
  const double ament_reach = reach();
  setenv("ROS_PACKAGE_PATH", (root / "ros1").string().c_str(), 1);  // one level up
  const double ros_reach = reach();
  setenv("ROS_PACKAGE_PATH", (root / "ros1" / "src").string().c_str(), 1);
  const double ros_direct = reach();
  if (ros) setenv("ROS_PACKAGE_PATH", saved_ros.c_str(), 1); else unsetenv("ROS_PACKAGE_PATH");
  if (ament) setenv("AMENT_PREFIX_PATH", saved_ament.c_str(), 1); else unsetenv("AMENT_PREFIX_PATH");
  EXPECT_NEAR(ament_reach, 0.6, 1e-6);
  EXPECT_NEAR(ros_reach, 0.2, 1e-6);  // before AMENT_PREFIX_PATH
  EXPECT_NEAR(ros_direct, 0.2, 1e-6);
  fs::remove_all(root);
}

TEST(ModelFile, ReadsCollisionCapsulesPerJointAndForTheBase) {
  const RobotModel model = testing::LoadDataset("panda");
  ASSERT_EQ(model.collision().size(), 8u);
  // In body order, though the file gives the base's last.
  EXPECT_EQ(model.collision()[0].body, 0);
  EXPECT_DOUBLE_EQ(model.collision()[0].radius, 0.09);
  EXPECT_EQ(model.collision()[1].body, 1);
  EXPECT_EQ(model.collision()[7].body, 7);
  EXPECT_TRUE(model.collision()[7].b.isApprox(Eigen::Vector3d(0, 0, 0.10)));
  EXPECT_DOUBLE_EQ(model.collision()[7].radius, 0.045);
}

// Self-collision pairs: never neighbours; pairs whose capsules always
// overlap are left out and named.
TEST(SelfCollision, SkipsNeighboursAndLeavesOutPairsThatAlwaysTouch) {
  RobotDescription d = testing::LoadDataset("panda").description();
  const RobotModel panda(d);
  const SelfCollisionLimits limits = SelfCollisionFromModel(panda, 0.0);
  for (const auto& [a, b] : BodyPairs(limits)) EXPECT_GE(b - a, 2);
  EXPECT_EQ(BodyPairs(limits).size(), 21u);  // 8 bodies: 28 pairs - 7 neighbours
  EXPECT_TRUE(limits.always_touching.empty());
  // A fat forearm (link 5) swallows link 7 in every state.
  ASSERT_EQ(d.collision[5].body, 5);
  d.collision[5].radius = 0.4;
  const SelfCollisionLimits fat = SelfCollisionFromModel(RobotModel(d), 0.0);
  EXPECT_THAT(fat.always_touching,
              ::testing::Contains(std::make_pair(5, 7)));
  for (const auto& pair : BodyPairs(fat)) {
    EXPECT_NE(pair, std::make_pair(5, 7));
  }
}

// The penalty's gradient in q against central differences, with a minimum
// distance large enough that several pairs are inside it.
TEST(SelfCollision, PenaltyGradientMatchesFiniteDifferences) {
  const RobotModel model = testing::LoadDataset("panda");
  const SelfCollisionLimits limits = SelfCollisionFromModel(model, 0.12);
  std::mt19937 rng(5);
  int active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, qd, qdd;
    testing::RandomState(model, &rng, &q, &qd, &qdd);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(7);
    const double p = SelfCollisionPenalty(model, limits,
                                          ForwardKinematics(model, q), 0.01,
                                          0.1, g);
    if (p == 0) continue;
    ++active;
    constexpr double h = 1e-6;
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd plus = q, minus = q, unused = Eigen::VectorXd::Zero(7);
      plus(i) += h;
      minus(i) -= h;
      const double fd =
          (SelfCollisionPenalty(model, limits, ForwardKinematics(model, plus),
                                0.01, 0.1, unused) -
           SelfCollisionPenalty(model, limits, ForwardKinematics(model, minus),
                                0.01, 0.1, unused)) /
          (2 * h);
      EXPECT_NEAR(g(i), fd, 1e-5 * std::max(1.0, std::abs(fd)))
          << "trial " << trial << " joint " << i;
    }
  }
  EXPECT_GE(active, 10);
}

}  // namespace
}  // namespace ident

namespace ident {
namespace {

constexpr double kLinkDistance = 0.05;  // m

// The Panda's unconstrained design brings two of its links closer than
// the asked distance; with self-collision kept, every pair stays apart on
// the dense grid, at a reported cost in condition number.
TEST(SelfCollisionDesign, KeepsLinksApartThatTheUnconstrainedDesignBrings) {
  const RobotModel model = testing::LoadDataset("panda");
  ExcitationOptions options;
  options.restarts = 1;
  options.max_iterations = 60;
  options.grid = 100;
  options.period = 10.0;
  WorkspaceLimits apart;
  apart.self_collision = SelfCollisionFromModel(model, kLinkDistance);
  const ExcitationResult free = DesignExcitation(model, options);
  const double free_margin =
      CheckWorkspace(model, apart, free.trajectory, 10000).self_collision;
  std::printf("free margin %.4f\n", free_margin);
  EXPECT_LT(free_margin, -0.01);
  options.workspace = apart;
  const ExcitationResult kept = DesignExcitation(model, options);
  const double kept_margin =
      CheckWorkspace(model, apart, kept.trajectory, 10000).self_collision;
  std::printf("kept margin %.4f\n", kept_margin);
  EXPECT_GE(kept_margin, 0.0);
  EXPECT_TRUE(CheckLimits(model, kept.trajectory, 10000).Holds());
  const BaseParameters base = ComputeBaseParameters(model);
  const double cond_free =
      EvaluateTrajectory(model, base, free.trajectory.Sample(100))
          .condition_number;
  const double cond_kept =
      EvaluateTrajectory(model, base, kept.trajectory.Sample(100))
          .condition_number;
  std::printf("condition number: %.3f unconstrained, %.3f kept apart (x%.3f)\n",
              cond_free, cond_kept, cond_kept / cond_free);
  EXPECT_LT(cond_kept, 2.0 * cond_free);
}

}  // namespace
}  // namespace ident
