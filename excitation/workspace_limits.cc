#include "excitation/workspace_limits.h"

#include <algorithm>

#include "ident/dynamics/kinematics.h"
#include "ident/support/error.h"

namespace ident {
namespace {

// Violations are measured in units of this length in the penalty, as the
// joint limits' are in units of their range.
constexpr double kPenaltyLength = 0.1;  // m

// A constrained point: where it is (base and world frames) and on which
// link it rides.
struct Point {
  Eigen::Vector3d base, world;
  int link;  // 0-based
};

std::vector<Point> Points(const RobotModel& model,
                          const WorkspaceLimits& limits,
                          const ForwardKinematicsResult& fk) {
  const int n = model.num_joints();
  std::vector<Point> points;
  auto add = [&](const Eigen::Vector3d& in_base, int link) {
    points.push_back({in_base, model.base() * in_base, link});
  };
  for (int i = std::max(0, limits.first_link - 1); i < n; ++i) {
    add(fk.link_poses[i].translation(), i);
  }
  add(fk.end_effector.translation(), n - 1);
  return points;
}

}  // namespace

WorkspaceMargins Smallest(const WorkspaceMargins& a, const WorkspaceMargins& b) {
  WorkspaceMargins m;
  m.floor = std::min(a.floor, b.floor);
  m.floor_frame = b.floor < a.floor ? b.floor_frame : a.floor_frame;
  m.box = std::min(a.box, b.box);
  m.box_frame = b.box < a.box ? b.box_frame : a.box_frame;
  const WorkspaceMargins& closer = b.self_collision < a.self_collision ? b : a;
  m.self_collision = closer.self_collision;
  m.closest_bodies = closer.closest_bodies;
  return m;
}

std::vector<Eigen::Vector3d> ConstrainedPoints(
    const RobotModel& model,
    const WorkspaceLimits& limits,
    const Eigen::Ref<const Eigen::VectorXd>& q) {
  std::vector<Eigen::Vector3d> out;
  for (const Point& p : Points(model, limits, ForwardKinematics(model, q))) {
    out.push_back(p.world);
  }
  return out;
}

WorkspaceMargins WorkspaceMarginsAt(const RobotModel& model,
                                    const WorkspaceLimits& limits,
                                    const Eigen::Ref<const Eigen::VectorXd>& q) {
  WorkspaceMargins m;
  if (!limits.active()) return m;
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  const std::vector<Point> points = Points(model, limits, fk);
  for (size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d& p = points[k].world;
    // The last point is the flange's, frame n + 1.
    const int frame = k + 1 == points.size() ? model.num_joints() + 1
                                             : points[k].link + 1;
    if (limits.floor && p.z() - *limits.floor < m.floor) {
      m.floor = p.z() - *limits.floor;
      m.floor_frame = frame;
    }
    if (limits.box) {
      const Eigen::Vector3d inside_low = p - limits.box->min();
      const Eigen::Vector3d inside_high = limits.box->max() - p;
      const double inside =
          std::min(inside_low.minCoeff(), inside_high.minCoeff());
      if (inside < m.box) {
        m.box = inside;
        m.box_frame = frame;
      }
    }
  }
  if (limits.self_collision && !limits.self_collision->pairs.empty()) {
    const SelfCollisionLimits& sc = *limits.self_collision;
    Eigen::Index k;
    m.self_collision =
        CapsulePairDistances(sc, fk).minCoeff(&k) - sc.min_distance;
    m.closest_bodies = {sc.capsules[sc.pairs[k].first].body,
                        sc.capsules[sc.pairs[k].second].body};
  }
  return m;
}

WorkspaceMargins CheckWorkspace(const RobotModel& model,
                                const WorkspaceLimits& limits,
                                const FourierTrajectory& trajectory,
                                int samples) {
  WorkspaceMargins m;
  if (!limits.active()) return m;
  const int n = model.num_joints();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int k = 0; k <= samples; ++k) {
    trajectory.Evaluate(trajectory.period() * k / samples, q, qd, qdd);
    m = Smallest(m, WorkspaceMarginsAt(model, limits, q));
  }
  return m;
}

double WorkspacePenalty(const RobotModel& model,
                        const WorkspaceLimits& limits,
                        const Eigen::Ref<const Eigen::VectorXd>& q,
                        double clearance,
                        Eigen::Ref<Eigen::VectorXd> gradient) {
  if (!limits.active()) return 0.0;
  const ForwardKinematicsResult fk = ForwardKinematics(model, q);
  const Eigen::Matrix3d R = model.base().linear();
  constexpr double s2 = kPenaltyLength * kPenaltyLength;
  double penalty = 0.0;
  if (limits.self_collision) {
    penalty += SelfCollisionPenalty(model, *limits.self_collision, fk,
                                    clearance, kPenaltyLength, gradient);
  }
  if (!limits.floor && !limits.box) return penalty;
  for (const Point& p : Points(model, limits, fk)) {
    // d penalty / d p (world), then through the point's Jacobian.
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    auto keep = [&](double value, double bound, int axis, double sign) {
      // sign +1: value >= bound wanted; -1: value <= bound wanted.
      const double e = sign * (bound - value) + clearance;
      if (e <= 0) return;
      penalty += e * e / s2;
      dp(axis) += -sign * 2 * e / s2;
    };
    if (limits.floor) keep(p.world.z(), *limits.floor, 2, 1.0);
    if (limits.box) {
      for (int a = 0; a < 3; ++a) {
        keep(p.world(a), limits.box->min()(a), a, 1.0);
        keep(p.world(a), limits.box->max()(a), a, -1.0);
      }
    }
    if (dp.isZero()) continue;
    const Eigen::MatrixXd J =
        LinkJacobian(fk, model, p.link, p.base).topRows(3);
    gradient += (R * J).transpose() * dp;
  }
  return penalty;
}

}  // namespace ident
