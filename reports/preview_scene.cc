#include "reports/preview_scene.h"

#include <cmath>
#include <limits>
#include <vector>

#include "ident/dynamics/kinematics.h"
#include "ident/model/convex_hull.h"

namespace ident {
namespace {

// Hull vertices are drawn, not measured: 1 µm is below any pixel.
constexpr double kVertexResolution = 1e-6;
// Points on a swept disc's rim and on a grown shape's ball, for its hull.
constexpr int kRimPoints = 24;
constexpr int kBallPoints = 48;

nlohmann::json ColumnMajor(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d m = X.matrix();
  return std::vector<double>(m.data(), m.data() + 16);
}

nlohmann::json Xyz(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Two unit vectors that make an orthonormal frame with `axis`.
std::pair<Eigen::Vector3d, Eigen::Vector3d> Across(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u = axis.unitOrthogonal();
  return {u, axis.normalized().cross(u)};
}

// A shape's surface, sampled: its points, each swept by the disc and grown
// by the ball, so that the hull of the samples is the shape to within
// the sampling.
std::vector<Eigen::Vector3d> SurfaceSamples(const ConvexShape& shape) {
  std::vector<Eigen::Vector3d> rim = {Eigen::Vector3d::Zero()};
  if (shape.disc_radius > 0) {
    rim.clear();
    const auto [u, v] = Across(shape.disc_axis);
    for (int k = 0; k < kRimPoints; ++k) {
      const double a = 2 * M_PI * k / kRimPoints;
      rim.push_back(shape.disc_radius * (std::cos(a) * u + std::sin(a) * v));
    }
  }
  std::vector<Eigen::Vector3d> ball = {Eigen::Vector3d::Zero()};
  if (shape.radius > 0) {
    ball.clear();
    // A Fibonacci sphere: evenly spread directions.
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < kBallPoints; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / kBallPoints;
      const double r = std::sqrt(1.0 - z * z);
      ball.push_back(shape.radius *
                     Eigen::Vector3d(r * std::cos(golden * k),
                                     r * std::sin(golden * k), z));
    }
  }
  std::vector<Eigen::Vector3d> samples;
  samples.reserve(shape.points.size() * rim.size() * ball.size());
  for (const Eigen::Vector3d& p : shape.points) {
    for (const Eigen::Vector3d& r : rim) {
      for (const Eigen::Vector3d& b : ball) samples.push_back(p + r + b);
    }
  }
  return samples;
}

// One drawn shape: a capsule (a sphere) as three.js builds it, anything
// else as its hull's triangles.
nlohmann::json ShapeJson(const ConvexShape& shape) {
  nlohmann::json j = {{"body", shape.body}};
  if (shape.disc_radius == 0 && shape.radius > 0 && !shape.points.empty() &&
      shape.points.size() <= 2) {
    j["capsule"] = {{"a", Xyz(shape.points.front())},
                    {"b", Xyz(shape.points.back())},
                    {"radius", shape.radius}};
    return j;
  }
  const ConvexHull hull = ComputeConvexHull(SurfaceSamples(shape));
  std::vector<double> vertices;
  for (const Eigen::Vector3d& v : hull.vertices) {
    for (int c = 0; c < 3; ++c) {
      vertices.push_back(std::round(v(c) / kVertexResolution) *
                         kVertexResolution);
    }
  }
  std::vector<int> triangles;
  for (const auto& t : hull.triangles) triangles.insert(triangles.end(), t.begin(), t.end());
  j["hull"] = {{"vertices", vertices}, {"triangles", triangles}};
  return j;
}

// The closest body pair at fk and its capsules' nearest surface points
// (world frame): the pair's index in `pairs`, the distance, the points.
struct ClosestPair {
  int pair = -1;
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d on_a = Eigen::Vector3d::Zero(), on_b = Eigen::Vector3d::Zero();
};

ClosestPair ClosestBodyPair(const RobotModel& model,
                            const SelfCollisionLimits& limits,
                            const std::vector<std::pair<int, int>>& pairs,
                            const ForwardKinematicsResult& fk) {
  auto pose = [&](int body) {
    return body == 0 ? model.base() : model.base() * fk.link_poses[body - 1];
  };
  ClosestPair best;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const auto [a, b] = pairs[p];
    for (const Capsule& ca : limits.capsules) {
      if (ca.body != a) continue;
      for (const Capsule& cb : limits.capsules) {
        if (cb.body != b) continue;
        const SegmentClosestPoints c =
            ClosestPoints(pose(a) * ca.a, pose(a) * ca.b, pose(b) * cb.a,
                          pose(b) * cb.b);
        const double d = c.distance() - ca.radius - cb.radius;
        if (d >= best.distance) continue;
        // From the segments' closest points out to the surfaces.
        const Eigen::Vector3d across = c.on_q - c.on_p;
        const Eigen::Vector3d dir = across.norm() > 0
                                        ? Eigen::Vector3d(across.normalized())
                                        : Eigen::Vector3d::UnitZ();
        best = {static_cast<int>(p), d, c.on_p + ca.radius * dir,
                c.on_q - cb.radius * dir};
      }
    }
  }
  return best;
}

}  // namespace

nlohmann::json PreviewSceneData(const RobotModel& model,
                                const SelfCollisionLimits* self_collision,
                                const JointLog& log, Eigen::Index stride) {
  const int n = model.num_joints();
  nlohmann::json scene;
  scene["base"] = ColumnMajor(model.base());
  scene["tool"] = ColumnMajor(model.tool());
  for (int i = 0; i < n; ++i) {
    const Joint& joint = model.joint(i);
    scene["joints"].push_back(
        {{"name", joint.name},
         {"prismatic", joint.type == JointType::kPrismatic},
         {"parent", model.parent(i)},
         {"placement", ColumnMajor(joint.placement)},
         {"axis", Xyz(joint.axis)},
         {"offset", joint.offset},
         {"link_offset", ColumnMajor(joint.link_offset)}});
  }
  for (int body = 0; body <= n; ++body) {
    scene["bodies"].push_back(model.body_name(body));
  }
  scene["shapes"] = nlohmann::json::array();
  // The shapes that were read, and why others are missing.
  for (const ConvexShape& shape : model.collision_hulls()) {
    scene["shapes"].push_back(ShapeJson(shape));
  }
  if (!model.collision_error().empty()) {
    scene["missing_shapes"] = model.collision_error();
  }
  const std::vector<std::pair<int, int>> pairs =
      self_collision != nullptr ? BodyPairs(*self_collision)
                                : std::vector<std::pair<int, int>>{};
  if (!pairs.empty()) {
    nlohmann::json closest = {{"pairs", pairs}};
    std::vector<int> index;
    std::vector<double> distance, on_a, on_b;
    for (Eigen::Index k = 0; k < log.num_samples(); k += stride) {
      const ClosestPair c = ClosestBodyPair(
          model, *self_collision, pairs,
          ForwardKinematics(model, log.q.row(k).transpose()));
      index.push_back(c.pair);
      distance.push_back(c.distance);
      on_a.insert(on_a.end(), c.on_a.data(), c.on_a.data() + 3);
      on_b.insert(on_b.end(), c.on_b.data(), c.on_b.data() + 3);
    }
    closest["pair"] = index;
    closest["distance"] = distance;
    closest["on_a"] = on_a;
    closest["on_b"] = on_b;
    scene["closest"] = closest;
  }
  return scene;
}

}  // namespace ident
