#include "ident/model/capsule_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ident {
namespace {

// Smallest circle around 2-D points (Welzl's algorithm, iterative: the
// points are taken in a fixed shuffled order, so expected linear time).
struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = -1.0;
  bool Contains(const Eigen::Vector2d& p) const {
    return (p - centre).norm() <= radius * (1 + 1e-12) + 1e-15;
  }
};
Circle Through(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {(a + b) / 2, (a - b).norm() / 2};
}
Circle Through(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
               const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-300) {  // collinear: the widest pair
    Circle best = Through(a, b);
    for (const Circle& k : {Through(a, c), Through(b, c)}) {
      if (k.radius > best.radius) best = k;
    }
    return best;
  }
  const Eigen::Vector2d u(
      (ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm()) / d,
      (ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm()) / d);
  return {a + u, u.norm()};
}
Circle SmallestCircle(std::vector<Eigen::Vector2d> p) {
  // A fixed permutation (a linear congruential walk) keeps results the same
  // run to run.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (size_t i = p.size(); i > 1; --i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(p[i - 1], p[(state >> 33) % i]);
  }
  Circle c;
  for (size_t i = 0; i < p.size(); ++i) {
    if (c.Contains(p[i])) continue;
    c = {p[i], 0.0};
    for (size_t j = 0; j < i; ++j) {
      if (c.Contains(p[j])) continue;
      c = Through(p[i], p[j]);
      for (size_t k = 0; k < j; ++k) {
        if (!c.Contains(p[k])) c = Through(p[i], p[j], p[k]);
      }
    }
  }
  return c;
}

// The smallest capsule with axis direction u around points: the axis
// through the centre of their smallest enclosing circle across u, and the
// radius (at least that circle's) that gives the least volume.
Capsule CapsuleAlong(const std::vector<Eigen::Vector3d>& points,
                     Eigen::Vector3d u) {
  u.normalize();
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  std::vector<Eigen::Vector2d> across(points.size());
  std::vector<double> along(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    across[i] << points[i].dot(e1), points[i].dot(e2);
    along[i] = points[i].dot(u);
  }
  const Circle circle = SmallestCircle(across);
  std::vector<double> radial(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    radial[i] = (across[i] - circle.centre).norm();
  }
  const double r0 = std::max(circle.radius, 0.0);
  // The segment [s0, s1] that a radius r needs: each point within r of it.
  auto segment = [&](double r) {
    double s0 = std::numeric_limits<double>::infinity(), s1 = -s0;
    for (size_t i = 0; i < points.size(); ++i) {
      const double h = std::sqrt(std::max(0.0, r * r - radial[i] * radial[i]));
      s0 = std::min(s0, along[i] + h);
      s1 = std::max(s1, along[i] - h);
    }
    if (s1 < s0) s0 = s1 = (s0 + s1) / 2;  // a sphere would do
    return std::make_pair(s0, s1);
  };
  auto volume = [&](double r) {
    const auto [s0, s1] = segment(r);
    return M_PI * r * r * (s1 - s0) + 4.0 / 3.0 * M_PI * r * r * r;
  };
  // Volume against radius: a coarse scan, then golden sections around the
  // best (it need not be unimodal over the whole range).
  const auto [lo0, hi0] = std::minmax_element(along.begin(), along.end());
  const double span = std::max(*hi0 - *lo0, 1e-12);
  constexpr int kScan = 24;
  double best_r = r0, best_v = volume(r0);
  for (int k = 1; k <= kScan; ++k) {
    const double r = r0 + span * k / (2.0 * kScan);
    const double v = volume(r);
    if (v < best_v) best_v = v, best_r = r;
  }
  double a = std::max(r0, best_r - span / (2.0 * kScan));
  double b = best_r + span / (2.0 * kScan);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 40; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (volume(c) < volume(d)) b = d; else a = c;
  }
  const double r = volume((a + b) / 2) < best_v ? (a + b) / 2 : best_r;
  const auto [s0, s1] = segment(r);
  const Eigen::Vector3d centre = circle.centre.x() * e1 + circle.centre.y() * e2;
  Capsule capsule;
  capsule.a = centre + s0 * u;
  capsule.b = centre + s1 * u;
  // Round-off in the circle and the square roots: grow the radius until
  // every point is inside.
  double worst = r;
  for (const Eigen::Vector3d& p : points) {
    worst = std::max(worst, ClosestPoints(p, p, capsule.a, capsule.b).distance());
  }
  capsule.radius = worst * (1 + 1e-9) + 1e-12;
  return capsule;
}

// The best axis: from each principal axis, a local search over directions
// with a shrinking step.
Capsule SmallestCapsule(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(scatter);
  Capsule best;
  double best_volume = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d u = pca.eigenvectors().col(axis);
    Capsule c = CapsuleAlong(points, u);
    double v = CapsuleVolume(c);
    for (double step = 0.25; step > 1e-5; step /= 2) {
      bool improved = true;
      while (improved) {
        improved = false;
        const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
        const Eigen::Vector3d directions[] = {e1, -e1, e2, -e2};
        for (const Eigen::Vector3d& du : directions) {
          const Eigen::Vector3d w = (u + step * du).normalized();
          const Capsule cw = CapsuleAlong(points, w);
          const double vw = CapsuleVolume(cw);
          if (vw < v * (1 - 1e-9)) {
            u = w, c = cw, v = vw, improved = true;
            break;
          }
        }
      }
    }
    if (v < best_volume) best = c, best_volume = v;
  }
  return best;
}

// The hull's points on the side s * (x·u - t) >= 0 of a plane, with the
// points where its triangles' edges cross the plane: their hull is the
// hull cut by the plane.
std::vector<Eigen::Vector3d> CutHull(const ConvexHull& hull,
                                     const Eigen::Vector3d& u, double t,
                                     double side) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& v : hull.vertices) {
    if (side * (v.dot(u) - t) >= 0) out.push_back(v);
  }
  for (const auto& tri : hull.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = hull.vertices[tri[k]];
      const Eigen::Vector3d& q = hull.vertices[tri[(k + 1) % 3]];
      const double dp = p.dot(u) - t, dq = q.dot(u) - t;
      if ((dp < 0) != (dq < 0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
    }
  }
  return out;
}

}  // namespace

double CapsuleVolume(const Capsule& c) {
  return M_PI * c.radius * c.radius * (c.b - c.a).norm() +
         4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
}

std::vector<Capsule> FitCapsules(const ConvexHull& hull, int max_pieces) {
  if (hull.vertices.empty()) return {};
  const Capsule one = SmallestCapsule(hull.vertices);
  std::vector<Capsule> best{one};
  double best_volume = CapsuleVolume(one);
  if (hull.triangles.empty() || max_pieces < 2) return best;
  // Pieces of equal length along the single capsule's axis, for 2..max
  // pieces; kept when they save a fifth of the volume.
  const Eigen::Vector3d u = (one.b - one.a).norm() > 0
                                ? Eigen::Vector3d((one.b - one.a).normalized())
                                : Eigen::Vector3d::UnitZ();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& v : hull.vertices) {
    lo = std::min(lo, v.dot(u));
    hi = std::max(hi, v.dot(u));
  }
  for (int pieces = 2; pieces <= max_pieces; ++pieces) {
    std::vector<Capsule> split;
    double volume = 0.0;
    for (int k = 0; k < pieces; ++k) {
      std::vector<Eigen::Vector3d> part;
      const double t0 = lo + (hi - lo) * k / pieces;
      const double t1 = lo + (hi - lo) * (k + 1) / pieces;
      for (const auto& p : CutHull(hull, u, t0, +1)) {
        if (p.dot(u) <= t1 + 1e-12 * (hi - lo)) part.push_back(p);
      }
      for (const auto& p : CutHull(hull, u, t1, -1)) {
        if (p.dot(u) >= t0 - 1e-12 * (hi - lo)) part.push_back(p);
      }
      if (part.empty()) continue;
      split.push_back(SmallestCapsule(part));
      volume += CapsuleVolume(split.back());
    }
    if (volume < 0.8 * best_volume) best = split, best_volume = volume;
  }
  return best;
}

}  // namespace ident
