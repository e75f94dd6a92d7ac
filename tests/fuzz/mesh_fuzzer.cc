// Collision meshes (here STL, ASCII or binary, as assimp reads them): a
// file either gives vertices whose hull and fitted capsules are computed,
// or is refused with an InputError.
#include "ident/model/capsule_fit.h"
#include "ident/model/convex_hull.h"
#include "ident/model/internal/mesh_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".stl");
  try {
    const std::vector<Eigen::Vector3d> vertices =
        ident::MeshVertices(path);
    if (vertices.size() <= 20000) {
      ident::FitCapsules(ident::ComputeConvexHull(vertices));
    }
  } catch (const ident::InputError&) {
  }
  return 0;
}
