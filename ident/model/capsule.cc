#include "ident/model/capsule.h"

#include <algorithm>
#include <cmath>

namespace ident {

SegmentClosestPoints ClosestPoints(const Eigen::Vector3d& p0,
                                   const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& q0,
                                   const Eigen::Vector3d& q1) {
  // Minimise |p0 + s u - q0 - t v|^2 over s, t in [0, 1]: the unconstrained
  // s for the best t, clamped, then t for that s, clamped, then s again
  // (the minimiser of a convex quadratic on a square lies on this path).
  const Eigen::Vector3d u = p1 - p0, v = q1 - q0, w = p0 - q0;
  const double a = u.squaredNorm(), b = u.dot(v), c = v.squaredNorm();
  const double d = u.dot(w), e = v.dot(w);
  constexpr double kTiny = 1e-18;
  auto clamp01 = [](double x) { return std::clamp(x, 0.0, 1.0); };
  double s = 0.0, t = 0.0;
  if (a <= kTiny && c <= kTiny) {
    // Two points.
  } else if (a <= kTiny) {
    t = clamp01(e / c);
  } else if (c <= kTiny) {
    s = clamp01(-d / a);
  } else {
    const double denominator = a * c - b * b;  // >= 0; 0 when parallel
    s = denominator > kTiny * a * c ? clamp01((b * e - c * d) / denominator)
                                    : 0.0;
    t = (b * s + e) / c;
    if (t < 0.0) {
      t = 0.0;
      s = clamp01(-d / a);
    } else if (t > 1.0) {
      t = 1.0;
      s = clamp01((b - d) / a);
    }
  }
  return {p0 + s * u, q0 + t * v};
}

Capsule BoxCapsule(const Eigen::Isometry3d& X, const Eigen::Vector3d& sizes) {
  // Along the longest edge, as wide as the diagonal of the cross-section.
  Eigen::Index axis;
  const Eigen::Vector3d half = 0.5 * sizes.cwiseAbs();
  half.maxCoeff(&axis);
  Capsule c;
  c.radius = std::sqrt(half.squaredNorm() - half(axis) * half(axis));
  const Eigen::Vector3d along = half(axis) * Eigen::Vector3d::Unit(axis);
  c.a = X * (-along);
  c.b = X * along;
  return c;
}

Capsule CylinderCapsule(const Eigen::Isometry3d& X, double radius,
                        double length) {
  Capsule c;
  c.radius = radius;
  c.a = X * Eigen::Vector3d(0, 0, -0.5 * length);
  c.b = X * Eigen::Vector3d(0, 0, 0.5 * length);
  return c;
}

Capsule SphereCapsule(const Eigen::Isometry3d& X, double radius) {
  Capsule c;
  c.radius = radius;
  c.a = c.b = X.translation();
  return c;
}

}  // namespace ident
