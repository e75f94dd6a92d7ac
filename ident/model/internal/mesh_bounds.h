#pragma once

#include <Eigen/Geometry>
#include <string>

namespace ident {

/// The axis-aligned bounding box of a mesh file's vertices (STL, binary or
/// ASCII, and Wavefront OBJ), in the mesh's own units and frame.
/// @throws InputError naming the file if it cannot be read, is of another
/// format or holds no vertex.
Eigen::AlignedBox3d MeshBounds(const std::string& path);

}  // namespace ident
