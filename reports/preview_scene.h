#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "excitation/self_collision.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// What the preview's 3D scene draws, beside the rows the plots embed
/// (t and each joint's q, strided by `stride`): the kinematics to pose the
/// links (per joint its placement, axis, offset and link offset, column-major
/// 4x4s as three.js reads them), one mesh per collision shape in its body's
/// frame (a capsule as such, any other shape as the triangles of its hull;
/// `missing_shapes` says why a model's other shapes could not be read),
/// and, when `self_collision` is given, the closest body pair at each drawn
/// row with its capsules' surface points in the world frame.
nlohmann::json PreviewSceneData(const RobotModel& model,
                                const SelfCollisionLimits* self_collision,
                                const JointLog& log, Eigen::Index stride);

}  // namespace ident
