#pragma once

#include <string>
#include <vector>

#include "ident/model/model_file.h"

namespace ident {

/// Which model a task loads from a URDF, as every executable takes it: the
/// chain's ends (--root, --tip), the moving joints off it held still and
/// merged into the link they hang from (--hold NAME=VALUE, default the
/// middle of their range), and folders searched first for package:// names
/// (--package-path).
struct ModelChoice {
  std::string root, tip;
  std::string joints;  // a tree's joints: names or patterns, comma-separated
  std::string payload_link;  // the link a payload is fixed to (identify, simulate)
  std::vector<std::string> hold;  // "joint=value", value in rad or m ("pi/4")
  std::vector<std::string> package_path;
};

/// The load options for `choice`.
/// @throws InputError "--hold 'TEXT': expected NAME=VALUE ..." for a hold
/// that is not a joint name and a number, or a joint held twice.
ModelLoadOptions LoadOptions(const ModelChoice& choice);

}  // namespace ident
