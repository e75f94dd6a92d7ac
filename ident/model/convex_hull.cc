#include "ident/model/convex_hull.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <cstdio>
#include <map>

namespace ident {

ConvexHull ComputeConvexHull(const std::vector<Eigen::Vector3d>& points) {
  ConvexHull hull;
  const int n = static_cast<int>(points.size());
  if (n < 4) {
    hull.vertices = points;
    return hull;
  }
  std::vector<coordT> coordinates(3 * points.size());
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) coordinates[3 * i + k] = points[i](k);
  }
  // qhull reports on a stream; its messages are not ours to print.
  FILE* quiet = std::fopen("/dev/null", "w");
  qhT context;
  qhT* qh = &context;
  QHULL_LIB_CHECK
  qh_zero(qh, quiet);
  char command[] = "qhull QJ Pp";
  const int failed = qh_new_qhull(qh, 3, n, coordinates.data(), False,
                                  command, nullptr, quiet);
  if (failed) {
    hull.vertices = points;  // spans no volume: every point may matter
  } else {
    std::map<int, int> index;  // input point -> hull vertex
    auto vertex_of = [&](vertexT* v) {
      const int id = qh_pointid(qh, v->point);
      const auto [at, added] =
          index.emplace(id, static_cast<int>(hull.vertices.size()));
      if (added) hull.vertices.push_back(points[id]);
      return at->second;
    };
    facetT* facet;
    FORALLfacets {
      std::array<int, 3> t{};
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k < 3) t[k] = vertex_of(vertex);
        ++k;
      }
      if (k != 3) continue;  // joggled output is simplicial
      if (!facet->toporient) std::swap(t[1], t[2]);
      hull.triangles.push_back(t);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int still_long, total_long;
  qh_memfreeshort(qh, &still_long, &total_long);
  std::fclose(quiet);
  return hull;
}

}  // namespace ident
