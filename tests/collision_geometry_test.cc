// Collision geometry of meshes as description packages ship them: their
// convex hulls, the capsules fitted to them, and the exact distance
// between hulls, each against an independent computation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "ident/model/capsule.h"
#include "ident/model/capsule_fit.h"
#include "ident/model/convex_hull.h"
#include "ident/model/convex_shape.h"
#include "ident/model/internal/mesh_file.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

const fs::path kRobots = fs::path(IDENT_SHARED_DATA_DIR) /
                         "../robots/example-robot-data/robots";

// The collision meshes of the shipped descriptions (UR5 and Panda STL,
// Kinova DAE).
std::vector<fs::path> SharedMeshes() {
  std::vector<fs::path> out;
  for (const char* folder : {"ur_description/meshes/ur5/collision",
                             "panda_description/meshes/collision",
                             "kinova_description/meshes"}) {
    std::error_code error;
    for (const auto& e : fs::directory_iterator(kRobots / folder, error)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".stl" || ext == ".dae") out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

double PointToCapsule(const Capsule& c, const Eigen::Vector3d& x) {
  return ClosestPoints(c.a, c.b, x, x).distance() - c.radius;
}

// Every vertex of each mesh lies in one of its fitted capsules, and they
// hold less volume than the capsule around the mesh's bounding box (the
// shapes used before): the gain per mesh is printed.
TEST(FittedCapsules, HoldEveryVertexOfEachShippedMeshInLessVolume) {
  const std::vector<fs::path> meshes = SharedMeshes();
  if (meshes.empty()) GTEST_SKIP() << "../shared/robots is not beside this checkout";
  ASSERT_GE(meshes.size(), 25u);
  double fitted_total = 0.0, box_total = 0.0;
  for (const fs::path& mesh : meshes) {
    const std::vector<Eigen::Vector3d> vertices = MeshVertices(mesh.string());
    const ConvexHull hull = ComputeConvexHull(vertices);
    ASSERT_FALSE(hull.triangles.empty()) << mesh;
    const std::vector<Capsule> capsules = FitCapsules(hull);
    ASSERT_FALSE(capsules.empty());
    double worst = -1.0;  // the largest distance of a vertex outside all
    for (const Eigen::Vector3d& v : vertices) {
      double inside = std::numeric_limits<double>::infinity();
      for (const Capsule& c : capsules) inside = std::min(inside, PointToCapsule(c, v));
      worst = std::max(worst, inside);
    }
    EXPECT_LE(worst, 1e-9) << mesh;
    Eigen::AlignedBox3d box;
    for (const auto& v : vertices) box.extend(v);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = box.center();
    const double box_volume = CapsuleVolume(BoxCapsule(X, box.sizes()));
    double fitted = 0.0;
    for (const Capsule& c : capsules) fitted += CapsuleVolume(c);
    EXPECT_LE(fitted, box_volume * (1 + 1e-9)) << mesh;
    fitted_total += fitted;
    box_total += box_volume;
    std::printf("%-28s %6zu vertices, hull %4zu, %zu capsule(s): %.3g l, box capsule %.3g l (x%.2f)\n",
                mesh.filename().c_str(), vertices.size(), hull.vertices.size(),
                capsules.size(), fitted * 1e3, box_volume * 1e3, fitted / box_volume);
  }
  std::printf("all meshes: fitted %.3g l, box capsules %.3g l (x%.2f)\n",
              fitted_total * 1e3, box_total * 1e3, fitted_total / box_total);
  EXPECT_LT(fitted_total, 0.7 * box_total);
}

// A long shape gets capsules along it, a compact one a single capsule.
TEST(FittedCapsules, SplitALongShapeOnly) {
  auto box = [](double length) {
    std::vector<Eigen::Vector3d> corners;
    for (int c = 0; c < 8; ++c) {
      corners.emplace_back(c & 1 ? length : 0.0, c & 2 ? 0.05 : -0.05,
                           c & 4 ? 0.05 : -0.05);
    }
    return ComputeConvexHull(corners);
  };
  EXPECT_EQ(FitCapsules(box(0.1)).size(), 1u);
  // An L-shaped hull (a long bar and a block at one end) gains by pieces.
  ConvexHull l = box(0.6);
  std::vector<Eigen::Vector3d> points = l.vertices;
  for (int c = 0; c < 8; ++c) {
    points.emplace_back(c & 1 ? 0.6 : 0.45, c & 2 ? 0.25 : -0.25,
                        c & 4 ? 0.05 : -0.05);
  }
  const std::vector<Capsule> pieces = FitCapsules(ComputeConvexHull(points));
  EXPECT_GE(pieces.size(), 2u);
}

// Distance of point x to triangle abc, by its plane and its edges.
double PointTriangle(const Eigen::Vector3d& x, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  double best = std::numeric_limits<double>::infinity();
  if (n.norm() > 1e-15) {
    const Eigen::Vector3d u = n.normalized();
    const Eigen::Vector3d p = x - (x - a).dot(u) * u;
    // Inside when p is on the inner side of all three edges.
    const bool inside = (b - a).cross(p - a).dot(n) >= 0 &&
                        (c - b).cross(p - b).dot(n) >= 0 &&
                        (a - c).cross(p - c).dot(n) >= 0;
    if (inside) best = std::abs((x - a).dot(u));
  }
  for (const auto& [p, q] : {std::make_pair(a, b), std::make_pair(b, c),
                             std::make_pair(c, a)}) {
    best = std::min(best, ClosestPoints(x, x, p, q).distance());
  }
  return best;
}

// Distance of two disjoint hulls by brute force: every vertex against
// every triangle of the other, every edge against every edge.
double BruteForceHullDistance(const ConvexHull& a, const Eigen::Isometry3d& Xa,
                              const ConvexHull& b, const Eigen::Isometry3d& Xb) {
  auto placed = [](const ConvexHull& h, const Eigen::Isometry3d& X) {
    ConvexHull out = h;
    for (auto& v : out.vertices) v = X * v;
    return out;
  };
  const ConvexHull A = placed(a, Xa), B = placed(b, Xb);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [P, Q] : {std::make_pair(&A, &B), std::make_pair(&B, &A)}) {
    for (const auto& v : P->vertices) {
      for (const auto& t : Q->triangles) {
        best = std::min(best, PointTriangle(v, Q->vertices[t[0]],
                                            Q->vertices[t[1]], Q->vertices[t[2]]));
      }
    }
  }
  for (const auto& s : A.triangles) {
    for (const auto& t : B.triangles) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          best = std::min(best, ClosestPoints(A.vertices[s[i]], A.vertices[s[(i + 1) % 3]],
                                              B.vertices[t[j]], B.vertices[t[(j + 1) % 3]])
                                    .distance());
        }
      }
    }
  }
  return best;
}

TEST(ConvexDistance, EqualsABruteForceDistanceBetweenMeshHulls) {
  const std::vector<fs::path> meshes = SharedMeshes();
  if (meshes.empty()) GTEST_SKIP() << "../shared/robots is not beside this checkout";
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<size_t> pick(0, meshes.size() - 1);
  int separated = 0;
  for (int k = 0; k < 12; ++k) {
    const ConvexHull a = ComputeConvexHull(MeshVertices(meshes[pick(rng)].string()));
    const ConvexHull b = ComputeConvexHull(MeshVertices(meshes[pick(rng)].string()));
    auto pose = [&](double spread) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                       .normalized().toRotationMatrix();
      X.translation() << spread * normal(rng), spread * normal(rng), spread * normal(rng);
      return X;
    };
    const Eigen::Isometry3d Xa = pose(0.0), Xb = pose(0.25);
    ConvexShape sa, sb;
    sa.points = a.vertices;
    sb.points = b.vertices;
    const double gjk = ConvexDistance(sa, Xa, sb, Xb);
    if (gjk <= 0) continue;  // overlapping: brute force has no answer
    ++separated;
    EXPECT_NEAR(gjk, BruteForceHullDistance(a, Xa, b, Xb), 1e-9) << k;
  }
  EXPECT_GE(separated, 6);
}

TEST(ConvexDistance, MatchesClosedFormsOfSpheresCylindersAndBoxes) {
  ConvexShape sphere;  // radius 0.1 at the origin
  sphere.points = {Eigen::Vector3d::Zero()};
  sphere.radius = 0.1;
  ConvexShape cylinder;  // radius 0.2, from z = -0.5 to 0.5
  cylinder.points = {Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0, 0, 0.5)};
  cylinder.disc_radius = 0.2;
  ConvexShape box;  // the unit cube about the origin
  for (int c = 0; c < 8; ++c) {
    box.points.emplace_back(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
  }
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto at = [](double x, double y, double z) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() << x, y, z;
    return X;
  };
  EXPECT_NEAR(ConvexDistance(sphere, at(1, 2, 2), sphere, I), 3 - 0.2, 1e-12);
  // Beside the cylinder's side, above its cap, off its rim.
  EXPECT_NEAR(ConvexDistance(sphere, at(1, 0, 0.2), cylinder, I), 1 - 0.2 - 0.1, 1e-9);
  EXPECT_NEAR(ConvexDistance(sphere, at(0.1, 0, 2), cylinder, I), 1.5 - 0.1, 1e-9);
  EXPECT_NEAR(ConvexDistance(sphere, at(0.6, 0, 1.3), cylinder, I),
              std::hypot(0.4, 0.8) - 0.1, 1e-9);
  // Off the cube's face, edge and corner.
  EXPECT_NEAR(ConvexDistance(sphere, at(2, 0.1, 0.2), box, I), 1.5 - 0.1, 1e-9);
  EXPECT_NEAR(ConvexDistance(sphere, at(1.5, 1.5, 0), box, I), std::sqrt(2.0) - 0.1, 1e-9);
  EXPECT_NEAR(ConvexDistance(box, at(1.5, 1.5, 1.5), box, I), std::sqrt(3.0) * 0.5, 1e-9);
  // Overlapping shapes are at distance <= 0.
  EXPECT_LE(ConvexDistance(box, at(0.3, 0.2, 0.1), box, I), 0.0);
  EXPECT_LE(ConvexDistance(sphere, at(0, 0, 0.55), cylinder, I), 0.0);
}

}  // namespace
}  // namespace ident
