#include "ident/model/model_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>

#include "ident/model/dh.h"
#include "ident/model/internal/yaml_field_reader.h"
#include "ident/model/mjcf_reader.h"
#include "ident/model/rotations.h"
#include "ident/model/urdf_reader.h"
#include "ident/support/error.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace {

// What the URDF reader is asked for, with the chain's ends as chosen.
UrdfReadOptions UrdfOptions(const ModelLoadOptions& options,
                            const std::string& root_link,
                            const std::string& tip_link,
                            const std::string& joints) {
  UrdfReadOptions read;
  read.root_link = root_link;
  read.tip_link = tip_link;
  read.joints = joints;
  read.hold = options.hold;
  read.collision_meshes = options.collision_meshes;
  read.package_paths = options.package_paths;
  return read;
}

MjcfReadOptions MjcfOptions(const ModelLoadOptions& options,
                            const std::string& root_body,
                            const std::string& tip_body,
                            const std::string& joints) {
  MjcfReadOptions read;
  read.root_body = root_body;
  read.tip_body = tip_body;
  read.joints = joints;
  read.hold = options.hold;
  return read;
}

// The drive terms of a model read from a URDF or an MJCF: those the YAML's
// `drive:` names (`asked`), the others' nominal values dropped, so that the
// model simulates what its regressor can fit; without `drive:`, every term
// the file gives a non-zero value (damping, friction, armature).
void ChooseDrive(const DriveModel* asked, RobotDescription* d) {
  if (!d->parameters) return;
  Eigen::Matrix<double, 4, Eigen::Dynamic>& drive = d->parameters->drive;
  if (asked == nullptr) {
    d->drive.rotor_inertia = (drive.row(0).array() != 0).any();
    d->drive.viscous = (drive.row(1).array() != 0).any();
    d->drive.coulomb = (drive.row(2).array() != 0).any();
    d->drive.offset = (drive.row(3).array() != 0).any();
    return;
  }
  d->drive = *asked;
  if (!asked->rotor_inertia) drive.row(0).setZero();
  if (!asked->viscous) drive.row(1).setZero();
  if (!asked->coulomb) drive.row(2).setZero();
  if (!asked->offset) drive.row(3).setZero();
}

// `node`'s limits over `limits`: the fields it gives replace theirs.
JointLimits OverrideLimits(const YamlFieldReader& r,
                           const YAML::Node& node,
                           const std::string& field,
                           JointLimits limits) {
  if (!node.IsDefined()) return limits;
  if (!node.IsMap()) r.Fail(node, field, "expected a map of limits");
  r.OnlyKnownKeys(node, field, {"q", "qd", "qdd", "tau"});
  if (node["q"]) {
    const std::vector<double> q = r.Numbers(node["q"], field + ".q", 2);
    if (q[0] > q[1]) {
      r.Fail(node["q"],
             field + ".q",
             internal::StrCat("expected [min, max] with min <= max, got [",
                              q[0],
                              ", ",
                              q[1],
                              "]"));
    }
    limits.q_min = q[0];
    limits.q_max = q[1];
    limits.q_given = true;
  }
  auto positive = [&](const char* key, double* out) {
    if (!node[key]) return;
    const double value = r.Number(node[key], field + "." + key);
    if (value <= 0.0) {
      r.Fail(node[key],
             field + "." + key,
             "expected a positive number, got " + node[key].Scalar());
    }
    *out = value;
  };
  positive("qd", &limits.qd_max);
  positive("qdd", &limits.qdd_max);
  positive("tau", &limits.tau_max);
  return limits;
}

JointLimits ReadLimits(const YamlFieldReader& r,
                       const YAML::Node& node,
                       const std::string& field,
                       JointType type) {
  JointLimits limits;
  if (type == JointType::kPrismatic) {
    limits.q_min = -1.0;
    limits.q_max = 1.0;
  }
  return OverrideLimits(r, node, field, limits);
}

// `limits: {joint name: {q, qd, qdd, tau}}`: per joint, by name, over what
// the URDF or the DH table gave (a URDF has no acceleration limits, and
// its velocity limits may be a placeholder).
void ApplyLimitOverrides(const YamlFieldReader& r,
                         const YAML::Node& node,
                         std::vector<Joint>* joints) {
  if (!node.IsMap()) {
    r.Fail(node, "limits",
           "expected a map from joint names to limits {q, qd, qdd, tau}");
  }
  std::vector<std::string> names;
  for (const Joint& j : *joints) names.push_back(j.name);
  for (const auto& entry : node) {
    const std::string name = r.String(entry.first, "limits");
    const std::string field = "limits." + name;
    const auto joint = std::find_if(
        joints->begin(), joints->end(),
        [&](const Joint& j) { return j.name == name; });
    if (joint == joints->end()) {
      r.Fail(entry.first, field,
             "expected a joint of the model, got none by that name" +
                 internal::NearestNames(name, names));
    }
    joint->limits = OverrideLimits(r, entry.second, field, joint->limits);
  }
}

DriveModel ReadDrive(const YamlFieldReader& r, const YAML::Node& node) {
  DriveModel drive;
  if (!node.IsDefined() || node.IsNull()) return drive;
  if (!node.IsSequence()) {
    r.Fail(node, "drive", "expected a list such as [rotor_inertia, viscous]");
  }
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string field = "drive[" + std::to_string(i) + "]";
    const std::string kind = r.String(node[i], field);
    if (kind == "rotor_inertia") {
      drive.rotor_inertia = true;
    } else if (kind == "viscous") {
      drive.viscous = true;
    } else if (kind == "coulomb") {
      drive.coulomb = true;
    } else if (kind == "offset") {
      drive.offset = true;
    } else {
      r.Fail(node[i],
             field,
             "expected rotor_inertia, viscous, coulomb or offset, got '" +
                 kind + "'");
    }
  }
  return drive;
}

// `{xyz: [x, y, z], rpy: [roll, pitch, yaw]}` (both optional, URDF's
// convention: R = Rz(yaw) Ry(pitch) Rx(roll)) as a placement.
// `collision`: one capsule {a: [x, y, z], b: [x, y, z], radius: r} or a
// list of them, in the frame of `body`.
void ReadCapsules(const YamlFieldReader& r,
                  const YAML::Node& node,
                  const std::string& field,
                  int body,
                  std::vector<Capsule>* out) {
  if (!node.IsDefined()) return;
  auto read_one = [&](const YAML::Node& c, const std::string& f) {
    if (!c.IsMap()) {
      r.Fail(c, f, "expected a capsule {a: [x, y, z], b: [x, y, z], radius: r}, got " +
                       YamlFieldReader::Kind(c));
    }
    r.OnlyKnownKeys(c, f, {"a", "b", "radius"});
    Capsule capsule;
    capsule.body = body;
    const std::vector<double> a = r.Numbers(r.Required(c, "a", f + ".a"), f + ".a", 3);
    const std::vector<double> b = r.Numbers(r.Required(c, "b", f + ".b"), f + ".b", 3);
    capsule.a << a[0], a[1], a[2];
    capsule.b << b[0], b[1], b[2];
    capsule.radius = r.Number(r.Required(c, "radius", f + ".radius"), f + ".radius");
    if (!(capsule.radius > 0)) {
      r.Fail(c["radius"], f + ".radius",
             "expected a positive radius [m], got " + c["radius"].Scalar());
    }
    out->push_back(capsule);
  };
  if (node.IsSequence()) {
    for (size_t k = 0; k < node.size(); ++k) {
      read_one(node[k], field + "[" + std::to_string(k) + "]");
    }
  } else {
    read_one(node, field);
  }
}

Eigen::Isometry3d ReadPlacement(const YamlFieldReader& r,
                                const YAML::Node& node,
                                const std::string& field) {
  if (!node.IsMap()) {
    r.Fail(node, field, "expected {xyz: [x, y, z], rpy: [r, p, y]}, got " +
                            YamlFieldReader::Kind(node));
  }
  r.OnlyKnownKeys(node, field, {"xyz", "rpy", "collision"});
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (node["xyz"]) {
    const std::vector<double> xyz = r.Numbers(node["xyz"], field + ".xyz", 3);
    X.translation() << xyz[0], xyz[1], xyz[2];
  }
  if (node["rpy"]) {
    const std::vector<double> rpy = r.Numbers(node["rpy"], field + ".rpy", 3);
    X.linear() = RotationFromRpy(Eigen::Vector3d(rpy[0], rpy[1], rpy[2]));
  }
  return X;
}

Eigen::MatrixXd ReadTransmission(const YamlFieldReader& r,
                                 const YAML::Node& node,
                                 int n) {
  if (!node.IsDefined() || node.IsNull()) return {};
  if (!node.IsMap()) r.Fail(node, "transmission", "expected a map");
  r.OnlyKnownKeys(node, "transmission", {"gear_ratios", "couplings"});
  Eigen::MatrixXd Nq = Eigen::MatrixXd::Identity(n, n);
  if (node["gear_ratios"]) {
    const std::vector<double> N =
        r.Numbers(node["gear_ratios"], "transmission.gear_ratios", n);
    for (int k = 0; k < n; ++k) {
      if (N[k] == 0.0) {
        r.Fail(node["gear_ratios"][k],
               "transmission.gear_ratios[" + std::to_string(k) + "]",
               "expected a non-zero gear ratio, got 0");
      }
      Nq(k, k) = N[k];
    }
  }
  const YAML::Node couplings = node["couplings"];
  if (couplings) {
    if (!couplings.IsSequence()) {
      r.Fail(couplings,
             "transmission.couplings",
             "expected a list of {motor, joint, ratio}");
    }
    for (size_t c = 0; c < couplings.size(); ++c) {
      const std::string field =
          "transmission.couplings[" + std::to_string(c) + "]";
      const YAML::Node e = couplings[c];
      if (!e.IsMap()) r.Fail(e, field, "expected {motor, joint, ratio}");
      r.OnlyKnownKeys(e, field, {"motor", "joint", "ratio"});
      const double motor =
          r.Number(r.Required(e, "motor", field + ".motor"), field + ".motor");
      const double joint =
          r.Number(r.Required(e, "joint", field + ".joint"), field + ".joint");
      auto check_index = [&](double value, const char* key) {
        if (value != std::floor(value) || value < 1 || value > n) {
          r.Fail(e[key],
                 field + "." + key,
                 "expected a joint number from 1 to " + std::to_string(n) +
                     ", got " + e[key].Scalar());
        }
      };
      check_index(motor, "motor");
      check_index(joint, "joint");
      if (motor == joint) {
        r.Fail(e, field, "expected different motor and joint numbers");
      }
      Nq(int(motor) - 1, int(joint) - 1) =
          r.Number(r.Required(e, "ratio", field + ".ratio"), field + ".ratio");
    }
  }
  return Nq;
}

Eigen::Matrix<double, 10, 1> ReadLink(const YamlFieldReader& r,
                                      const YAML::Node& node,
                                      const std::string& field) {
  Eigen::Matrix<double, 10, 1> p;
  if (node.IsSequence()) {
    const std::vector<double> v = r.Numbers(node, field, 10);
    for (int k = 0; k < 10; ++k) p(k) = v[k];
  } else if (node.IsMap()) {
    // Mass, centre of mass and inertia about the centre of mass.
    r.OnlyKnownKeys(node, field, {"mass", "com", "inertia"});
    const double m =
        r.Number(r.Required(node, "mass", field + ".mass"), field + ".mass");
    const std::vector<double> c =
        r.Numbers(r.Required(node, "com", field + ".com"), field + ".com", 3);
    const std::vector<double> I = r.Numbers(
        r.Required(node, "inertia", field + ".inertia"), field + ".inertia", 6);
    Eigen::Matrix3d I_c;
    // clang-format off
    I_c << I[0], I[1], I[3],
           I[1], I[2], I[4],
           I[3], I[4], I[5];
    // clang-format on
    p = LinkParametersFromCom(m, Eigen::Vector3d(c[0], c[1], c[2]), I_c);
  } else {
    r.Fail(node,
           field,
           "expected [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] or "
           "{mass, com, inertia}");
  }
  if (p(0) < 0.0) {
    r.Fail(node,
           field,
           internal::StrCat("expected a non-negative mass, got ", p(0)));
  }
  if (!IsPhysicallyValid(p, 1e-9)) {
    r.Fail(node,
           field,
           "expected a physically valid body (inertia positive semidefinite, "
           "triangle inequalities), got one that is not");
  }
  return p;
}

std::optional<DynamicParameters> ReadParameters(const YamlFieldReader& r,
                                                const YAML::Node& node,
                                                int n) {
  if (!node.IsDefined() || node.IsNull()) return std::nullopt;
  if (!node.IsMap()) r.Fail(node, "parameters", "expected a map");
  r.OnlyKnownKeys(node, "parameters", {"links", "drive"});
  DynamicParameters p;
  p.links.setZero(10, n);
  p.drive.setZero(4, n);
  const YAML::Node links = r.Required(node, "links", "parameters.links");
  if (!links.IsSequence() || static_cast<int>(links.size()) != n) {
    r.Fail(links,
           "parameters.links",
           "expected a list of " + std::to_string(n) + " links, got " +
               (links.IsSequence() ? std::to_string(links.size()) : "no list"));
  }
  for (int i = 0; i < n; ++i) {
    p.links.col(i) =
        ReadLink(r, links[i], "parameters.links[" + std::to_string(i) + "]");
  }
  const YAML::Node drive = node["drive"];
  if (drive) {
    if (!drive.IsSequence() || static_cast<int>(drive.size()) != n) {
      r.Fail(
          drive,
          "parameters.drive",
          "expected a list of " + std::to_string(n) +
              " rows [Ia, fv, fc, fo], got " +
              (drive.IsSequence() ? std::to_string(drive.size()) : "no list"));
    }
    for (int i = 0; i < n; ++i) {
      const std::string field = "parameters.drive[" + std::to_string(i) + "]";
      const std::vector<double> v = r.Numbers(drive[i], field, 4);
      for (int k = 0; k < 3; ++k) {
        if (v[k] < 0.0) {
          r.Fail(drive[i][k],
                 field + "[" + std::to_string(k) + "]",
                 "expected a non-negative Ia, fv or fc, got " +
                     drive[i][k].Scalar());
        }
      }
      for (int k = 0; k < 4; ++k) p.drive(k, i) = v[k];
    }
  }
  return p;
}

std::vector<Joint> ReadDhJoints(const YamlFieldReader& r,
                                const YAML::Node& root,
                                DhConvention convention,
                                std::vector<Capsule>* collision) {
  const YAML::Node joints = r.Required(root, "joints", "joints");
  if (!joints.IsSequence() || joints.size() == 0) {
    r.Fail(joints,
           "joints",
           joints.IsSequence()
               ? "expected a non-empty list of joints, got an empty list"
               : "expected a non-empty list of joints, got something else");
  }
  std::vector<Joint> out;
  for (size_t i = 0; i < joints.size(); ++i) {
    const std::string field = "joints[" + std::to_string(i) + "]";
    const YAML::Node j = joints[i];
    if (!j.IsMap()) r.Fail(j, field, "expected a map with type and DH row");
    r.OnlyKnownKeys(
        j, field,
        {"name", "type", "a", "alpha", "d", "theta", "limits", "collision"});
    const std::string type_name =
        r.String(r.Required(j, "type", field + ".type"), field + ".type");
    JointType type;
    if (type_name == "revolute") {
      type = JointType::kRevolute;
    } else if (type_name == "prismatic") {
      type = JointType::kPrismatic;
    } else {
      r.Fail(j["type"],
             field + ".type",
             "expected revolute or prismatic, got '" + type_name + "'");
    }
    DhRow row;
    row.a = r.Number(r.Required(j, "a", field + ".a"), field + ".a");
    row.alpha =
        r.Number(r.Required(j, "alpha", field + ".alpha"), field + ".alpha");
    row.d = r.Number(r.Required(j, "d", field + ".d"), field + ".d");
    row.theta =
        r.Number(r.Required(j, "theta", field + ".theta"), field + ".theta");
    const std::string name = j["name"] ? r.String(j["name"], field + ".name")
                                       : "j" + std::to_string(i + 1);
    Joint joint = JointFromDh(convention, type, row, name);
    joint.limits = ReadLimits(r, j["limits"], field + ".limits", type);
    ReadCapsules(r, j["collision"], field + ".collision",
                 static_cast<int>(i) + 1, collision);
    out.push_back(joint);
  }
  return out;
}

RobotModel LoadYamlModel(const std::string& path,
                         const ModelLoadOptions& options) {
  const YAML::Node root = LoadYamlFile(path);
  const YamlFieldReader r(path);
  if (!root.IsMap()) {
    r.Fail(root,
           "model",
           root.IsNull()
               ? "expected a map of model fields, got an empty file"
               : "expected a map of model fields, got something else");
  }
  r.OnlyKnownKeys(root,
                  "",
                  {"name",
                   "dh",
                   "urdf",
                   "mjcf",
                   "root",
                   "tip",
                   "gravity",
                   "base",
                   "tool",
                   "joints",
                   "drive",
                   "transmission",
                   "torque_constants",
                   "limits",
                   "collision_exclude",
                   "parameters"});

  RobotDescription d;
  const bool from_file = root["urdf"] || root["mjcf"];
  if (from_file) {
    const char* key = root["urdf"] ? "urdf" : "mjcf";
    if (root["urdf"] && root["mjcf"]) {
      r.Fail(root["mjcf"], "mjcf", "expected either urdf or mjcf, got both");
    }
    const std::filesystem::path file =
        std::filesystem::path(path).parent_path() / r.String(root[key], key);
    const std::string root_link =
        !options.root_link.empty()
            ? options.root_link
            : (root["root"] ? r.String(root["root"], "root") : "");
    const std::string tip_link =
        !options.tip_link.empty()
            ? options.tip_link
            : (root["tip"] ? r.String(root["tip"], "tip") : "");
    // Beside a URDF or an MJCF, `joints:` picks the tree's joints: a name
    // or pattern, or a list of them.
    std::string joints = options.joints;
    if (root["joints"] && joints.empty()) {
      const YAML::Node j = root["joints"];
      const bool names =
          (j.IsScalar() ||
           (j.IsSequence() && std::all_of(j.begin(), j.end(), [](const YAML::Node& e) {
              return e.IsScalar();
            })));
      if (!names) {
        r.Fail(j, "joints",
               std::string("expected joint names or patterns beside ") + key +
                   " (a DH joint list is for DH models), got a list of maps");
      }
      if (j.IsScalar()) {
        joints = r.String(j, "joints");
      } else {
        for (size_t k = 0; k < j.size(); ++k) {
          joints += (k ? "," : "") +
                    r.String(j[k], "joints[" + std::to_string(k) + "]");
        }
      }
    }
    d = root["urdf"] ? ReadUrdf(file.string(),
                                UrdfOptions(options, root_link, tip_link, joints))
                     : ReadMjcf(file.string(),
                                MjcfOptions(options, root_link, tip_link, joints));
  } else {
    const std::string dh = r.String(r.Required(root, "dh", "dh"), "dh");
    DhConvention convention;
    if (dh == "standard") {
      convention = DhConvention::kStandard;
    } else if (dh == "modified") {
      convention = DhConvention::kModified;
    } else {
      r.Fail(
          root["dh"], "dh", "expected standard or modified, got '" + dh + "'");
    }
    d.dh = convention;
    d.joints = ReadDhJoints(r, root, convention, &d.collision);
  }
  if (root["limits"]) ApplyLimitOverrides(r, root["limits"], &d.joints);
  if (root["collision_exclude"]) {
    const YAML::Node pairs = root["collision_exclude"];
    if (!pairs.IsSequence()) {
      r.Fail(pairs, "collision_exclude",
             "expected a list of link pairs such as [[link1, link2]]");
    }
    for (size_t k = 0; k < pairs.size(); ++k) {
      const std::string field = "collision_exclude[" + std::to_string(k) + "]";
      if (!pairs[k].IsSequence() || pairs[k].size() != 2) {
        r.Fail(pairs[k], field, "expected a pair [link1, link2]");
      }
      d.collision_exclude.emplace_back(r.String(pairs[k][0], field),
                                       r.String(pairs[k][1], field));
    }
  }
  d.name = r.String(r.Required(root, "name", "name"), "name");
  // An MJCF says its gravity (the YAML may override it); a URDF does not.
  if (!root["mjcf"] || root["gravity"]) {
    const std::vector<double> g =
        r.Numbers(r.Required(root, "gravity", "gravity"), "gravity", 3);
    d.gravity << g[0], g[1], g[2];
  }
  if (root["base"]) {
    d.base = ReadPlacement(r, root["base"], "base");
    ReadCapsules(r, root["base"]["collision"], "base.collision", 0,
                 &d.collision);
  }
  // After the URDF's own tip frame, when the model is a URDF.
  if (root["tool"]) d.tool = d.tool * ReadPlacement(r, root["tool"], "tool");
  const int n = static_cast<int>(d.joints.size());
  d.drive = ReadDrive(r, root["drive"]);
  if (from_file) {
    ChooseDrive(root["drive"] ? &d.drive : nullptr, &d);
  }
  d.motor_from_joint = ReadTransmission(r, root["transmission"], n);
  if (root["torque_constants"]) {
    d.torque_constants =
        r.Numbers(root["torque_constants"], "torque_constants", n);
    for (int i = 0; i < n; ++i) {
      if (!(d.torque_constants[i] > 0)) {
        r.Fail(root["torque_constants"][i],
               "torque_constants[" + std::to_string(i) + "]",
               "expected a positive number [N m/A], got " +
                   root["torque_constants"][i].Scalar());
      }
    }
  }
  if (root["parameters"]) {
    d.parameters = ReadParameters(r, root["parameters"], n);
  }
  try {
    return RobotModel(std::move(d));
  } catch (const InputError& e) {
    internal::ThrowInputError(path + ": " + e.what());
  }
}

}  // namespace

bool ParseModelNumber(const std::string& text, double* value) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double number = std::strtod(begin, &end);
  // A number below a double's range (1e-400) is its nearest double, 0 or
  // subnormal; one above it (1e400) is refused.
  const bool underflow = errno == ERANGE && std::abs(number) < 1.0;
  if (end != begin && *end == '\0' && (errno == 0 || underflow)) {
    *value = number;
    return true;
  }
  // [sign][k*]pi[/m]
  static const std::regex kPi(
      R"(^\s*([+-]?)\s*(?:(\d+(?:\.\d*)?)\s*\*\s*)?pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, kPi)) return false;
  double v = M_PI;
  if (m[2].matched) v *= std::stod(m[2].str());
  if (m[3].matched) {
    const double divisor = std::stod(m[3].str());
    if (divisor == 0.0) return false;
    v /= divisor;
  }
  *value = m[1].str() == "-" ? -v : v;
  return true;
}

Eigen::Matrix<double, 10, 1> LoadPayloadFile(const std::string& path,
                                             const std::string& frame_name) {
  const YAML::Node root = LoadYamlFile(path);
  const YamlFieldReader r(path);
  if (!root.IsMap()) {
    r.Fail(root, "payload", "expected a map with a payload field");
  }
  r.OnlyKnownKeys(root, "", {"payload"});
  const YAML::Node payload = r.Required(root, "payload", "payload");
  if (!payload.IsMap()) {
    r.Fail(payload, "payload", "expected {mass, com, inertia}");
  }
  // The frame is said for the reader: the one the payload is fixed to.
  YAML::Node body = YAML::Clone(payload);
  if (body["frame"]) {
    const std::string frame = r.String(body["frame"], "payload.frame");
    if (frame != frame_name) {
      r.Fail(body["frame"],
             "payload.frame",
             "expected " + frame_name + ", got '" + frame + "'");
    }
    body.remove("frame");
  }
  return ReadLink(r, body, "payload");
}

RobotModel LoadRobotModel(const std::string& path,
                          const ModelLoadOptions& options) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".urdf" || ext == ".xml") {
    try {
      RobotDescription description =
          ext == ".urdf"
              ? ReadUrdf(path, UrdfOptions(options, options.root_link,
                                           options.tip_link, options.joints))
              : ReadMjcf(path, MjcfOptions(options, options.root_link,
                                           options.tip_link, options.joints));
      ChooseDrive(nullptr, &description);
      description.source = path;
      description.payload_link = options.payload_link;
      return RobotModel(std::move(description));
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.rfind(path, 0) == 0) throw;
      internal::ThrowInputError(path + ": " + what);
    }
  }
  RobotDescription description = LoadYamlModel(path, options).description();
  description.source = path;
  description.payload_link = options.payload_link;
  return RobotModel(std::move(description));
}

}  // namespace ident
