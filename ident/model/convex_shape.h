#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace ident {

/// A convex body fixed to one body of the chain (0 the base, i link i), in
/// its frame: the hull of `points`, swept by a disc of `disc_radius`
/// across `disc_axis` (a cylinder from its two end centres), grown by a
/// ball of `radius` (a sphere, a capsule). A mesh is its hull's vertices;
/// a box its eight corners.
struct ConvexShape {
  int body = 0;
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d disc_axis = Eigen::Vector3d::UnitZ();
  double disc_radius = 0.0;
  double radius = 0.0;
};

/// Surface distance between two shapes placed by Xa and Xb (exact up to
/// round-off: GJK on the hulls, then the balls' radii subtracted). When
/// the shapes touch or overlap the result is <= 0 (then not a depth).
double ConvexDistance(const ConvexShape& a, const Eigen::Isometry3d& Xa,
                      const ConvexShape& b, const Eigen::Isometry3d& Xb);

}  // namespace ident
