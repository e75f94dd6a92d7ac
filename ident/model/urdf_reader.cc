#include "ident/model/urdf_reader.h"

#include <urdf_model/model.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "ident/model/capsule_fit.h"
#include "ident/model/convex_hull.h"
#include "ident/model/internal/mesh_file.h"
#include "ident/model/internal/urdf_document.h"
#include "ident/support/error.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace {

using internal::ChainJoints;
using internal::ParseUrdfFile;

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::Quaterniond(
          pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

// Standard parameters of a URDF link's inertial, expressed in a frame F
// where the link frame sits at X_F_link.
Eigen::Matrix<double, 10, 1> InertialInFrame(const urdf::Link& link,
                                             const Eigen::Isometry3d& X_F_link,
                                             const std::string& path) {
  Eigen::Matrix<double, 10, 1> p = Eigen::Matrix<double, 10, 1>::Zero();
  if (!link.inertial) return p;
  const urdf::Inertial& in = *link.inertial;
  IDENT_THROW_UNLESS(std::isfinite(in.mass) && in.mass >= 0.0,
                     path,
                     ": link '",
                     link.name,
                     "' inertial/mass: expected a non-negative number, got ",
                     in.mass);
  Eigen::Matrix3d I_c;
  // clang-format off
  I_c << in.ixx, in.ixy, in.ixz,
         in.ixy, in.iyy, in.iyz,
         in.ixz, in.iyz, in.izz;
  // clang-format on
  const Eigen::Isometry3d X_F_com = X_F_link * ToIsometry(in.origin);
  const Eigen::Matrix3d R = X_F_com.linear();
  p = LinkParametersFromCom(
      in.mass, X_F_com.translation(), R * I_c * R.transpose());
  IDENT_THROW_UNLESS(IsPhysicallyValid(p, 1e-9),
                     path,
                     ": link '",
                     link.name,
                     "' inertial: expected a physically valid inertia "
                     "(positive definite, triangle inequalities), got one "
                     "that is not");
  return p;
}

// Where a URDF mesh file is: file:// and relative names from the URDF's
// folder; package://pkg/rest (no ROS to ask) as pkg/rest in the package
// paths (--package-path, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH/share) or
// the URDF's folder or one of its parents. Empty if none exists.
std::string FindMesh(const std::string& name, const std::string& urdf_path,
                     const std::vector<std::string>& package_paths) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::absolute(fs::path(urdf_path)).parent_path();
  const std::string file = "file://", package = "package://";
  std::vector<fs::path> candidates;
  if (name.rfind(package, 0) == 0) {
    const std::string rest = name.substr(package.size());
    const std::string pkg = rest.substr(0, rest.find('/'));
    const std::string inside =
        rest.find('/') == std::string::npos ? "" : rest.substr(rest.find('/') + 1);
    // As ROS resolves package://: ROS_PACKAGE_PATH (ROS 1: folders holding
    // packages, here or one level down), then AMENT_PREFIX_PATH (ROS 2:
    // install prefixes, packages in share/), then the URDF's own folders.
    auto each = [](const char* variable, const auto& visit) {
      const char* value = std::getenv(variable);
      if (value == nullptr) return;
      std::string list = value;
      for (size_t at = 0; at <= list.size();) {
        const size_t end = std::min(list.find(':', at), list.size());
        if (end > at) visit(fs::path(list.substr(at, end - at)));
        at = end + 1;
      }
    };
    std::error_code error;
    auto package_folder = [&](const fs::path& dir) {
      candidates.push_back(dir / pkg / inside);
      if (dir.filename() == pkg) candidates.push_back(dir / inside);
      for (const auto& entry : fs::directory_iterator(dir, error)) {
        if (entry.is_directory(error)) {
          candidates.push_back(entry.path() / pkg / inside);
        }
      }
    };
    for (const std::string& dir : package_paths) package_folder(dir);
    each("ROS_PACKAGE_PATH", package_folder);
    each("AMENT_PREFIX_PATH", [&](const fs::path& prefix) {
      candidates.push_back(prefix / "share" / pkg / inside);
    });
    for (fs::path dir = folder;; dir = dir.parent_path()) {
      candidates.push_back(dir / pkg / inside);
      if (dir.filename() == pkg) candidates.push_back(dir / inside);
      if (dir == dir.parent_path()) break;
    }
  } else if (name.rfind(file, 0) == 0) {
    candidates.push_back(name.substr(file.size()));
  } else {
    candidates.push_back(fs::path(name).is_absolute() ? fs::path(name)
                                                      : folder / name);
  }
  std::error_code error;
  for (const fs::path& c : candidates) {
    if (fs::is_regular_file(c, error)) return c.string();
  }
  return "";
}

// Capsules around `link`'s collision geometry and the geometry itself (its
// convex hull, for the final check), placed by X_F_link in the frame of
// `body`; a mesh we cannot read leaves its reason in d->collision_error
// (only a self-collision check needs the geometry).
void AddCollisionGeometry(const urdf::Link& link,
                          const Eigen::Isometry3d& X_F_link,
                          int body,
                          const std::string& path,
                          const UrdfReadOptions& options,
                          RobotDescription* d) {
  for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    const Eigen::Isometry3d X = X_F_link * ToIsometry(collision->origin);
    const urdf::Geometry& g = *collision->geometry;
    std::vector<Capsule> capsules;
    ConvexShape shape;
    if (g.type == urdf::Geometry::SPHERE) {
      const double radius = static_cast<const urdf::Sphere&>(g).radius;
      capsules = {SphereCapsule(X, radius)};
      shape.points = {X.translation()};
      shape.radius = radius;
    } else if (g.type == urdf::Geometry::BOX) {
      const urdf::Vector3& dim = static_cast<const urdf::Box&>(g).dim;
      const Eigen::Vector3d half = Eigen::Vector3d(dim.x, dim.y, dim.z) / 2;
      capsules = {BoxCapsule(X, 2 * half)};
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d sign((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1,
                                   (corner & 4) ? 1 : -1);
        shape.points.push_back(X * sign.cwiseProduct(half));
      }
    } else if (g.type == urdf::Geometry::CYLINDER) {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(g);
      capsules = {CylinderCapsule(X, cylinder.radius, cylinder.length)};
      const Eigen::Vector3d axis = X.linear().col(2);
      shape.points = {X.translation() - cylinder.length / 2 * axis,
                      X.translation() + cylinder.length / 2 * axis};
      shape.disc_axis = axis;
      shape.disc_radius = cylinder.radius;
    } else if (g.type == urdf::Geometry::MESH) {
      const auto& mesh = static_cast<const urdf::Mesh&>(g);
      if (!options.collision_meshes) {
        if (d->collision_error.empty()) {
          d->collision_error = internal::StrCat(
              path, ": link '", link.name, "' collision mesh '", mesh.filename,
              "': not read (meshes are read for a self-collision check)");
        }
        continue;
      }
      const std::string file =
          FindMesh(mesh.filename, path, options.package_paths);
      if (file.empty()) {
        if (d->collision_error.empty()) {
          d->collision_error = internal::StrCat(
              path, ": link '", link.name, "' collision mesh '", mesh.filename,
              "': expected a file beside the URDF, in a parent folder or "
              "on ROS_PACKAGE_PATH / AMENT_PREFIX_PATH / --package-path, "
              "found none");
        }
        continue;
      }
      std::vector<Eigen::Vector3d> vertices;
      try {
        vertices = MeshVertices(file);
      } catch (const InputError& e) {
        if (d->collision_error.empty()) {
          d->collision_error = internal::StrCat(
              path, ": link '", link.name, "' collision mesh: ", e.what());
        }
        continue;
      }
      const Eigen::Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      for (Eigen::Vector3d& v : vertices) v = X * v.cwiseProduct(scale);
      const ConvexHull hull = ComputeConvexHull(vertices);
      capsules = FitCapsules(hull);
      shape.points = hull.vertices;
    } else {
      continue;
    }
    for (Capsule& c : capsules) {
      c.body = body;
      d->collision.push_back(c);
    }
    shape.body = body;
    d->collision_hulls.push_back(std::move(shape));
  }
}

// Where a moving joint off the chain is held: as asked, else the middle
// of its range (0 without one).
double HeldPosition(const urdf::Joint& j, const UrdfReadOptions& options,
                    const std::string& path) {
  const auto asked = options.hold.find(j.name);
  const bool limited = j.limits && j.type != urdf::Joint::CONTINUOUS &&
                       j.limits->upper >= j.limits->lower;
  if (asked == options.hold.end()) {
    return limited ? (j.limits->lower + j.limits->upper) / 2 : 0.0;
  }
  IDENT_THROW_UNLESS(
      std::isfinite(asked->second) &&
          (!limited || (asked->second >= j.limits->lower &&
                        asked->second <= j.limits->upper)),
      path, ": --hold ", j.name, ": expected a position within the joint's "
      "limits [", limited ? j.limits->lower : -INFINITY, ", ",
      limited ? j.limits->upper : INFINITY, "], got ", asked->second);
  return asked->second;
}

// The placement of a held joint's child: its origin, then its motion by q.
Eigen::Isometry3d HeldPlacement(const urdf::Joint& j, double q) {
  Eigen::Isometry3d X = ToIsometry(j.parent_to_joint_origin_transform);
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (axis.norm() < 1e-9) return X;
  if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
    X.rotate(Eigen::AngleAxisd(q, axis.normalized()));
  } else if (j.type == urdf::Joint::PRISMATIC) {
    X.translate(q * axis.normalized());
  }  // floating and planar joints are held at their origin
  return X;
}

// Adds the inertia of `link` and of everything hanging from it off the
// chain (except `skip`, the next link of the chain) to `acc` (none for the
// base), and their collision geometry to body `body` of *d: fixed
// branches (sensors, flanges) and moving ones (fingers), held still.
void MergeSubtree(const urdf::Link& link,
                  const Eigen::Isometry3d& X_F_link,
                  const std::string& skip,
                  const std::string& path,
                  const UrdfReadOptions& options,
                  Eigen::Matrix<double, 10, 1>* acc,
                  int body,
                  RobotDescription* d,
                  Eigen::Matrix<double, 10, 1>* held = nullptr,
                  bool in_held_branch = false) {
  if (acc != nullptr) {
    const Eigen::Matrix<double, 10, 1> inertia =
        InertialInFrame(link, X_F_link, path);
    *acc += inertia;
    // A held branch keeps its inertials when the URDF is exported into.
    if (in_held_branch && held != nullptr) *held += inertia;
  }
  if (static_cast<int>(d->body_links.size()) <= body) {
    d->body_links.resize(body + 1);
  }
  d->body_links[body].push_back(link.name);
  AddCollisionGeometry(link, X_F_link, body, path, options, d);
  for (const auto& child_link : link.child_links) {
    const auto& j = child_link->parent_joint;
    if (child_link->name == skip) continue;
    Eigen::Isometry3d X_child =
        ToIsometry(j->parent_to_joint_origin_transform);
    const bool moving = j->type != urdf::Joint::FIXED;
    if (moving) {
      const double q = HeldPosition(*j, options, path);
      d->held_joints.emplace_back(j->name, q);
      X_child = HeldPlacement(*j, q);
    }
    MergeSubtree(*child_link, X_F_link * X_child, "", path, options, acc,
                 body, d, held, in_held_branch || moving);
  }
}

}  // namespace

RobotDescription ReadUrdf(const std::string& path,
                          const UrdfReadOptions& options) {
  const std::string& root_link = options.root_link;
  const std::string& tip_link = options.tip_link;
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfFile(path);
  const std::vector<urdf::JointConstSharedPtr> chain =
      ChainJoints(*urdf, root_link, tip_link, path);
  const std::string root =
      root_link.empty() ? urdf->getRoot()->name : root_link;
  const std::string tip = chain.empty() ? root : chain.back()->child_link_name;
  RobotDescription d;
  d.name = urdf->getName();
  std::vector<Eigen::Matrix<double, 10, 1>> links, held;
  std::vector<Eigen::Vector2d> friction;  // damping, friction per joint
  // Placement accumulated since the last moving link (or the base).
  Eigen::Isometry3d X_acc = Eigen::Isometry3d::Identity();
  // The base (body 0) is the root and what is fixed to it: its inertia
  // does not matter, its collision geometry does.
  MergeSubtree(*urdf->getLink(root), X_acc,
               chain.empty() ? "" : chain.front()->child_link_name, path,
               options, nullptr, 0, &d);
  for (size_t c = 0; c < chain.size(); ++c) {
    const urdf::Joint& uj = *chain[c];
    const auto child = urdf->getLink(uj.child_link_name);
    const std::string next =
        c + 1 < chain.size() ? chain[c + 1]->child_link_name : "";
    const Eigen::Isometry3d origin =
        ToIsometry(uj.parent_to_joint_origin_transform);
    if (uj.type == urdf::Joint::FIXED) {
      X_acc = X_acc * origin;
      MergeSubtree(*child, X_acc, next, path, options,
                   links.empty() ? nullptr : &links.back(),
                   static_cast<int>(links.size()), &d,
                   held.empty() ? nullptr : &held.back());
      continue;
    }
    IDENT_THROW_UNLESS(uj.type == urdf::Joint::REVOLUTE ||
                           uj.type == urdf::Joint::CONTINUOUS ||
                           uj.type == urdf::Joint::PRISMATIC,
                       path,
                       ": joint '",
                       uj.name,
                       "': expected type revolute, continuous, prismatic or "
                       "fixed, got another (floating or planar)");
    Joint j;
    j.name = uj.name;
    j.type = uj.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic
                                               : JointType::kRevolute;
    j.placement = X_acc * origin;
    j.axis << uj.axis.x, uj.axis.y, uj.axis.z;
    IDENT_THROW_UNLESS(j.axis.allFinite() && j.axis.norm() > 1e-9,
                       path,
                       ": joint '",
                       uj.name,
                       "' axis: expected a non-zero vector, got (",
                       j.axis.transpose(),
                       ")");
    if (uj.limits && uj.type != urdf::Joint::CONTINUOUS) {
      j.limits.q_min = uj.limits->lower;
      j.limits.q_max = uj.limits->upper;
      j.limits.q_given = true;
    }
    if (uj.limits) {
      if (uj.limits->velocity > 0) j.limits.qd_max = uj.limits->velocity;
      if (uj.limits->effort > 0) j.limits.tau_max = uj.limits->effort;
    }
    Eigen::Vector2d f = Eigen::Vector2d::Zero();
    if (uj.dynamics) f << uj.dynamics->damping, uj.dynamics->friction;
    IDENT_THROW_UNLESS(f.allFinite() && f.minCoeff() >= 0.0, path, ": joint '",
                       uj.name, "' dynamics: expected a non-negative damping "
                       "and friction, got ", f(0), " and ", f(1));
    friction.push_back(f);
    d.joints.push_back(j);
    X_acc = Eigen::Isometry3d::Identity();
    links.push_back(Eigen::Matrix<double, 10, 1>::Zero());
    held.push_back(Eigen::Matrix<double, 10, 1>::Zero());
    MergeSubtree(*child, X_acc, next, path, options, &links.back(),
                 static_cast<int>(links.size()), &d, &held.back());
  }
  IDENT_THROW_UNLESS(!d.joints.empty(),
                     path,
                     ": chain '",
                     root,
                     "' to '",
                     tip,
                     "': expected at least one moving joint, got none");
  // A joint to hold that is not held: on the chain, or not in the URDF.
  for (const auto& asked : options.hold) {
    const std::string& name = asked.first;  // a lambda cannot capture a binding
    std::vector<std::string> held;
    for (const auto& [h, q] : d.held_joints) held.push_back(h);
    if (std::find(held.begin(), held.end(), name) != held.end()) continue;
    const bool on_chain = std::any_of(
        d.joints.begin(), d.joints.end(),
        [&](const Joint& j) { return j.name == name; });
    IDENT_THROW_UNLESS(false, path, ": --hold ", name, ": expected a moving "
                       "joint off the chain ", root, " -> ", tip, ", got ",
                       on_chain ? "a joint of the chain"
                                : "no such joint" + internal::NearestNames(name, held));
  }
  std::vector<urdf::LinkSharedPtr> all_links;
  urdf->getLinks(all_links);
  for (const auto& link : all_links) {
    const bool in_a_body = std::any_of(
        d.body_links.begin(), d.body_links.end(), [&](const auto& body) {
          return std::find(body.begin(), body.end(), link->name) != body.end();
        });
    if (!in_a_body) d.links_outside.push_back(link->name);
  }
  std::sort(d.links_outside.begin(), d.links_outside.end());
  d.tool = X_acc;
  d.urdf = path;
  d.root_link = root;
  d.tip_link = tip;

  DynamicParameters p;
  p.links.resize(10, static_cast<Eigen::Index>(links.size()));
  d.kept_in_file.resize(10, p.links.cols());
  for (size_t i = 0; i < links.size(); ++i) {
    p.links.col(i) = links[i];
    d.kept_in_file.col(i) = held[i];
  }
  // URDF's damping and friction: the drive's viscous and Coulomb terms.
  p.drive.setZero(4, p.links.cols());
  for (size_t i = 0; i < friction.size(); ++i) {
    p.drive.block<2, 1>(1, static_cast<Eigen::Index>(i)) = friction[i];
  }
  d.parameters = p;
  return d;
}

}  // namespace ident
