#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "excitation/fourier_trajectory.h"
#include "excitation/self_collision.h"
#include "ident/model/robot_model.h"

namespace ident {

/// Cartesian limits of an excitation trajectory in the world frame (the
/// model's base placement applied): a floor the arm must stay above and a
/// box it must stay inside, for the origins of link frames
/// first_link..n and the tool (flange) frame.
/// Self-collision, when given, keeps the model's capsules apart.
struct WorkspaceLimits {
  std::optional<double> floor;  // z >= floor [m]
  std::optional<Eigen::AlignedBox3d> box;
  int first_link = 1;  // 1-based
  std::optional<SelfCollisionLimits> self_collision;
  bool active() const {
    return floor.has_value() || box.has_value() || self_collision.has_value();
  }
};

/// The smallest distances of the constrained points to the floor (z - h)
/// and to the box's faces (inside positive), and of the capsule pairs
/// beyond their minimum distance; +inf for a limit not given.
struct WorkspaceMargins {
  double floor = std::numeric_limits<double>::infinity();
  double box = std::numeric_limits<double>::infinity();
  double self_collision = std::numeric_limits<double>::infinity();
  std::pair<int, int> closest_bodies{-1, -1};  // of the self_collision margin
  // The frame of the floor and box margins: i for link i's origin, n + 1
  // for the flange (-1 when not limited).
  int floor_frame = -1, box_frame = -1;
  bool Holds() const {
    return floor >= 0 && box >= 0 && self_collision >= 0;
  }
};

/// Each margin the smaller of a's and b's.
WorkspaceMargins Smallest(const WorkspaceMargins& a, const WorkspaceMargins& b);

/// The constrained points at q in the world frame: link origins
/// first_link..n, then the flange.
std::vector<Eigen::Vector3d> ConstrainedPoints(
    const RobotModel& model,
    const WorkspaceLimits& limits,
    const Eigen::Ref<const Eigen::VectorXd>& q);

WorkspaceMargins WorkspaceMarginsAt(const RobotModel& model,
                                    const WorkspaceLimits& limits,
                                    const Eigen::Ref<const Eigen::VectorXd>& q);

/// The smallest margins over `samples` + 1 states evenly spread over one
/// period.
WorkspaceMargins CheckWorkspace(const RobotModel& model,
                                const WorkspaceLimits& limits,
                                const FourierTrajectory& trajectory,
                                int samples);

/// The design's penalty at q: the sum over constrained points and limits
/// of (e / 0.1 m)^2 for every e > 0, where e is how far a point is past the
/// limit moved inwards by `clearance` (for self-collision, how much closer
/// than min_distance + clearance a capsule pair is); and its gradient in q
/// (through the points' Jacobians) added to *gradient.
double WorkspacePenalty(const RobotModel& model,
                        const WorkspaceLimits& limits,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        double clearance,
                        Eigen::Ref<Eigen::VectorXd> gradient);

}  // namespace ident
