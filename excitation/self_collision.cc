#include "excitation/self_collision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "ident/support/error.h"

namespace ident {
namespace {

// A capsule's segment at fk, in the base frame.
std::pair<Eigen::Vector3d, Eigen::Vector3d> SegmentAt(
    const Capsule& c, const ForwardKinematicsResult& fk) {
  if (c.body == 0) return {c.a, c.b};
  const Eigen::Isometry3d& X = fk.link_poses[c.body - 1];
  return {X * c.a, X * c.b};
}

// Closest points of pair p at fk, and its surface distance.
struct PairGeometry {
  SegmentClosestPoints closest;
  double distance;
};
PairGeometry Geometry(const SelfCollisionLimits& limits,
                      const std::pair<int, int>& p,
                      const ForwardKinematicsResult& fk) {
  const Capsule& a = limits.capsules[p.first];
  const Capsule& b = limits.capsules[p.second];
  const auto [a0, a1] = SegmentAt(a, fk);
  const auto [b0, b1] = SegmentAt(b, fk);
  const SegmentClosestPoints closest = ClosestPoints(a0, a1, b0, b1);
  return {closest, closest.distance() - a.radius - b.radius};
}

// Linear velocity Jacobian of a point fixed to `body` (0: the base).
Eigen::MatrixXd PointJacobian(const RobotModel& model,
                              const ForwardKinematicsResult& fk,
                              int body,
                              const Eigen::Vector3d& point) {
  if (body == 0) return Eigen::MatrixXd::Zero(3, model.num_joints());
  return LinkJacobian(fk, model, body - 1, point).topRows(3);
}

}  // namespace

SelfCollisionLimits SelfCollisionFromModel(const RobotModel& model,
                                           double min_distance) {
  IDENT_THROW_UNLESS(model.collision_error().empty(), model.collision_error());
  IDENT_THROW_UNLESS(
      !model.collision().empty(), "model '", model.name(),
      "': self-collision: expected collision capsules (joints[i].collision "
      "and base.collision in YAML, or the URDF's collision geometry), got "
      "none");
  IDENT_THROW_UNLESS(std::isfinite(min_distance) && min_distance >= 0,
                     "link distance: expected a length >= 0 [m], got ",
                     min_distance);
  SelfCollisionLimits limits;
  limits.capsules = model.collision();
  limits.shapes = model.collision_hulls();
  limits.min_distance = min_distance;
  const int m = static_cast<int>(limits.capsules.size());
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      // Not a body against itself or the one it is jointed to (its parent
      // in a tree, the previous body in a chain).
      const int a = limits.capsules[i].body, b = limits.capsules[j].body;
      if (a != b && model.parent_body(a) != b && model.parent_body(b) != a) {
        candidates.emplace_back(i, j);
      }
    }
  }
  // Body pairs that touch in every sampled state.
  const int n = model.num_joints(), bodies = n + 1;
  Eigen::MatrixXi touching_count = Eigen::MatrixXi::Zero(bodies, bodies);
  constexpr int kStates = 200;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q(n);
  for (int s = 0; s < kStates; ++s) {
    for (int i = 0; i < n; ++i) {
      const JointLimits& lim = model.joint(i).limits;
      const double lo = std::isfinite(lim.q_min) ? lim.q_min : -M_PI;
      const double hi = std::isfinite(lim.q_max) ? lim.q_max : M_PI;
      q(i) = lo + (hi - lo) * unit(rng);
    }
    const ForwardKinematicsResult fk = ForwardKinematics(model, q);
    Eigen::MatrixXi touching = Eigen::MatrixXi::Zero(bodies, bodies);
    for (const auto& p : candidates) {
      if (Geometry(limits, p, fk).distance < min_distance) {
        touching(limits.capsules[p.first].body,
                 limits.capsules[p.second].body) = 1;
      }
    }
    touching_count += touching;
  }
  // The model keeps capsules in body order, so a pair's first body is the
  // smaller: only the upper triangle is filled, and this lists it sorted.
  for (int a = 0; a < bodies; ++a) {
    for (int b = a + 1; b < bodies; ++b) {
      if (touching_count(a, b) == kStates) {
        limits.always_touching.emplace_back(a, b);
      }
    }
  }
  for (const auto& p : candidates) {
    const std::pair<int, int> bodies_ab(limits.capsules[p.first].body,
                                        limits.capsules[p.second].body);
    if (!std::binary_search(limits.always_touching.begin(),
                            limits.always_touching.end(), bodies_ab)) {
      limits.pairs.push_back(p);
    }
  }
  return limits;
}

Eigen::VectorXd CapsulePairDistances(const SelfCollisionLimits& limits,
                                     const ForwardKinematicsResult& fk) {
  Eigen::VectorXd d(limits.pairs.size());
  for (size_t k = 0; k < limits.pairs.size(); ++k) {
    d(k) = Geometry(limits, limits.pairs[k], fk).distance;
  }
  return d;
}

std::vector<std::pair<int, int>> BodyPairs(const SelfCollisionLimits& limits) {
  std::vector<std::pair<int, int>> out;
  for (const auto& p : limits.pairs) {
    const int a = limits.capsules[p.first].body;
    const int b = limits.capsules[p.second].body;
    out.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Eigen::VectorXd BodyPairDistances(const SelfCollisionLimits& limits,
                                  const ForwardKinematicsResult& fk) {
  const std::vector<std::pair<int, int>> bodies = BodyPairs(limits);
  Eigen::VectorXd out = Eigen::VectorXd::Constant(
      bodies.size(), std::numeric_limits<double>::infinity());
  const Eigen::VectorXd d = CapsulePairDistances(limits, fk);
  for (size_t k = 0; k < limits.pairs.size(); ++k) {
    const int a = limits.capsules[limits.pairs[k].first].body;
    const int b = limits.capsules[limits.pairs[k].second].body;
    const auto at = std::lower_bound(
        bodies.begin(), bodies.end(),
        std::make_pair(std::min(a, b), std::max(a, b)));
    double& slot = out(at - bodies.begin());
    slot = std::min(slot, d(k));
  }
  return out;
}

std::vector<PairDistanceOverTrajectory> PairDistancesOverTrajectory(
    const RobotModel& model, const SelfCollisionLimits& limits,
    const FourierTrajectory& trajectory, int samples) {
  std::vector<PairDistanceOverTrajectory> out;
  for (const auto& p : BodyPairs(limits)) out.push_back({p});
  for (const auto& p : limits.always_touching) {
    out.push_back({p});
    out.back().always_touching = true;
  }
  if (out.empty()) return out;
  // Per pair, which capsules and which shapes belong to its two bodies.
  auto on = [](int body, const auto& items) {
    std::vector<int> k;
    for (size_t i = 0; i < items.size(); ++i) {
      if (items[i].body == body) k.push_back(static_cast<int>(i));
    }
    return k;
  };
  const int n = model.num_joints();
  auto pose = [&](const ForwardKinematicsResult& fk, int body) {
    return body == 0 ? Eigen::Isometry3d::Identity() : fk.link_poses[body - 1];
  };
  auto time = [&](int k) { return trajectory.period() * k / samples; };
  Eigen::VectorXd q(n), qd(n), qdd(n);
  // Capsule distances of every pair at every state: a lower bound of the
  // shapes' distance.
  Eigen::MatrixXd capsule(out.size(), samples + 1);
  for (int k = 0; k <= samples; ++k) {
    trajectory.Evaluate(time(k), q, qd, qdd);
    const ForwardKinematicsResult fk = ForwardKinematics(model, q);
    for (size_t p = 0; p < out.size(); ++p) {
      double d = std::numeric_limits<double>::infinity();
      for (int i : on(out[p].bodies.first, limits.capsules)) {
        for (int j : on(out[p].bodies.second, limits.capsules)) {
          const auto [a0, a1] = SegmentAt(limits.capsules[i], fk);
          const auto [b0, b1] = SegmentAt(limits.capsules[j], fk);
          d = std::min(d, ClosestPoints(a0, a1, b0, b1).distance() -
                              limits.capsules[i].radius -
                              limits.capsules[j].radius);
        }
      }
      capsule(p, k) = d;
    }
  }
  for (size_t p = 0; p < out.size(); ++p) {
    PairDistanceOverTrajectory& r = out[p];
    std::vector<int> order(samples + 1);
    for (int k = 0; k <= samples; ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return capsule(p, a) < capsule(p, b); });
    r.capsules = capsule(p, order.front());
    const std::vector<int> a_shapes = on(r.bodies.first, limits.shapes);
    const std::vector<int> b_shapes = on(r.bodies.second, limits.shapes);
    for (int k : order) {
      if (capsule(p, k) >= r.shapes) break;  // no closer shapes beyond
      trajectory.Evaluate(time(k), q, qd, qdd);
      const ForwardKinematicsResult fk = ForwardKinematics(model, q);
      for (int i : a_shapes) {
        for (int j : b_shapes) {
          const ConvexShape& sa = limits.shapes[i];
          const ConvexShape& sb = limits.shapes[j];
          const double d = ConvexDistance(sa, pose(fk, sa.body), sb,
                                          pose(fk, sb.body));
          if (d < r.shapes) r.shapes = d, r.t = time(k);
        }
      }
    }
  }
  return out;
}

double SelfCollisionPenalty(const RobotModel& model,
                            const SelfCollisionLimits& limits,
                            const ForwardKinematicsResult& fk,
                            double clearance,
                            double length,
                            Eigen::Ref<Eigen::VectorXd> gradient) {
  const double s2 = length * length;
  double penalty = 0.0;
  for (const auto& p : limits.pairs) {
    const PairGeometry g = Geometry(limits, p, fk);
    const double e = limits.min_distance + clearance - g.distance;
    if (e <= 0) continue;
    penalty += e * e / s2;
    // d distance / dq = u^T (J_a(p_a) - J_b(p_b)) with u from b's closest
    // point to a's; the closest points' own motion along the segments
    // does not change the distance to first order.
    Eigen::Vector3d u = g.closest.on_p - g.closest.on_q;
    const double norm = u.norm();
    if (norm < 1e-12) continue;  // axes cross: no direction to push along
    u /= norm;
    const Eigen::MatrixXd Ja = PointJacobian(
        model, fk, limits.capsules[p.first].body, g.closest.on_p);
    const Eigen::MatrixXd Jb = PointJacobian(
        model, fk, limits.capsules[p.second].body, g.closest.on_q);
    gradient -= (2 * e / s2) * ((Ja - Jb).transpose() * u);
  }
  return penalty;
}

}  // namespace ident
