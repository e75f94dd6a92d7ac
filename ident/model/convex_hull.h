#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace ident {

/// The convex hull of a point set: its vertices (a subset of the points)
/// and its boundary as triangles of indices into `vertices`.
struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// The hull of `points` (qhull, joggled so that flat or collinear sets,
/// such as a box face, still give an answer). Fewer than four points, or
/// points that span no volume, come back as they are, without triangles.
ConvexHull ComputeConvexHull(const std::vector<Eigen::Vector3d>& points);

}  // namespace ident
