#pragma once

#include <map>
#include <string>

#include "ident/model/robot_model.h"

namespace ident {

struct MjcfReadOptions {
  /// The chain's ends by body name; empty: the world and the single leaf
  /// body below it.
  std::string root_body, tip_body;
  /// The tree's joints (--joints): comma-separated names or shell
  /// patterns; empty, all of them. Not with a tip.
  std::string joints;
  /// Hinge and slide joints off the chain (fingers) held at these
  /// positions by name; the others where the file draws them (qpos0).
  std::map<std::string, double> hold;
};

/// Reads the serial chain of an MJCF model (compiled by MuJoCo itself)
/// from options.root_body to tip_body, or, without a tip when bodies with
/// joints branch (or options.joints is given), the tree of the jointed
/// bodies below the root, in MuJoCo's body order (depth first as the file
/// writes them), less the held ones. Hinge joints become revolute, slide
/// joints prismatic; several joints in one body become as many joints,
/// the frames between them massless. Bodies without joints are merged
/// into the link they hang from, so are branches off the chain (held
/// still). Body inertials become the nominal link parameters; armature,
/// damping and frictionloss the nominal rotor inertia, viscous and Coulomb
/// friction; joint ranges the position limits; actuator force ranges (times
/// the gear) the torque limits; collision geoms the collision geometry;
/// the gravity and the root body's pose the model's. No drive parameters
/// are switched on here (the model file decides).
/// @throws InputError naming the file and what is wrong: a file MuJoCo
/// refuses, a free or ball joint on the chain, a tendon, an equality
/// constraint on the chain, a joint spring, a body that does not exist.
RobotDescription ReadMjcf(const std::string& path,
                          const MjcfReadOptions& options);

}  // namespace ident
