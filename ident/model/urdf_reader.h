#pragma once

#include <map>
#include <string>
#include <vector>

#include "ident/model/robot_model.h"

namespace ident {

struct UrdfReadOptions {
  /// The chain's ends: empty root means the URDF's root; empty tip the
  /// single leaf of a URDF that does not branch, else the tree below the
  /// root.
  std::string root_link, tip_link;
  /// The tree's joints (--joints): comma-separated names or shell patterns
  /// (`left_*`) of moving joints; empty, all of them. Not with a tip.
  std::string joints;
  /// Moving joints off the chain (fingers, a second arm) held at these
  /// positions by name; the others at the middle of their range, or 0.
  std::map<std::string, double> hold;
  /// Read collision meshes (slow for large meshes: only a self-collision
  /// check needs them). Without, only the URDF's primitive shapes are read
  /// and collision_error says why meshes are missing.
  bool collision_meshes = false;
  /// Folders searched first for package://name/... (--package-path): each
  /// holding packages, here or one level down.
  std::vector<std::string> package_paths;
};

/// Reads the serial chain of a URDF from options.root_link to tip_link,
/// or the tree of its moving joints below the root (options.joints, less
/// the held ones): depth first from the root, a link's child joints in
/// name order, so that every joint comes after the one it hangs from.
/// Fixed joints are merged: their placement into the next moving joint (or
/// the tool frame past the last one), their links' inertia and geometry
/// into the moving link they hang from; so are moving joints off the chain,
/// at their held position. Each moving link's inertial becomes its nominal
/// parameters, each joint's <dynamics damping friction> its nominal viscous
/// and Coulomb friction. Gravity defaults to (0, 0, -9.81); no drive
/// parameters are switched on here (the model file decides).
/// @throws InputError naming the file and the element that is wrong (a
/// held joint that is not off the chain among them).
RobotDescription ReadUrdf(const std::string& path,
                          const UrdfReadOptions& options);

}  // namespace ident
