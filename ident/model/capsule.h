#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ident {

/// The points within `radius` of the segment a-b (a sphere when a == b),
/// fixed to one body of the chain and given in its frame: body 0 is the base
/// (frame 0), body i is link i (frame i).
struct Capsule {
  int body = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// The closest points of segments p0-p1 and q0-q1.
struct SegmentClosestPoints {
  Eigen::Vector3d on_p, on_q;
  double distance() const { return (on_p - on_q).norm(); }
};
SegmentClosestPoints ClosestPoints(const Eigen::Vector3d& p0,
                                   const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& q0,
                                   const Eigen::Vector3d& q1);

/// Capsules that contain a box of the given full sizes, a cylinder of the
/// given radius and length along z, and a sphere, each placed by X in the
/// body's frame (URDF collision geometry).
Capsule BoxCapsule(const Eigen::Isometry3d& X, const Eigen::Vector3d& sizes);
Capsule CylinderCapsule(const Eigen::Isometry3d& X, double radius,
                        double length);
Capsule SphereCapsule(const Eigen::Isometry3d& X, double radius);

}  // namespace ident
