#include "ident/model/internal/mesh_bounds.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "ident/support/error.h"

namespace ident {
namespace {

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Every line "<keyword> x y z" of a text mesh (ASCII STL: "vertex", OBJ:
// "v").
void AddTextVertices(const std::string& bytes, const std::string& keyword,
                     Eigen::AlignedBox3d* box) {
  std::istringstream in(bytes);
  std::string line, word;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    if (!(fields >> word) || word != keyword) continue;
    Eigen::Vector3d v;
    if (fields >> v.x() >> v.y() >> v.z() && v.allFinite()) box->extend(v);
  }
}

// Binary STL: an 80-byte header, a little-endian triangle count, then per
// triangle a normal, three vertices (12 floats) and a 2-byte attribute.
bool AddBinaryStlVertices(const std::string& bytes, Eigen::AlignedBox3d* box) {
  if (bytes.size() < 84) return false;
  std::uint32_t count;
  std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() != 84 + 50 * static_cast<std::uint64_t>(count)) {
    return false;
  }
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* triangle = bytes.data() + 84 + 50 * std::size_t{t};
    for (int k = 1; k <= 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, triangle + 12 * k, sizeof xyz);
      const Eigen::Vector3d v(xyz[0], xyz[1], xyz[2]);
      if (v.allFinite()) box->extend(v);
    }
  }
  return true;
}

}  // namespace

Eigen::AlignedBox3d MeshBounds(const std::string& path) {
  const std::string suffix =
      Lowercase(path.substr(std::min(path.size(), path.rfind('.'))));
  IDENT_THROW_UNLESS(suffix == ".stl" || suffix == ".obj", path,
                     ": expected an STL or OBJ mesh, got '", suffix,
                     "' (convert it, or give the link a capsule)");
  std::ifstream in(path, std::ios::binary);
  IDENT_THROW_UNLESS(in, path, ": expected a readable mesh file, got none");
  const std::string bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  Eigen::AlignedBox3d box;  // empty
  if (suffix == ".obj") {
    AddTextVertices(bytes, "v", &box);
  } else if (!AddBinaryStlVertices(bytes, &box)) {
    // Not the size a binary STL of its count has: ASCII ("solid ...").
    AddTextVertices(bytes, "vertex", &box);
  }
  IDENT_THROW_UNLESS(!box.isEmpty(), path,
                     ": expected mesh vertices, got none");
  return box;
}

}  // namespace ident
