#include "ident/model/internal/mjcf_document.h"

#include "ident/model/internal/joint_pattern.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/model/capsule_fit.h"
#include "ident/model/convex_hull.h"
#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace internal {
namespace {

// MuJoCo's default handler also appends warnings to MUJOCO_LOG.TXT in the
// working folder; the compiler's own warnings come back with the model.
void IgnoreWarning(const char*) {}

struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

Eigen::Isometry3d Pose(const mjtNum* pos, const mjtNum* quat) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3])
                   .normalized()
                   .toRotationMatrix();
  X.translation() << pos[0], pos[1], pos[2];
  return X;
}

Eigen::Vector3d Vec(const mjtNum* v) { return {v[0], v[1], v[2]}; }

std::vector<std::string> AllNames(const mjModel& m, mjtObj type, int count) {
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) {
    const char* name = mj_id2name(&m, type, i);
    if (name != nullptr) names.emplace_back(name);
  }
  return names;
}

// The body's inertia, mass at its centre (ipos) and principal axes (iquat),
// in a frame F where the body frame sits at X_F_body.
Eigen::Matrix<double, 10, 1> BodyInertiaIn(const mjModel& m, int body,
                                           const Eigen::Isometry3d& X_F_body) {
  const Eigen::Isometry3d X =
      X_F_body * Pose(m.body_ipos + 3 * body, m.body_iquat + 4 * body);
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Matrix3d I_c =
      R * Vec(m.body_inertia + 3 * body).asDiagonal() * R.transpose();
  return LinkParametersFromCom(m.body_mass[body], X.translation(), I_c);
}

// Capsules around a body's collision geoms (contype or conaffinity set)
// and the geoms themselves, in frame F of model body `link`. Planes and
// height fields are the scene's floor, not the robot.
void AddCollisionGeoms(const mjModel& m, int body,
                       const Eigen::Isometry3d& X_F_body, int link,
                       RobotDescription* d) {
  for (int g = m.body_geomadr[body];
       g >= 0 && g < m.body_geomadr[body] + m.body_geomnum[body]; ++g) {
    if (m.geom_contype[g] == 0 && m.geom_conaffinity[g] == 0) continue;
    const Eigen::Isometry3d X =
        X_F_body * Pose(m.geom_pos + 3 * g, m.geom_quat + 4 * g);
    const mjtNum* size = m.geom_size + 3 * g;
    std::vector<Capsule> capsules;
    ConvexShape shape;
    const Eigen::Vector3d axis = X.linear().col(2);
    switch (m.geom_type[g]) {
      case mjGEOM_SPHERE:
        capsules = {SphereCapsule(X, size[0])};
        shape.points = {X.translation()};
        shape.radius = size[0];
        break;
      case mjGEOM_CAPSULE: {
        Capsule c;
        c.a = X.translation() - size[1] * axis;
        c.b = X.translation() + size[1] * axis;
        c.radius = size[0];
        capsules = {c};
        shape.points = {c.a, c.b};
        shape.radius = size[0];
        break;
      }
      case mjGEOM_CYLINDER:
        capsules = {CylinderCapsule(X, size[0], 2 * size[1])};
        shape.points = {X.translation() - size[1] * axis,
                        X.translation() + size[1] * axis};
        shape.disc_axis = axis;
        shape.disc_radius = size[0];
        break;
      case mjGEOM_BOX:
      case mjGEOM_ELLIPSOID: {  // an ellipsoid by the box around it
        const Eigen::Vector3d half = Vec(size);
        capsules = {BoxCapsule(X, 2 * half)};
        for (int corner = 0; corner < 8; ++corner) {
          const Eigen::Vector3d sign((corner & 1) ? 1 : -1,
                                     (corner & 2) ? 1 : -1,
                                     (corner & 4) ? 1 : -1);
          shape.points.push_back(X * sign.cwiseProduct(half));
        }
        break;
      }
      case mjGEOM_MESH: {
        const int mesh = m.geom_dataid[g];
        if (mesh < 0) continue;
        std::vector<Eigen::Vector3d> vertices;
        const float* v = m.mesh_vert + 3 * m.mesh_vertadr[mesh];
        for (int k = 0; k < m.mesh_vertnum[mesh]; ++k) {
          vertices.push_back(
              X * Eigen::Vector3d(v[3 * k], v[3 * k + 1], v[3 * k + 2]));
        }
        const ConvexHull hull = ComputeConvexHull(vertices);
        capsules = FitCapsules(hull);
        shape.points = hull.vertices;
        break;
      }
      default:
        continue;
    }
    for (Capsule& c : capsules) {
      c.body = link;
      d->collision.push_back(c);
    }
    shape.body = link;
    d->collision_hulls.push_back(std::move(shape));
  }
}

bool HasJointOfType(const mjModel& m, int body, int type) {
  for (int j = m.body_jntadr[body];
       j >= 0 && j < m.body_jntadr[body] + m.body_jntnum[body]; ++j) {
    if (m.jnt_type[j] == type) return true;
  }
  return false;
}

// The largest torque the actuators on `joint` apply: gear times their force
// range, or a motor's gain times its control range; +inf when one is
// unbounded, or when none drives the joint.
double TorqueLimit(const mjModel& m, int joint) {
  double limit = 0.0;
  bool driven = false;
  for (int a = 0; a < m.nu; ++a) {
    if ((m.actuator_trntype[a] != mjTRN_JOINT &&
         m.actuator_trntype[a] != mjTRN_JOINTINPARENT) ||
        m.actuator_trnid[2 * a] != joint) {
      continue;
    }
    driven = true;
    const double gear = std::abs(m.actuator_gear[6 * a]);
    const mjtNum* force = m.actuator_forcerange + 2 * a;
    const mjtNum* ctrl = m.actuator_ctrlrange + 2 * a;
    if (m.actuator_forcelimited[a]) {
      limit += gear * std::max(std::abs(force[0]), std::abs(force[1]));
    } else if (m.actuator_gaintype[a] == mjGAIN_FIXED &&
               m.actuator_biastype[a] == mjBIAS_NONE &&
               m.actuator_ctrllimited[a]) {
      limit += gear * std::abs(m.actuator_gainprm[mjNGAIN * a]) *
               std::max(std::abs(ctrl[0]), std::abs(ctrl[1]));
    } else {
      return std::numeric_limits<double>::infinity();
    }
  }
  return driven && limit > 0 ? limit : std::numeric_limits<double>::infinity();
}

}  // namespace

std::string MjBodyName(const mjModel& m, int body) {
  const char* name = mj_id2name(&m, mjOBJ_BODY, body);
  return name != nullptr ? name : "body" + std::to_string(body);
}

std::string MjJointName(const mjModel& m, int joint) {
  const char* name = mj_id2name(&m, mjOBJ_JOINT, joint);
  return name != nullptr ? name : "joint" + std::to_string(joint);
}

MjModelPtr CompileMjcf(const std::string& path) {
  CheckInputFile(path, kMaxSmallFileBytes);
  if (mju_user_warning == nullptr) mju_user_warning = &IgnoreWarning;
  char error[2048] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  if (m == nullptr) {
    std::string message = error;
    std::replace(message.begin(), message.end(), '\n', ' ');
    while (!message.empty() && message.back() == ' ') message.pop_back();
    ThrowInputError(path + ": MuJoCo refused it: " + message);
  }
  return MjModelPtr(m);
}

MjcfChain ReadMjcfChain(const std::string& path,
                        const MjcfReadOptions& options) {
  MjcfChain chain;
  chain.model = CompileMjcf(path);
  const mjModel& m = *chain.model;
  const std::vector<std::string> body_names = AllNames(m, mjOBJ_BODY, m.nbody);
  auto body_by_name = [&](const std::string& name, const char* role) {
    const int id = mj_name2id(&m, mjOBJ_BODY, name.c_str());
    IDENT_THROW_UNLESS(id >= 0, path, ": ", role, " body '", name,
                       "': expected a body of the model, got none by that "
                       "name", NearestNames(name, body_names));
    return id;
  };
  std::vector<std::vector<int>> children(m.nbody);
  for (int b = 1; b < m.nbody; ++b) children[m.body_parentid[b]].push_back(b);
  // Bodies that float freely (objects in a scene) with what hangs from them.
  auto floating = [&](int b) { return HasJointOfType(m, b, mjJNT_FREE); };

  const int root =
      options.root_body.empty() ? 0 : body_by_name(options.root_body, "root");
  // The robot: the bodies below the root that are not objects of the scene
  // (on a free joint), with what hangs from them.
  std::vector<bool> robot(m.nbody, false);
  {
    std::vector<int> stack = {root};
    while (!stack.empty()) {
      const int b = stack.back();
      stack.pop_back();
      if (b != root && floating(b)) continue;
      robot[b] = true;
      for (int c : children[b]) stack.push_back(c);
    }
  }
  IDENT_THROW_UNLESS(options.joints.empty() || options.tip_body.empty(), path,
                     ": --joints ", options.joints, ": expected either a tip "
                     "body (a chain) or the joints of a tree, got both");
  // A tree's joints that --joints picks (all without it).
  std::vector<std::string> moving;
  for (int j = 0; j < m.njnt; ++j) {
    if (robot[m.jnt_bodyid[j]] && m.jnt_bodyid[j] != root &&
        (m.jnt_type[j] == mjJNT_HINGE || m.jnt_type[j] == mjJNT_SLIDE)) {
      moving.push_back(MjJointName(m, j));
    }
  }
  const std::vector<std::string> picked =
      SelectJoints(moving, options.joints, path, "MJCF");
  // A body is held, all its joints, when one of them is held or none is
  // picked.
  auto held_body = [&](int b) {
    bool any_picked = false;
    for (int j = m.body_jntadr[b];
         j >= 0 && j < m.body_jntadr[b] + m.body_jntnum[b]; ++j) {
      if (options.hold.count(MjJointName(m, j))) return true;
      any_picked = any_picked || std::find(picked.begin(), picked.end(),
                                           MjJointName(m, j)) != picked.end();
    }
    return !any_picked;
  };
  // Whether bodies with joints sit on different branches below `b` (a
  // tree; fixed bodies off a chain do not make one), and how many there are.
  bool jointed_bodies_branch = false;
  auto jointed_below = [&](auto&& self, int b) -> int {
    int total = 0, children_with_some = 0;
    for (int c : children[b]) {
      if (!robot[c]) continue;
      const int below = self(self, c) + (m.body_jntnum[c] > 0);
      total += below;
      children_with_some += below > 0;
    }
    if (children_with_some > 1) jointed_bodies_branch = true;
    return total;
  };
  jointed_below(jointed_below, root);
  const bool tree = options.tip_body.empty() &&
                    (jointed_bodies_branch || !options.joints.empty());

  int tip = options.tip_body.empty() ? -1 : body_by_name(options.tip_body, "tip");
  if (tip < 0 && !tree) {
    std::vector<int> leaves;
    for (int b = 0; b < m.nbody; ++b) {
      if (robot[b] && b != root &&
          std::none_of(children[b].begin(), children[b].end(),
                       [&](int c) { return robot[c]; })) {
        leaves.push_back(b);
      }
    }
    if (leaves.empty()) {
      // Nothing below the root but bodies that float: a robot on a free
      // joint.
      for (int b : children[root]) {
        IDENT_THROW_UNLESS(!floating(b), path, ": body '", MjBodyName(m, b),
                           "': expected a fixed base (hinge and slide joints "
                           "on the chain), got a free joint");
      }
    }
    std::string names;
    for (int b : leaves) names += (names.empty() ? "'" : ", '") + MjBodyName(m, b) + "'";
    IDENT_THROW_UNLESS(leaves.size() == 1, path, ": expected one leaf body "
                       "below '", MjBodyName(m, root), "' to end the chain "
                       "(or tip: / --tip), got ", leaves.size(),
                       leaves.empty() ? "" : ": " + names);
    tip = leaves.front();
  }
  // The bodies whose joints are the model's: a chain's from the root to
  // the tip, a tree's all that have joints and are not held.
  std::vector<bool> on_chain(m.nbody, false);
  on_chain[root] = true;
  if (tree) {
    for (int b = 0; b < m.nbody; ++b) {
      on_chain[b] = on_chain[b] ||
                    (robot[b] && m.body_jntnum[b] > 0 && !held_body(b));
    }
  } else {
    for (int b = tip; b != root; b = m.body_parentid[b]) {
      IDENT_THROW_UNLESS(b != 0, path, ": tip body '", MjBodyName(m, tip),
                         "': expected a body below the root '",
                         MjBodyName(m, root), "', got one outside it");
      on_chain[b] = true;
    }
  }
  std::vector<bool> chain_joint(m.njnt, false);
  for (int b = 0; b < m.nbody; ++b) {
    if (!on_chain[b] || b == root) continue;
    for (int j = m.body_jntadr[b]; j >= 0 && j < m.body_jntadr[b] + m.body_jntnum[b]; ++j) {
      chain_joint[j] = true;
    }
  }

  IDENT_THROW_UNLESS(m.ntendon == 0, path, ": tendon '",
                     mj_id2name(&m, mjOBJ_TENDON, 0) != nullptr
                         ? mj_id2name(&m, mjOBJ_TENDON, 0)
                         : "tendon0",
                     "': expected no tendons (they couple joints, which the "
                     "chain's drives do not), got ", m.ntendon);
  for (int e = 0; e < m.neq; ++e) {
    if (!m.eq_active[e]) continue;
    const int type = m.eq_type[e];
    const int a = m.eq_obj1id[e], b = m.eq_obj2id[e];
    const bool touches =
        type == mjEQ_JOINT
            ? (a >= 0 && chain_joint[a]) || (b >= 0 && chain_joint[b])
            : (type == mjEQ_CONNECT || type == mjEQ_WELD) &&
                  ((a >= 0 && on_chain[a] && a != root) ||
                   (b >= 0 && on_chain[b] && b != root));
    const char* name = mj_id2name(&m, mjOBJ_EQUALITY, e);
    IDENT_THROW_UNLESS(!touches, path, ": equality '",
                       name != nullptr ? name : "equality" + std::to_string(e),
                       "': expected no equality constraint on the chain's "
                       "joints or bodies, got one");
  }

  // The configuration everything off the chain is held in.
  std::unique_ptr<mjData, MjDataDeleter> data(mj_makeData(&m));
  std::vector<std::string> held_names;
  // Held still and merged into the link they hang from.
  std::vector<bool> in_branch(m.nbody, false);
  for (int b = 0; b < m.nbody; ++b) in_branch[b] = robot[b] && !on_chain[b];
  for (const auto& [name, q] : options.hold) {
    const int j = mj_name2id(&m, mjOBJ_JOINT, name.c_str());
    std::vector<std::string> branch_joints;
    for (int k = 0; k < m.njnt; ++k) {
      if (in_branch[m.jnt_bodyid[k]]) branch_joints.push_back(MjJointName(m, k));
    }
    IDENT_THROW_UNLESS(j >= 0 && in_branch[m.jnt_bodyid[j]], path,
                       ": --hold ", name, ": expected a joint off the chain ",
                       MjBodyName(m, root), " -> ", MjBodyName(m, tip), ", got ",
                       j < 0 ? "no such joint" + NearestNames(name, branch_joints)
                             : (chain_joint[j] ? "a joint of the chain"
                                               : "a joint outside the chain's bodies"));
    IDENT_THROW_UNLESS(m.jnt_type[j] == mjJNT_HINGE || m.jnt_type[j] == mjJNT_SLIDE,
                       path, ": --hold ", name, ": expected a hinge or slide "
                       "joint, got a ball or free joint");
    const mjtNum* range = m.jnt_range + 2 * j;
    IDENT_THROW_UNLESS(std::isfinite(q) && (!m.jnt_limited[j] ||
                                            (q >= range[0] && q <= range[1])),
                       path, ": --hold ", name, ": expected a position within "
                       "the joint's range [", range[0], ", ", range[1],
                       "], got ", q);
    data->qpos[m.jnt_qposadr[j]] = q;
  }
  mj_kinematics(&m, data.get());
  auto world = [&](int b) {
    return Pose(data->xpos + 3 * b, data->xquat + 4 * b);
  };

  RobotDescription& d = chain.description;
  d.name = m.names[0] != '\0' ? m.names : "mjcf";
  d.gravity = (m.opt.disableflags & mjDSBL_GRAVITY) ? Eigen::Vector3d::Zero()
                                                    : Vec(m.opt.gravity);
  d.base = world(root);
  d.root_link = MjBodyName(m, root);
  d.tip_link = tree ? "" : MjBodyName(m, tip);
  d.body_links.resize(1);
  std::vector<Eigen::Matrix<double, 10, 1>> links;
  std::vector<Eigen::Vector4d> drive;
  std::vector<Eigen::Matrix<double, 10, 1>> own;

  // Body `b` and everything below it: a body whose joints are the model's
  // starts a link (each of its joints one, the frames between them
  // massless) on the link it hangs from; any other body is merged into
  // link `link` (0 the base, whose inertia does not matter), whose frame
  // is the world pose of body `frame`. Bodies in MuJoCo's order: depth
  // first, as the file writes them.
  int last_frame = root;
  auto walk = [&](auto&& self, int b, int link, int frame) -> void {
    // An object of the scene (a chain through one is refused below).
    if (b != root && !robot[b] && !on_chain[b]) return;
    const int first = m.body_jntadr[b];
    const int count = b == root || !on_chain[b] ? 0 : m.body_jntnum[b];
    for (int j = first; j >= 0 && j < first + count; ++j) {
      const std::string name = MjJointName(m, j);
      IDENT_THROW_UNLESS(m.jnt_type[j] != mjJNT_FREE, path, ": joint '", name,
                         "' of body '", MjBodyName(m, b), "': expected a "
                         "fixed base (hinge and slide joints on the chain), "
                         "got a free joint");
      IDENT_THROW_UNLESS(m.jnt_type[j] != mjJNT_BALL, path, ": joint '", name,
                         "' of body '", MjBodyName(m, b), "': expected a "
                         "hinge or slide joint on the chain, got a ball joint");
      IDENT_THROW_UNLESS(m.jnt_stiffness[j] == 0.0, path, ": joint '", name,
                         "' stiffness: expected 0 (joint springs are not "
                         "modelled), got ", m.jnt_stiffness[j]);
      Joint joint;
      joint.name = name;
      joint.parent = j == first ? link - 1 : static_cast<int>(d.joints.size()) - 1;
      joint.axis = Vec(m.jnt_axis + 3 * j);
      // MuJoCo turns the joint by qpos - qpos0 from the pose drawn.
      joint.offset = -m.qpos0[m.jnt_qposadr[j]];
      const Eigen::Isometry3d from_frame =
          j == first ? world(frame).inverse() * world(b)
                     : Eigen::Isometry3d::Identity();
      if (m.jnt_type[j] == mjJNT_HINGE) {
        const Eigen::Vector3d anchor = Vec(m.jnt_pos + 3 * j);
        joint.type = JointType::kRevolute;
        joint.placement = from_frame * Eigen::Translation3d(anchor);
        joint.link_offset = Eigen::Translation3d(-anchor);
      } else {
        joint.type = JointType::kPrismatic;
        joint.placement = from_frame;
      }
      if (m.jnt_limited[j]) {
        joint.limits.q_min = m.jnt_range[2 * j];
        joint.limits.q_max = m.jnt_range[2 * j + 1];
        joint.limits.q_given = true;
      } else if (joint.type == JointType::kPrismatic) {
        joint.limits.q_min = -1.0;
        joint.limits.q_max = 1.0;
      }
      joint.limits.tau_max = TorqueLimit(m, j);
      d.joints.push_back(joint);
      chain.joint_ids.push_back(j);
      chain.link_bodies.push_back(j == first + count - 1 ? b : -1);
      const int dof = m.jnt_dofadr[j];
      const bool passive = !(m.opt.disableflags & mjDSBL_PASSIVE);
      const bool friction = !(m.opt.disableflags &
                              (mjDSBL_FRICTIONLOSS | mjDSBL_CONSTRAINT));
      drive.push_back(Eigen::Vector4d(m.dof_armature[dof],
                                      passive ? m.dof_damping[dof] : 0.0,
                                      friction ? m.dof_frictionloss[dof] : 0.0,
                                      0.0));
      links.push_back(Eigen::Matrix<double, 10, 1>::Zero());
      own.push_back(Eigen::Matrix<double, 10, 1>::Zero());
      d.body_links.emplace_back();
    }
    if (count > 0) {
      const int parent_link = link;
      link = static_cast<int>(links.size());
      frame = b;
      last_frame = b;
      own.back() = BodyInertiaIn(m, b, Eigen::Isometry3d::Identity());
      if (count > 1) {
        // The link before this body's joints and the body are neighbours,
        // as in MuJoCo, across the massless frames between its joints.
        d.collision_exclude.emplace_back(d.body_links[parent_link].front(),
                                         MjBodyName(m, b));
      }
    }
    const Eigen::Isometry3d X = world(frame).inverse() * world(b);
    if (link > 0) links[link - 1] += BodyInertiaIn(m, b, X);
    d.body_links[link].push_back(MjBodyName(m, b));
    AddCollisionGeoms(m, b, X, link, &d);
    if (in_branch[b]) {
      for (int j = first; j >= 0 && j < first + m.body_jntnum[b]; ++j) {
        if (m.jnt_type[j] == mjJNT_HINGE || m.jnt_type[j] == mjJNT_SLIDE) {
          d.held_joints.emplace_back(MjJointName(m, j),
                                     data->qpos[m.jnt_qposadr[j]]);
        }
      }
    }
    for (int c : children[b]) self(self, c, link, frame);
  };
  walk(walk, root, 0, root);
  IDENT_THROW_UNLESS(!d.joints.empty(), path,
                     tree ? ": tree below '" : ": chain '", d.root_link,
                     tree ? "" : "' to '" + d.tip_link,
                     "': expected at least one moving joint, got none");
  // A chain's tool is its tip body; a tree's the last joint's body.
  d.tool = tree ? Eigen::Isometry3d::Identity()
                : world(last_frame).inverse() * world(tip);
  // The file's own <contact><exclude>: bodies MuJoCo never lets touch.
  for (int e = 0; e < m.nexclude; ++e) {
    const int signature = m.exclude_signature[e];
    d.collision_exclude.emplace_back(MjBodyName(m, (signature >> 16) - 1),
                                     MjBodyName(m, (signature & 0xFFFF) - 1));
  }
  for (int b = 0; b < m.nbody; ++b) {
    if (!robot[b] && b != 0) d.links_outside.push_back(MjBodyName(m, b));
  }
  std::sort(d.links_outside.begin(), d.links_outside.end());

  const Eigen::Index n = static_cast<Eigen::Index>(links.size());
  DynamicParameters p;
  p.links.resize(10, n);
  p.drive.resize(4, n);
  chain.own.resize(10, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    p.links.col(i) = links[i];
    p.drive.col(i) = drive[i];
    chain.own.col(i) = own[i];
  }
  d.parameters = p;
  d.kept_in_file = p.links - chain.own;
  chain.root_body = root;
  chain.tip_body = tree ? -1 : tip;
  return chain;
}

}  // namespace internal
}  // namespace ident
