#pragma once

#include <Eigen/Core>
#include <limits>
#include <utility>
#include <vector>

#include "ident/dynamics/kinematics.h"
#include "excitation/fourier_trajectory.h"
#include "ident/model/capsule.h"
#include "ident/model/convex_shape.h"
#include "ident/model/robot_model.h"

namespace ident {

/// Self-collision as the design keeps it: the model's capsules, and the
/// pairs of them on bodies that are not neighbours, which must stay
/// `min_distance` apart (surface to surface).
struct SelfCollisionLimits {
  std::vector<Capsule> capsules;
  /// The shapes the capsules bound (a mesh's convex hull), for the final
  /// check of a design.
  std::vector<ConvexShape> shapes;
  std::vector<std::pair<int, int>> pairs;  // indices into capsules
  double min_distance = 0.0;               // m
  /// Body pairs (not neighbours) left out because their capsules are closer
  /// than min_distance in every sampled state: bounding shapes that always
  /// touch, which no trajectory can separate.
  std::vector<std::pair<int, int>> always_touching;
};

/// The limits for `model`'s capsules: every pair of capsules on bodies i, j
/// with |i - j| >= 2 (body 0 the base), but for the body pairs that touch
/// in each of 200 states drawn within the joint limits (fixed seed).
/// @throws InputError if the model has no capsules, or collision geometry
/// that cannot be read (its collision_error).
SelfCollisionLimits SelfCollisionFromModel(const RobotModel& model,
                                           double min_distance);

/// Surface distance of each of limits.pairs at the pose fk (negative when
/// the capsules overlap).
Eigen::VectorXd CapsulePairDistances(const SelfCollisionLimits& limits,
                                     const ForwardKinematicsResult& fk);

/// The body pairs of limits.pairs (distinct, in order), and the smallest
/// surface distance of each at fk, for the preview.
std::vector<std::pair<int, int>> BodyPairs(const SelfCollisionLimits& limits);
Eigen::VectorXd BodyPairDistances(const SelfCollisionLimits& limits,
                                  const ForwardKinematicsResult& fk);

/// A body pair's smallest surface distance over a trajectory: between
/// their capsules and between their true shapes (hulls), and when.
struct PairDistanceOverTrajectory {
  std::pair<int, int> bodies;
  double capsules = std::numeric_limits<double>::infinity();
  double shapes = std::numeric_limits<double>::infinity();
  double t = 0.0;  // s, where the shapes come closest
  bool always_touching = false;  // left out of the design (see limits)
};

/// For each body pair of limits (BodyPairs, then always_touching), the
/// smallest distances over samples + 1 states evenly spread over one
/// period. Exact on that grid: the capsules bound the shapes, so a state's
/// shape distance (GJK) is computed only where the capsules come closer
/// than the closest shapes found so far.
std::vector<PairDistanceOverTrajectory> PairDistancesOverTrajectory(
    const RobotModel& model, const SelfCollisionLimits& limits,
    const FourierTrajectory& trajectory, int samples);

/// The design's penalty at fk: the sum over pairs of (e / length)^2 for
/// e = min_distance + clearance - distance > 0, and its gradient in q
/// (through the Jacobians of the closest points) added to *gradient.
double SelfCollisionPenalty(const RobotModel& model,
                            const SelfCollisionLimits& limits,
                            const ForwardKinematicsResult& fk,
                            double clearance,
                            double length,
                            Eigen::Ref<Eigen::VectorXd> gradient);

}  // namespace ident
