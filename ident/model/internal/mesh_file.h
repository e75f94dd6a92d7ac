#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ident {

/// Every vertex of a mesh file (STL, OBJ, COLLADA .dae and the other
/// formats assimp reads), in the mesh's frame and in metres as ROS reads
/// them: node placements and a COLLADA file's <unit> applied, its
/// <up_axis> not (URDF meshes are drawn in the link frame as written).
/// @throws InputError naming the file if it cannot be read or holds no
/// vertex.
std::vector<Eigen::Vector3d> MeshVertices(const std::string& path);

}  // namespace ident
