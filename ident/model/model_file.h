#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

#include "ident/model/robot_model.h"

namespace ident {

struct ModelLoadOptions {
  /// For a URDF (directly or named by the YAML): the chain's ends. Empty
  /// means the YAML's `root:`/`tip:` or the URDF's root and single leaf.
  std::string root_link;
  std::string tip_link;
  /// For a URDF: the tree's joints (--joints; names or shell patterns,
  /// comma-separated), else the YAML's `joints:` or all of them.
  std::string joints;
  /// The link a payload is fixed to (--payload-link; empty: the flange).
  std::string payload_link;
  /// For a URDF: joints off the chain held at these positions (--hold),
  /// collision meshes read (for a self-collision check), and folders
  /// searched first for package:// names (--package-path).
  std::map<std::string, double> hold;
  bool collision_meshes = false;
  std::vector<std::string> package_paths;
};

/// Reads a robot model: a YAML model file (DH table, or `urdf:` / `mjcf:`
/// plus what those cannot say), a URDF file (by its .urdf extension) or an
/// MJCF file (.xml). For a URDF or MJCF the drive terms are those the
/// YAML's `drive:` names, else those the file gives a non-zero value
/// (damping, friction, armature); root_link and tip_link are MJCF body
/// names for an MJCF.
/// @throws InputError with one line "file:line: field: expected ..., got ...".
RobotModel LoadRobotModel(const std::string& path,
                          const ModelLoadOptions& options = {});

/// Parses a number as written in a model file: a decimal or an expression
/// of pi such as "pi/2", "-pi", "3*pi/4". Returns false if it is neither.
/// A payload file: `payload: {mass, com, inertia}` (centre of mass in the
/// payload frame, inertia [Ixx, Ixy, Iyy, Ixz, Iyz, Izz] about it), as
/// `identify --export-payload` writes; optional `frame`, which must be
/// `frame_name` (the flange, or the --payload-link), and comments.
/// Returns [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] in that frame.
/// @throws InputError naming the file, line and field.
Eigen::Matrix<double, 10, 1> LoadPayloadFile(
    const std::string& path, const std::string& frame_name = "flange");

bool ParseModelNumber(const std::string& text, double* value);

}  // namespace ident
