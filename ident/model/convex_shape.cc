#include "ident/model/convex_shape.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ident {
namespace {

// The point of the shape's core (hull swept by the disc, without the
// ball) furthest along d, all in the shape's frame.
Eigen::Vector3d Support(const ConvexShape& s, const Eigen::Vector3d& d) {
  const Eigen::Vector3d* best = &s.points.front();
  double best_dot = best->dot(d);
  for (const Eigen::Vector3d& p : s.points) {
    const double dot = p.dot(d);
    if (dot > best_dot) best_dot = dot, best = &p;
  }
  Eigen::Vector3d out = *best;
  if (s.disc_radius > 0) {
    const Eigen::Vector3d across = d - d.dot(s.disc_axis) * s.disc_axis;
    const double norm = across.norm();
    if (norm > 0) out += s.disc_radius / norm * across;
  }
  return out;
}

// The point of the simplex (1 to 4 points) nearest the origin; the simplex
// is reduced to the smallest face that holds it. Voronoi regions as in
// Ericson, Real-Time Collision Detection, ch. 5.
Eigen::Vector3d NearestOnSegment(std::vector<Eigen::Vector3d>* s) {
  const Eigen::Vector3d a = (*s)[0], b = (*s)[1], ab = b - a;
  const double t = -a.dot(ab) / std::max(ab.squaredNorm(), 1e-300);
  if (t <= 0) { *s = {a}; return a; }
  if (t >= 1) { *s = {b}; return b; }
  return a + t * ab;
}
Eigen::Vector3d NearestOnTriangle(std::vector<Eigen::Vector3d>* s) {
  const Eigen::Vector3d a = (*s)[0], b = (*s)[1], c = (*s)[2];
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = -a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) { *s = {a}; return a; }
  const Eigen::Vector3d bp = -b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) { *s = {b}; return b; }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    *s = {a, b};
    return a + d1 / (d1 - d3) * ab;
  }
  const Eigen::Vector3d cp = -c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) { *s = {c}; return c; }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    *s = {a, c};
    return a + d2 / (d2 - d6) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    *s = {b, c};
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denominator = 1.0 / (va + vb + vc);
  return a + ab * (vb * denominator) + ac * (vc * denominator);
}
Eigen::Vector3d NearestOnTetrahedron(std::vector<Eigen::Vector3d>* s,
                                     bool* inside) {
  const std::vector<Eigen::Vector3d> v = *s;
  static constexpr int kFaces[4][4] = {
      {0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d nearest = Eigen::Vector3d::Zero();
  // A flat tetrahedron has no inside: then every face is a candidate.
  const double volume =
      std::abs((v[1] - v[0]).cross(v[2] - v[0]).dot(v[3] - v[0]));
  double scale = 0.0;
  for (const auto& p : v) scale = std::max(scale, (p - v[0]).norm());
  const bool flat = volume <= 1e-12 * scale * scale * scale;
  *inside = !flat;
  for (const auto& f : kFaces) {
    const Eigen::Vector3d n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
    // The origin is outside this face when it is on the side away from
    // the fourth point.
    const double origin_side = -v[f[0]].dot(n);
    const double other_side = (v[f[3]] - v[f[0]]).dot(n);
    if (!flat && origin_side * other_side >= 0) continue;
    *inside = false;
    std::vector<Eigen::Vector3d> face{v[f[0]], v[f[1]], v[f[2]]};
    const Eigen::Vector3d p = NearestOnTriangle(&face);
    if (p.squaredNorm() < best) best = p.squaredNorm(), nearest = p, *s = face;
  }
  return nearest;
}

}  // namespace

double ConvexDistance(const ConvexShape& a, const Eigen::Isometry3d& Xa,
                      const ConvexShape& b, const Eigen::Isometry3d& Xb) {
  const Eigen::Matrix3d Ra = Xa.linear(), Rb = Xb.linear();
  // Support of the Minkowski difference A - B along d (world frame).
  auto support = [&](const Eigen::Vector3d& d) -> Eigen::Vector3d {
    return Xa * Support(a, Ra.transpose() * d) -
           Xb * Support(b, -(Rb.transpose() * d));
  };
  const double radii = a.radius + b.radius;
  Eigen::Vector3d v = Xa * a.points.front() - Xb * b.points.front();
  std::vector<Eigen::Vector3d> simplex;
  for (int iteration = 0; iteration < 128; ++iteration) {
    if (v.squaredNorm() < 1e-24) return -radii;  // the cores touch
    const Eigen::Vector3d w = support(-v);
    // v·v - v·w bounds ‖v‖² minus the squared distance: stop when it is
    // round-off of ‖v‖².
    if (v.squaredNorm() - v.dot(w) <= 1e-12 * v.squaredNorm()) break;
    bool known = false;
    for (const auto& p : simplex) known = known || (p - w).squaredNorm() < 1e-24;
    if (known) break;
    simplex.push_back(w);
    bool inside = false;
    switch (simplex.size()) {
      case 1: v = w; break;
      case 2: v = NearestOnSegment(&simplex); break;
      case 3: v = NearestOnTriangle(&simplex); break;
      default: v = NearestOnTetrahedron(&simplex, &inside); break;
    }
    if (inside) return -radii;
  }
  return v.norm() - radii;
}

}  // namespace ident
