#include "ident/model/urdf_reader.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "ident/model/internal/mesh_bounds.h"
#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace {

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
// folder; package://pkg/rest (no ROS to ask) as pkg/rest or rest in the
// URDF's folder or one of its parents. Empty if none exists.
std::string FindMesh(const std::string& name, const std::string& urdf_path) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::absolute(fs::path(urdf_path)).parent_path();
  const std::string file = "file://", package = "package://";
  std::vector<fs::path> candidates;
  if (name.rfind(package, 0) == 0) {
    const std::string rest = name.substr(package.size());
    const std::string pkg = rest.substr(0, rest.find('/'));
    const std::string inside =
        rest.find('/') == std::string::npos ? "" : rest.substr(rest.find('/') + 1);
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

// Bounding capsules of `link`'s collision geometry, placed by X_F_link in
// the frame of `body`; a mesh we cannot read leaves its reason in
// d->collision_error (only a self-collision check needs the geometry).
void AddCollisionCapsules(const urdf::Link& link,
                          const Eigen::Isometry3d& X_F_link,
                          int body,
                          const std::string& path,
                          RobotDescription* d) {
  for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    const Eigen::Isometry3d X = X_F_link * ToIsometry(collision->origin);
    const urdf::Geometry& g = *collision->geometry;
    Capsule c;
    if (g.type == urdf::Geometry::SPHERE) {
      c = SphereCapsule(X, static_cast<const urdf::Sphere&>(g).radius);
    } else if (g.type == urdf::Geometry::BOX) {
      const urdf::Vector3& dim = static_cast<const urdf::Box&>(g).dim;
      c = BoxCapsule(X, Eigen::Vector3d(dim.x, dim.y, dim.z));
    } else if (g.type == urdf::Geometry::CYLINDER) {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(g);
      c = CylinderCapsule(X, cylinder.radius, cylinder.length);
    } else if (g.type == urdf::Geometry::MESH) {
      const auto& mesh = static_cast<const urdf::Mesh&>(g);
      const std::string file = FindMesh(mesh.filename, path);
      if (file.empty()) {
        if (d->collision_error.empty()) {
          d->collision_error = internal::StrCat(
              path, ": link '", link.name, "' collision mesh '", mesh.filename,
              "': expected a file beside the URDF or in a parent folder, "
              "found none");
        }
        continue;
      }
      Eigen::AlignedBox3d box;
      try {
        box = MeshBounds(file);
      } catch (const InputError& e) {
        if (d->collision_error.empty()) {
          d->collision_error = internal::StrCat(
              path, ": link '", link.name, "' collision mesh: ", e.what());
        }
        continue;
      }
      const Eigen::Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      Eigen::Isometry3d X_box = X;
      X_box.translation() = X * box.center().cwiseProduct(scale);
      c = BoxCapsule(X_box, box.sizes().cwiseProduct(scale));
    } else {
      continue;
    }
    c.body = body;
    d->collision.push_back(c);
  }
}

// Adds the inertia of `link` and of everything hanging from it through fixed
// joints (except `skip`, the next link of the chain) to `acc` (none for the
// base), and their collision geometry to body `body` of *d.
void MergeFixedSubtree(const urdf::Link& link,
                       const Eigen::Isometry3d& X_F_link,
                       const std::string& skip,
                       const std::string& path,
                       Eigen::Matrix<double, 10, 1>* acc,
                       int body,
                       RobotDescription* d) {
  if (acc != nullptr) *acc += InertialInFrame(link, X_F_link, path);
  AddCollisionCapsules(link, X_F_link, body, path, d);
  // Fixed side branches (sensors, flanges) move with this link; moving
  // side branches are outside the chain and ignored.
  for (const auto& child_link : link.child_links) {
    const auto& j = child_link->parent_joint;
    if (j->type != urdf::Joint::FIXED || child_link->name == skip) continue;
    MergeFixedSubtree(
        *child_link,
        X_F_link * ToIsometry(j->parent_to_joint_origin_transform),
        "",
        path,
        acc,
        body,
        d);
  }
}

// urdfdom reports what it cannot parse through console_bridge, on stderr and
// over several lines; this keeps the first error for our one-line message.
class FirstErrorRecorder : public console_bridge::OutputHandler {
 public:
  FirstErrorRecorder() { console_bridge::useOutputHandler(this); }
  ~FirstErrorRecorder() override {
    console_bridge::restorePreviousOutputHandler();
  }
  void log(const std::string& text,
           console_bridge::LogLevel level,
           const char*,
           int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) {
      first = text;
      // One line: urdfdom's texts may hold newlines and padding.
      std::replace(first.begin(), first.end(), '\n', ' ');
      first.erase(0, first.find_first_not_of(' '));
      first.erase(first.find_last_not_of(' ') + 1);
    }
  }
  std::string first;
};

// The numbers of one attribute ("1 0 0" or "0.5"), each checked finite
// and, for masses, inertias and limits, in range: urdfdom turns "1e999"
// or "nan" into 0 without a word.
void CheckNumbers(const std::string& path,
                  const TiXmlElement& element,
                  const char* attribute,
                  const std::string& where,
                  bool non_negative) {
  const char* text = element.Attribute(attribute);
  if (text == nullptr) return;
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double value = std::strtod(word.c_str(), &end);
    const bool number = end != word.c_str() && *end == '\0';
    const bool finite = number && std::isfinite(value);
    IDENT_THROW_UNLESS(finite && (!non_negative || value >= 0),
                       path,
                       ":",
                       element.Row(),
                       ": ",
                       where,
                       " ",
                       attribute,
                       finite ? ": expected a number >= 0, got "
                              : ": expected a finite number, got '",
                       word,
                       finite ? "" : "'");
  }
}

// What urdfdom does not check (or hangs on): every number finite and in
// range, each link with at most one parent joint, and no joint closing a
// cycle, so that the chain walks end.
void CheckUrdfDocument(const std::string& path, const std::string& text) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  const TiXmlElement* robot = doc.RootElement();
  if (doc.Error() || robot == nullptr) return;  // urdfdom names the error
  std::map<std::string, std::string> parent_of, joint_of;  // child link ->
  for (const TiXmlElement* link = robot->FirstChildElement("link");
       link != nullptr;
       link = link->NextSiblingElement("link")) {
    const std::string where =
        std::string("link '") + (link->Attribute("name") ? link->Attribute("name") : "") + "'";
    for (const TiXmlElement* inertial = link->FirstChildElement("inertial");
         inertial != nullptr;
         inertial = inertial->NextSiblingElement("inertial")) {
      if (const TiXmlElement* o = inertial->FirstChildElement("origin")) {
        CheckNumbers(path, *o, "xyz", where + " inertial origin", false);
        CheckNumbers(path, *o, "rpy", where + " inertial origin", false);
      }
      if (const TiXmlElement* m = inertial->FirstChildElement("mass")) {
        CheckNumbers(path, *m, "value", where + " mass", true);
      }
      if (const TiXmlElement* i = inertial->FirstChildElement("inertia")) {
        for (const char* a : {"ixx", "iyy", "izz"}) {
          CheckNumbers(path, *i, a, where + " inertia", true);
        }
        for (const char* a : {"ixy", "ixz", "iyz"}) {
          CheckNumbers(path, *i, a, where + " inertia", false);
        }
      }
    }
  }
  for (const TiXmlElement* joint = robot->FirstChildElement("joint");
       joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const std::string name = joint->Attribute("name") ? joint->Attribute("name") : "";
    const std::string where = "joint '" + name + "'";
    if (const TiXmlElement* o = joint->FirstChildElement("origin")) {
      CheckNumbers(path, *o, "xyz", where + " origin", false);
      CheckNumbers(path, *o, "rpy", where + " origin", false);
    }
    if (const TiXmlElement* a = joint->FirstChildElement("axis")) {
      CheckNumbers(path, *a, "xyz", where + " axis", false);
    }
    if (const TiXmlElement* l = joint->FirstChildElement("limit")) {
      CheckNumbers(path, *l, "lower", where + " limit", false);
      CheckNumbers(path, *l, "upper", where + " limit", false);
      CheckNumbers(path, *l, "effort", where + " limit", true);
      CheckNumbers(path, *l, "velocity", where + " limit", true);
    }
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    if (parent == nullptr || child == nullptr || !parent->Attribute("link") ||
        !child->Attribute("link")) {
      continue;  // urdfdom names what is missing
    }
    const std::string p = parent->Attribute("link"), c = child->Attribute("link");
    IDENT_THROW_UNLESS(p != c,
                       path,
                       ":",
                       joint->Row(),
                       ": ",
                       where,
                       ": expected a child link other than its parent, got '",
                       c,
                       "' for both");
    const auto [at, inserted] = parent_of.emplace(c, p);
    IDENT_THROW_UNLESS(inserted,
                       path,
                       ":",
                       joint->Row(),
                       ": ",
                       where,
                       ": link '",
                       c,
                       "': expected one parent joint, got a second (joint '",
                       joint_of[c],
                       "' before)");
    joint_of[c] = name;
  }
  // Walking up from any link must reach a root within as many steps as
  // there are joints.
  for (const auto& [start, unused] : parent_of) {
    std::string link = start;
    for (size_t steps = 0; parent_of.count(link); ++steps) {
      IDENT_THROW_UNLESS(steps <= parent_of.size(),
                         path,
                         ": joint '",
                         joint_of[start],
                         "': expected a tree of links, got a cycle through "
                         "link '",
                         start,
                         "'");
      link = parent_of.at(link);
    }
  }
}

// Parses a URDF file; one line naming the file on failure.
urdf::ModelInterfaceSharedPtr ParseUrdfFile(const std::string& path) {
  const std::string text = ReadSmallFile(path);
  CheckUrdfDocument(path, text);
  urdf::ModelInterfaceSharedPtr urdf;
  std::string problem;
  {
    FirstErrorRecorder errors;
    urdf = urdf::parseURDF(text);
    problem = errors.first;
  }
  IDENT_THROW_UNLESS(urdf != nullptr,
                     path,
                     ": expected a valid URDF document, got one urdfdom "
                     "cannot parse (",
                     problem.empty() ? "no reason given" : problem,
                     ")");
  return urdf;
}

// The joints from `root_link` (empty: the URDF's root) to `tip_link` (empty:
// the single leaf), in order.
std::vector<urdf::JointConstSharedPtr> ChainJoints(
    const urdf::ModelInterface& urdf_model,
    const std::string& root_link,
    const std::string& tip_link,
    const std::string& path) {
  const urdf::ModelInterface* urdf = &urdf_model;
  const std::string root =
      root_link.empty() ? urdf->getRoot()->name : root_link;
  IDENT_THROW_UNLESS(urdf->getLink(root) != nullptr,
                     path,
                     ": root link '",
                     root,
                     "': expected a link of the URDF, got none by that "
                     "name");
  std::string tip = tip_link;
  if (tip.empty()) {
    auto link = urdf->getLink(root);
    while (!link->child_links.empty()) {
      IDENT_THROW_UNLESS(link->child_links.size() == 1,
                         path,
                         ": link '",
                         link->name,
                         "' branches: expected a tip link to be named "
                         "(option --tip or 'tip:' in the model YAML)");
      link = link->child_links.front();
    }
    tip = link->name;
  }
  IDENT_THROW_UNLESS(urdf->getLink(tip) != nullptr,
                     path,
                     ": tip link '",
                     tip,
                     "': expected a link of the URDF, got none by that name");

  // Walk up from the tip to the root.
  std::vector<urdf::JointConstSharedPtr> chain;
  for (auto link = urdf->getLink(tip); link->name != root;) {
    IDENT_THROW_UNLESS(link->parent_joint != nullptr,
                       path,
                       ": tip link '",
                       tip,
                       "': expected a descendant of root link '",
                       root,
                       "', got a link outside its subtree");
    chain.push_back(link->parent_joint);
    link = urdf->getLink(link->parent_joint->parent_link_name);
  }
  std::reverse(chain.begin(), chain.end());

  return chain;
}

}  // namespace

RobotDescription ReadUrdf(const std::string& path,
                          const std::string& root_link,
                          const std::string& tip_link) {
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfFile(path);
  const std::vector<urdf::JointConstSharedPtr> chain =
      ChainJoints(*urdf, root_link, tip_link, path);
  const std::string root =
      root_link.empty() ? urdf->getRoot()->name : root_link;
  const std::string tip = chain.empty() ? root : chain.back()->child_link_name;
  RobotDescription d;
  d.name = urdf->getName();
  std::vector<Eigen::Matrix<double, 10, 1>> links;
  // Placement accumulated since the last moving link (or the base).
  Eigen::Isometry3d X_acc = Eigen::Isometry3d::Identity();
  // The base (body 0) is the root and what is fixed to it: its inertia
  // does not matter, its collision geometry does.
  MergeFixedSubtree(*urdf->getLink(root), X_acc,
                    chain.empty() ? "" : chain.front()->child_link_name, path,
                    nullptr, 0, &d);
  for (size_t c = 0; c < chain.size(); ++c) {
    const urdf::Joint& uj = *chain[c];
    const auto child = urdf->getLink(uj.child_link_name);
    const std::string next =
        c + 1 < chain.size() ? chain[c + 1]->child_link_name : "";
    const Eigen::Isometry3d origin =
        ToIsometry(uj.parent_to_joint_origin_transform);
    if (uj.type == urdf::Joint::FIXED) {
      X_acc = X_acc * origin;
      MergeFixedSubtree(*child, X_acc, next, path,
                        links.empty() ? nullptr : &links.back(),
                        static_cast<int>(links.size()), &d);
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
    }
    if (uj.limits) {
      if (uj.limits->velocity > 0) j.limits.qd_max = uj.limits->velocity;
      if (uj.limits->effort > 0) j.limits.tau_max = uj.limits->effort;
    }
    d.joints.push_back(j);
    X_acc = Eigen::Isometry3d::Identity();
    links.push_back(Eigen::Matrix<double, 10, 1>::Zero());
    MergeFixedSubtree(*child, X_acc, next, path, &links.back(),
                      static_cast<int>(links.size()), &d);
  }
  IDENT_THROW_UNLESS(!d.joints.empty(),
                     path,
                     ": chain '",
                     root,
                     "' to '",
                     tip,
                     "': expected at least one moving joint, got none");
  d.tool = X_acc;

  DynamicParameters p;
  p.links.resize(10, static_cast<Eigen::Index>(links.size()));
  for (size_t i = 0; i < links.size(); ++i) p.links.col(i) = links[i];
  p.drive.setZero(4, p.links.cols());
  d.parameters = p;
  return d;
}

namespace {

// The links whose inertial changes: a new one (mass, centre of mass and
// inertia about it, in the link frame) or none.
struct NewInertial {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};
using InertialEdits = std::map<std::string, std::optional<NewInertial>>;

// Marks the inertials of `link`'s fixed descendants, except along `skip`,
// for removal.
void ClearFixedSubtree(const urdf::Link& link,
                       const std::string& skip,
                       InertialEdits* edits) {
  for (const auto& child : link.child_links) {
    if (child->parent_joint->type != urdf::Joint::FIXED ||
        child->name == skip) {
      continue;
    }
    (*edits)[child->name] = std::nullopt;
    ClearFixedSubtree(*child, "", edits);
  }
}

std::string Digits17(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

}  // namespace

std::string UrdfWithInertials(
    const std::string& path,
    const std::string& root_link,
    const std::string& tip_link,
    const Eigen::Matrix<double, 10, Eigen::Dynamic>& links) {
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfFile(path);
  const std::vector<urdf::JointConstSharedPtr> chain =
      ChainJoints(*urdf, root_link, tip_link, path);
  InertialEdits edits;
  int moving = 0;
  for (size_t c = 0; c < chain.size(); ++c) {
    const urdf::Joint& joint = *chain[c];
    const std::string next =
        c + 1 < chain.size() ? chain[c + 1]->child_link_name : "";
    const auto child = urdf->getLink(joint.child_link_name);
    if (joint.type == urdf::Joint::FIXED) {
      // Merged into the moving link before it (or part of the base).
      if (moving > 0) {
        edits[child->name] = std::nullopt;
        ClearFixedSubtree(*child, next, &edits);
      }
      continue;
    }
    IDENT_THROW_UNLESS(moving < links.cols(),
                       path,
                       ": expected inertials for every moving joint, got ",
                       links.cols());
    const Eigen::Matrix<double, 10, 1> p = links.col(moving++);
    IDENT_THROW_UNLESS(IsPhysicallyValid(p, 1e-9) && p(0) > 0,
                       path,
                       ": link '",
                       child->name,
                       "': expected a physically valid link with a positive "
                       "mass to export");
    NewInertial in;
    in.mass = p(0);
    in.com = p.segment<3>(1) / p(0);
    Eigen::Matrix3d I_o;
    I_o << p(4), p(5), p(7), p(5), p(6), p(8), p(7), p(8), p(9);
    // Back to the centre of mass (parallel axis theorem).
    in.inertia =
        I_o - in.mass * (in.com.squaredNorm() * Eigen::Matrix3d::Identity() -
                         in.com * in.com.transpose());
    edits[child->name] = in;
    ClearFixedSubtree(*child, next, &edits);
  }
  IDENT_THROW_UNLESS(moving == links.cols(),
                     path,
                     ": expected inertials for ",
                     moving,
                     " moving joints, got ",
                     links.cols());
  // Edit the original document, so that everything else stays as written.
  TiXmlDocument doc(path);
  IDENT_THROW_UNLESS(doc.LoadFile(), path, ": cannot read it as XML");
  TiXmlElement* robot = doc.RootElement();
  for (TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const char* name = link->Attribute("name");
    if (name == nullptr) continue;
    const auto edit = edits.find(name);
    if (edit == edits.end()) continue;
    while (TiXmlElement* old = link->FirstChildElement("inertial")) {
      link->RemoveChild(old);
    }
    if (!edit->second) continue;
    const NewInertial& in = *edit->second;
    TiXmlElement inertial("inertial");
    TiXmlElement origin("origin");
    origin.SetAttribute("xyz",
                        Digits17(in.com.x()) + " " + Digits17(in.com.y()) +
                            " " + Digits17(in.com.z()));
    origin.SetAttribute("rpy", "0 0 0");
    TiXmlElement mass("mass");
    mass.SetAttribute("value", Digits17(in.mass));
    TiXmlElement inertia("inertia");
    const Eigen::Matrix3d& I = in.inertia;
    inertia.SetAttribute("ixx", Digits17(I(0, 0)));
    inertia.SetAttribute("ixy", Digits17(I(0, 1)));
    inertia.SetAttribute("ixz", Digits17(I(0, 2)));
    inertia.SetAttribute("iyy", Digits17(I(1, 1)));
    inertia.SetAttribute("iyz", Digits17(I(1, 2)));
    inertia.SetAttribute("izz", Digits17(I(2, 2)));
    inertial.InsertEndChild(origin);
    inertial.InsertEndChild(mass);
    inertial.InsertEndChild(inertia);
    link->InsertEndChild(inertial);
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

}  // namespace ident
