#include "ident/model/internal/mesh_file.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/scene.h>

#include <fstream>

#include "ident/support/error.h"

namespace ident {
namespace {

// Adds the vertices of node and its children, placed by their transforms.
void AddNode(const aiScene& scene, const aiNode& node,
             const aiMatrix4x4& parent, std::vector<Eigen::Vector3d>* out) {
  const aiMatrix4x4 X = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = X * mesh.mVertices[v];
      const Eigen::Vector3d point(p.x, p.y, p.z);
      if (point.allFinite()) out->push_back(point);
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    AddNode(scene, *node.mChildren[c], X, out);
  }
}

}  // namespace

std::vector<Eigen::Vector3d> MeshVertices(const std::string& path) {
  IDENT_THROW_UNLESS(std::ifstream(path).good(), path,
                     ": expected a readable mesh file, got none");
  Assimp::Importer importer;
  // ROS tools (RViz, MoveIt) draw a COLLADA mesh in the link frame as its
  // coordinates are written; assimp would turn a Z_UP file to Y_UP.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Only positions are needed: no normals, no post-processing.
  const aiScene* scene = importer.ReadFile(path, 0);
  IDENT_THROW_UNLESS(scene != nullptr && scene->mRootNode != nullptr, path,
                     ": expected a mesh (STL, OBJ, DAE, ...), got one that "
                     "cannot be read (", importer.GetErrorString(), ")");
  std::vector<Eigen::Vector3d> vertices;
  AddNode(*scene, *scene->mRootNode, aiMatrix4x4(), &vertices);
  IDENT_THROW_UNLESS(!vertices.empty(), path,
                     ": expected mesh vertices, got none");
  return vertices;
}

}  // namespace ident
