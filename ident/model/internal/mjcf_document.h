#pragma once

// An MJCF file compiled by MuJoCo and the serial chain between two of its
// bodies (or the tree below one): what the reader and the writer of MJCF
// share. MuJoCo's own
// compiler reads the file, so that defaults, classes, meshes and inertias
// computed from geoms mean what they mean in MuJoCo.
#include <mujoco/mujoco.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ident/model/mjcf_reader.h"
#include "ident/model/robot_model.h"

namespace ident {
namespace internal {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;

/// Compiles the MJCF at `path`.
/// @throws InputError "path: MuJoCo refused it: <its message, one line>".
MjModelPtr CompileMjcf(const std::string& path);

/// A body's or joint's name, or "body<id>" / "joint<id>" when unnamed.
std::string MjBodyName(const mjModel& m, int body);
std::string MjJointName(const mjModel& m, int joint);

/// The chain of a compiled model, and the description it gives.
struct MjcfChain {
  MjModelPtr model;
  int root_body = 0, tip_body = 0;
  /// Per joint of the description: MuJoCo's joint id.
  std::vector<int> joint_ids;
  /// Per link: the MuJoCo body whose frame is the link's frame (the body
  /// the joint moves, for its last joint), or -1 for the frame between two
  /// joints of one body, which holds no mass.
  std::vector<int> link_bodies;
  /// Per link: the parameters of that body alone, in its frame; the rest of
  /// the link's nominal parameters is what is merged into it (welded
  /// bodies, held branches).
  Eigen::Matrix<double, 10, Eigen::Dynamic> own;
  RobotDescription description;
};

/// Compiles `path` and walks the chain from options.root_body to tip_body,
/// or the tree of jointed bodies below the root (see ReadMjcf; the name
/// stays, a tree is a chain that branches). Bodies without joints are
/// merged into the link they hang from, so are branches off the chain and
/// held bodies (held still); free-floating bodies (objects in the scene)
/// are left out.
/// @throws InputError naming the file and the body or joint that is wrong:
/// a free or ball joint on the chain, a tendon, an equality constraint on
/// the chain, a spring, a body that does not exist.
MjcfChain ReadMjcfChain(const std::string& path,
                        const MjcfReadOptions& options);

}  // namespace internal
}  // namespace ident
