#include "ident/model/urdf_reader.h"

#include <urdf_model/model.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <unordered_map>
#include <unordered_set>

#include "ident/model/capsule_fit.h"
#include "ident/model/convex_hull.h"
#include "ident/model/internal/joint_pattern.h"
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

// The model's joint for URDF joint `uj`, mounted at `placement` in its
// parent link's frame on model joint `parent` (kBase for the base).
Joint ModelJoint(const urdf::Joint& uj, const Eigen::Isometry3d& placement,
                 int parent, const std::string& path) {
  IDENT_THROW_UNLESS(uj.type == urdf::Joint::REVOLUTE ||
                         uj.type == urdf::Joint::CONTINUOUS ||
                         uj.type == urdf::Joint::PRISMATIC,
                     path, ": joint '", uj.name,
                     "': expected type revolute, continuous, prismatic or "
                     "fixed, got another (floating or planar; --hold it to "
                     "leave it out)");
  Joint j;
  j.name = uj.name;
  j.parent = parent;
  j.type = uj.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic
                                             : JointType::kRevolute;
  j.placement = placement;
  j.axis << uj.axis.x, uj.axis.y, uj.axis.z;
  IDENT_THROW_UNLESS(j.axis.allFinite() && j.axis.norm() > 1e-9, path,
                     ": joint '", uj.name,
                     "' axis: expected a non-zero vector, got (",
                     j.axis.transpose(), ")");
  if (uj.limits && uj.type != urdf::Joint::CONTINUOUS) {
    j.limits.q_min = uj.limits->lower;
    j.limits.q_max = uj.limits->upper;
    j.limits.q_given = true;
  }
  if (uj.limits) {
    if (uj.limits->velocity > 0) j.limits.qd_max = uj.limits->velocity;
    if (uj.limits->effort > 0) j.limits.tau_max = uj.limits->effort;
  }
  return j;
}

// One walk over the URDF from the root: every joint in `model_joints`
// starts a body (its link and what hangs from it rigidly), every other
// joint is merged into the body it hangs from, fixed or held still.
class TreeWalk {
 public:
  TreeWalk(const std::string& path, const UrdfReadOptions& options,
           const std::vector<std::string>& model_joints, RobotDescription* d)
      : path_(path),
        options_(options),
        model_joints_(model_joints.begin(), model_joints.end()),
        d_(d) {}

  // Adds `root` (the base, body 0) and everything below it; a link's child
  // joints in name order, so that the model's joints come depth first,
  // parents before children. An explicit stack, not recursion: a URDF may
  // be thousands of links deep.
  void Visit(const urdf::Link& root) {
    struct Pending {
      const urdf::Link* link;
      Eigen::Isometry3d X_parent;  // the parent link in its body's frame
      int parent_body;
      bool in_held_branch;
    };
    std::vector<Pending> stack = {
        {&root, Eigen::Isometry3d::Identity(), 0, false}};
    while (!stack.empty()) {
      const Pending item = stack.back();
      stack.pop_back();
      const urdf::Link& link = *item.link;
      int body = item.parent_body;
      bool in_held_branch = item.in_held_branch;
      Eigen::Isometry3d X_body_link = Eigen::Isometry3d::Identity();
      if (&link != &root) {
        const urdf::Joint& j = *link.parent_joint;
        const Eigen::Isometry3d origin =
            ToIsometry(j.parent_to_joint_origin_transform);
        if (model_joints_.count(j.name)) {
          d_->joints.push_back(ModelJoint(j, item.X_parent * origin,
                                          body == 0 ? Joint::kBase : body - 1,
                                          path_));
          Eigen::Vector2d f = Eigen::Vector2d::Zero();
          if (j.dynamics) f << j.dynamics->damping, j.dynamics->friction;
          IDENT_THROW_UNLESS(f.allFinite() && f.minCoeff() >= 0.0, path_,
                             ": joint '", j.name, "' dynamics: expected a "
                             "non-negative damping and friction, got ", f(0),
                             " and ", f(1));
          friction_.push_back(f);
          links_.push_back(Eigen::Matrix<double, 10, 1>::Zero());
          held_.push_back(Eigen::Matrix<double, 10, 1>::Zero());
          body = static_cast<int>(d_->joints.size());
          in_held_branch = false;
        } else if (j.type == urdf::Joint::FIXED) {
          X_body_link = item.X_parent * origin;
        } else {
          const double q = HeldPosition(j, options_, path_);
          d_->held_joints.emplace_back(j.name, q);
          X_body_link = item.X_parent * HeldPlacement(j, q);
          in_held_branch = true;
        }
      }
      AddLink(link, X_body_link, body, in_held_branch);
      std::vector<const urdf::Link*> children;
      for (const auto& child : link.child_links) children.push_back(child.get());
      std::sort(children.begin(), children.end(), [](const auto* a, const auto* b) {
        return a->parent_joint->name > b->parent_joint->name;  // popped reversed
      });
      for (const urdf::Link* child : children) {
        stack.push_back({child, X_body_link, body, in_held_branch});
      }
    }
  }

  const std::vector<Eigen::Matrix<double, 10, 1>>& links() const {
    return links_;
  }
  const std::vector<Eigen::Matrix<double, 10, 1>>& held() const {
    return held_;
  }
  const std::vector<Eigen::Vector2d>& friction() const { return friction_; }
  const Eigen::Isometry3d& tip_in_body() const { return tip_in_body_; }

 private:
  // `link` at X_body_link in the frame of `body` (0 the base): its inertia,
  // its name and frame, its collision geometry.
  void AddLink(const urdf::Link& link, const Eigen::Isometry3d& X_body_link,
               int body, bool in_held_branch) {
    if (body > 0) {
      const Eigen::Matrix<double, 10, 1> inertia =
          InertialInFrame(link, X_body_link, path_);
      links_[body - 1] += inertia;
      // A held branch keeps its inertials when the URDF is exported into.
      if (in_held_branch) held_[body - 1] += inertia;
    }
    if (static_cast<int>(d_->body_links.size()) <= body) {
      d_->body_links.resize(body + 1);
      d_->body_link_frames.resize(body + 1);
    }
    d_->body_links[body].push_back(link.name);
    d_->body_link_frames[body].push_back(X_body_link);
    if (link.name == d_->tip_link) tip_in_body_ = X_body_link;
    AddCollisionGeometry(link, X_body_link, body, path_, options_, d_);
  }

  const std::string& path_;
  const UrdfReadOptions& options_;
  const std::unordered_set<std::string> model_joints_;
  RobotDescription* d_;
  std::vector<Eigen::Matrix<double, 10, 1>> links_, held_;
  std::vector<Eigen::Vector2d> friction_;  // damping, friction per joint
  Eigen::Isometry3d tip_in_body_ = Eigen::Isometry3d::Identity();
};

// Whether moving joints below `root` sit on different branches (a tree,
// not a chain with fixed frames off it).
bool MovingJointsBranch(const urdf::Link& root) {
  // Links in depth-first preorder, then counted from the leaves up.
  std::vector<const urdf::Link*> order = {&root};
  for (size_t k = 0; k < order.size(); ++k) {
    for (const auto& child : order[k]->child_links) order.push_back(child.get());
  }
  std::unordered_map<const urdf::Link*, int> below;  // moving joints under
  for (size_t k = order.size(); k-- > 0;) {
    int total = 0, children_with_some = 0;
    for (const auto& child : order[k]->child_links) {
      const int n = below[child.get()] +
                    (child->parent_joint->type != urdf::Joint::FIXED);
      total += n;
      children_with_some += n > 0;
    }
    if (children_with_some > 1) return true;
    below[order[k]] = total;
  }
  return false;
}

// The moving joints below `root` in the order the walk meets them (depth
// first, a link's joints by name).
std::vector<std::string> MovingJointNames(const urdf::Link& root) {
  std::vector<std::string> out;
  std::vector<const urdf::Link*> stack = {&root};
  while (!stack.empty()) {
    const urdf::Link* link = stack.back();
    stack.pop_back();
    if (link != &root && link->parent_joint->type != urdf::Joint::FIXED) {
      out.push_back(link->parent_joint->name);
    }
    std::vector<const urdf::Link*> children;
    for (const auto& child : link->child_links) children.push_back(child.get());
    std::sort(children.begin(), children.end(), [](const auto* a, const auto* b) {
      return a->parent_joint->name > b->parent_joint->name;  // popped reversed
    });
    stack.insert(stack.end(), children.begin(), children.end());
  }
  return out;
}

}  // namespace

RobotDescription ReadUrdf(const std::string& path,
                          const UrdfReadOptions& options) {
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfFile(path);
  const std::string root =
      options.root_link.empty() ? urdf->getRoot()->name : options.root_link;
  // A chain to a tip (named, or the single leaf of a URDF that does not
  // branch), or the tree of moving joints below the root when they branch
  // (a chain with fixed frames off it still needs its tip named).
  const bool moving_joints_branch =
      urdf->getLink(root) != nullptr && MovingJointsBranch(*urdf->getLink(root));
  const bool tree = options.tip_link.empty() &&
                    (!options.joints.empty() || moving_joints_branch);
  IDENT_THROW_UNLESS(options.joints.empty() || options.tip_link.empty(), path,
                     ": --joints ", options.joints, ": expected either a tip "
                     "link (a chain) or the joints of a tree, got both");
  RobotDescription d;
  d.name = urdf->getName();
  std::vector<std::string> model_joints;
  if (tree) {
    // ChainJoints checks the root as for a chain.
    ChainJoints(*urdf, root, root, path);
    const std::vector<std::string> moving =
        MovingJointNames(*urdf->getLink(root));
    model_joints = internal::SelectJoints(moving, options.joints, path, "URDF");
    for (const auto& [name, q] : options.hold) {
      model_joints.erase(
          std::remove(model_joints.begin(), model_joints.end(), name),
          model_joints.end());
    }
  } else {
    const std::vector<urdf::JointConstSharedPtr> chain =
        ChainJoints(*urdf, root, options.tip_link, path);
    d.tip_link = chain.empty() ? root : chain.back()->child_link_name;
    for (const auto& j : chain) {
      if (j->type != urdf::Joint::FIXED) model_joints.push_back(j->name);
    }
  }
  TreeWalk walk(path, options, model_joints, &d);
  // The base (body 0) is the root and what is fixed to it: its inertia
  // does not matter, its collision geometry does.
  walk.Visit(*urdf->getLink(root));
  IDENT_THROW_UNLESS(!d.joints.empty(), path,
                     tree ? ": tree below '" : ": chain '", root,
                     tree ? "" : "' to '" + d.tip_link,
                     "': expected at least one moving joint, got none");
  // A joint to hold that is not held: a joint of the model, or not in the
  // URDF.
  for (const auto& asked : options.hold) {
    const std::string& name = asked.first;  // a lambda cannot capture a binding
    std::vector<std::string> held;
    for (const auto& [h, q] : d.held_joints) held.push_back(h);
    if (std::find(held.begin(), held.end(), name) != held.end()) continue;
    const bool in_model = std::any_of(
        d.joints.begin(), d.joints.end(),
        [&](const Joint& j) { return j.name == name; });
    IDENT_THROW_UNLESS(false, path, ": --hold ", name, ": expected a moving "
                       "joint ", tree ? "of the tree below " + root
                                      : "off the chain " + root + " -> " + d.tip_link,
                       ", got ", in_model ? "a joint of the chain"
                       : "no such joint" + internal::NearestNames(
                                               name, tree ? MovingJointNames(*urdf->getLink(root))
                                                          : held));
  }
  std::unordered_set<std::string> in_a_body;
  for (const auto& body : d.body_links) in_a_body.insert(body.begin(), body.end());
  std::vector<urdf::LinkSharedPtr> all_links;
  urdf->getLinks(all_links);
  for (const auto& link : all_links) {
    if (!in_a_body.count(link->name)) d.links_outside.push_back(link->name);
  }
  std::sort(d.links_outside.begin(), d.links_outside.end());
  // A chain's tool is its tip link; a tree's the last joint's link.
  d.tool = tree ? Eigen::Isometry3d::Identity() : walk.tip_in_body();
  d.urdf = path;
  d.root_link = root;
  const std::vector<Eigen::Matrix<double, 10, 1>>& links = walk.links();
  const std::vector<Eigen::Matrix<double, 10, 1>>& held = walk.held();
  const std::vector<Eigen::Vector2d>& friction = walk.friction();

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
