#pragma once

// A URDF file parsed by urdfdom after the checks urdfdom does not make
// (every number finite and in range, nothing that makes it hang), and the
// chain of joints between two of its links: what the reader and the writer
// of URDF share.
#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include <string>
#include <vector>

namespace ident {
namespace internal {

/// Parses a URDF file.
/// @throws InputError naming the file and the element that is wrong.
urdf::ModelInterfaceSharedPtr ParseUrdfFile(const std::string& path);

/// The joints from `root_link` (empty: the URDF's root) to `tip_link`
/// (empty: the single leaf), in order.
/// @throws InputError naming the file and the link that is wrong.
std::vector<urdf::JointConstSharedPtr> ChainJoints(
    const urdf::ModelInterface& urdf_model,
    const std::string& root_link,
    const std::string& tip_link,
    const std::string& path);

}  // namespace internal
}  // namespace ident
