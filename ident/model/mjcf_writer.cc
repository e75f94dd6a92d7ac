#include "ident/model/mjcf_writer.h"

#include <tinyxml.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>

#include "ident/model/internal/mjcf_document.h"
#include "ident/support/error.h"

namespace ident {
namespace {

std::string Num(double x) {
  // Rounding left in rotations (6e-17 for cos(pi/2)) and -0 read as 0.
  if (std::abs(x) < 1e-15) x = 0.0;
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

std::string Vec(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

std::string Quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}

std::string Escaped(const std::string& text) {
  std::string out;
  TiXmlBase::EncodeString(text, &out);
  return out;
}

// A link's inertial: mass, centre of mass, inertia about it.
struct Inertial {
  double mass;
  Eigen::Vector3d com;
  Eigen::Matrix3d I;
};

Inertial InertialOf(const Eigen::Matrix<double, 10, 1>& p,
                    const std::string& what) {
  IDENT_THROW_UNLESS(IsPhysicallyValid(p, 1e-9) && p(0) > 0, what,
                     ": expected a physically valid inertial with a positive "
                     "mass to export, got mass ", p(0));
  Inertial in;
  in.mass = p(0);
  in.com = p.segment<3>(1) / p(0);
  in.I = InertiaAboutOrigin(p) -
         in.mass * (in.com.squaredNorm() * Eigen::Matrix3d::Identity() -
                    in.com * in.com.transpose());
  return in;
}

// Principal axes and moments, so that MuJoCo's compiler keeps them as
// written: from fullinertia it diagonalises by its own iteration, which
// keeps about 8 digits.
void SetInertialAttributes(const Inertial& in, TiXmlElement* e) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(in.I);
  Eigen::Matrix3d axes = eigen.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) *= -1;
  e->SetAttribute("pos", Vec(in.com));
  e->SetAttribute("quat", Quat(axes));
  e->SetAttribute("mass", Num(in.mass));
  e->SetAttribute("diaginertia", Vec(eigen.eigenvalues()));
}

void CheckTransmission(const RobotModel& model) {
  for (int k = 0; k < model.num_joints(); ++k) {
    IDENT_THROW_UNLESS(model.drive_direction_entries(k).size() == 1,
                       model.source().empty() ? "model '" + model.name() + "'"
                                              : model.source(),
                       ": transmission: expected no couplings to export an "
                       "MJCF (armature and damping act on one joint each), "
                       "got joint ", k + 1, " coupled");
  }
}

void CheckDrive(const RobotModel& model, const DynamicParameters& p) {
  CheckTransmission(model);
  for (int k = 0; k < model.num_joints(); ++k) {
    for (int t = 0; t < 3; ++t) {
      static const char* kNames[] = {"armature", "damping", "frictionloss"};
      IDENT_THROW_UNLESS(p.drive(t, k) >= 0.0, "joint '",
                         model.joint(k).name, "' ", kNames[t],
                         ": expected a non-negative value to export, got ",
                         p.drive(t, k));
    }
  }
}

// The offsets fo, which MJCF cannot hold: "" when all are zero.
std::string OffsetsComment(const RobotModel& model,
                           const DynamicParameters& p) {
  std::string list;
  for (int k = 0; k < model.num_joints(); ++k) {
    if (p.drive(3, k) != 0.0) {
      list += " " + model.joint(k).name + " " + Num(p.drive(3, k));
    }
  }
  return list.empty() ? ""
                      : " ident: constant torque offsets fo [N m] that MJCF "
                        "cannot hold (add them to the controls):" +
                            list + " ";
}

// ---- A new file from any model ---------------------------------------

std::string NewMjcf(const RobotModel& model, const DynamicParameters& p) {
  const int n = model.num_joints();
  std::vector<std::string> bodies = {"base"};
  for (int i = 1; i <= n; ++i) {
    std::string name = model.body_name(i);
    // Body names must be unique in MJCF.
    while (std::find(bodies.begin(), bodies.end(), name) != bodies.end()) {
      name += "_";
    }
    bodies.push_back(name);
  }
  std::ostringstream out;
  out << "<mujoco model=\"" << Escaped(model.name()) << "\">\n";
  const std::string offsets = OffsetsComment(model, p);
  if (!offsets.empty()) out << "  <!--" << offsets << "-->\n";
  out << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  const Eigen::Vector3d g_world = model.base().linear() * model.gravity();
  out << "  <option gravity=\"" << Vec(g_world) << "\"/>\n";
  out << "  <worldbody>\n";
  std::string indent = "    ";
  auto geoms = [&](int body) {
    for (const Capsule& c : model.collision()) {
      if (c.body != body) continue;
      if ((c.b - c.a).norm() < 1e-9) {
        out << indent << "  <geom type=\"sphere\" pos=\"" << Vec(c.a)
            << "\" size=\"" << Num(c.radius) << "\"/>\n";
      } else {
        out << indent << "  <geom type=\"capsule\" fromto=\"" << Vec(c.a)
            << " " << Vec(c.b) << "\" size=\"" << Num(c.radius) << "\"/>\n";
      }
    }
  };
  out << indent << "<body name=\"" << Escaped(bodies[0]) << "\" pos=\""
      << Vec(model.base().translation()) << "\" quat=\""
      << Quat(model.base().linear()) << "\">\n";
  geoms(0);
  // Body i + 1 inside its parent's, with its children inside it: a chain
  // nests, a tree branches.
  std::function<void(int)> write_body = [&](int i) {
    indent += "  ";
    const Joint& j = model.joint(i);
    // X(q) = P M(q + offset) L = B L^-1 M(q) L with B = X(0): a motion
    // about the axis R_L^T a through the point -R_L^T t_L of body frame B.
    const Eigen::Isometry3d B = model.JointTransform(i, 0.0);
    const Eigen::Matrix3d RLt = j.link_offset.linear().transpose();
    const Eigen::Vector3d axis = RLt * j.axis.normalized();
    out << indent << "<body name=\"" << Escaped(bodies[i + 1]) << "\" pos=\""
        << Vec(B.translation()) << "\" quat=\"" << Quat(B.linear()) << "\">\n";
    out << indent << "  <joint name=\"" << Escaped(j.name) << "\" type=\""
        << (j.type == JointType::kRevolute ? "hinge" : "slide")
        << "\" axis=\"" << Vec(axis) << "\"";
    if (j.type == JointType::kRevolute) {
      out << " pos=\"" << Vec(-(RLt * j.link_offset.translation())) << "\"";
    }
    if (j.limits.q_given) {
      out << " limited=\"true\" range=\"" << Num(j.limits.q_min) << " "
          << Num(j.limits.q_max) << "\"";
    } else {
      out << " limited=\"false\"";
    }
    out << " armature=\"" << Num(p.drive(0, i)) << "\" damping=\""
        << Num(p.drive(1, i)) << "\" frictionloss=\"" << Num(p.drive(2, i))
        << "\"/>\n";
    const Inertial in =
        InertialOf(p.links.col(i), "link " + std::to_string(i + 1) + " ('" +
                                       bodies[i + 1] + "')");
    TiXmlElement inertial("inertial");
    SetInertialAttributes(in, &inertial);
    TiXmlPrinter line;
    line.SetStreamPrinting();
    inertial.Accept(&line);
    out << indent << "  " << line.CStr() << "\n";
    geoms(i + 1);
    if (i == n - 1) {  // the tool is on the last joint's link
      out << indent << "  <site name=\"tool\" pos=\""
          << Vec(model.tool().translation()) << "\" quat=\""
          << Quat(model.tool().linear()) << "\"/>\n";
    }
    for (int k = i + 1; k < n; ++k) {
      if (model.parent(k) == i) write_body(k);
    }
    out << indent << "</body>\n";
    indent.resize(indent.size() - 2);
  };
  for (int k = 0; k < n; ++k) {
    if (model.parent(k) < 0) write_body(k);
  }
  out << indent << "</body>\n";
  out << "  </worldbody>\n  <actuator>\n";
  for (int i = 0; i < n; ++i) {
    const Joint& j = model.joint(i);
    out << "    <motor name=\"" << Escaped(j.name) << "\" joint=\""
        << Escaped(j.name) << "\"";
    if (std::isfinite(j.limits.tau_max)) {
      out << " ctrllimited=\"true\" ctrlrange=\"" << Num(-j.limits.tau_max)
          << " " << Num(j.limits.tau_max) << "\"";
    } else {
      out << " ctrllimited=\"false\"";
    }
    out << "/>\n";
  }
  out << "  </actuator>\n</mujoco>\n";
  return out.str();
}

// ---- The input MJCF, edited ------------------------------------------

// The chain the model was read with.
MjcfReadOptions ChainOf(const RobotModel& model) {
  MjcfReadOptions options;
  options.root_body = model.root_link();
  options.tip_body = model.tip_link();
  for (const auto& [name, q] : model.held_joints()) options.hold[name] = q;
  return options;
}

// Elements named `name` under `e`, in document order.
void Collect(TiXmlElement* e, const char* name,
             std::vector<TiXmlElement*>* found) {
  for (TiXmlElement* c = e->FirstChildElement(); c != nullptr;
       c = c->NextSiblingElement()) {
    if (c->ValueStr() == name) found->push_back(c);
    Collect(c, name, found);
  }
}

bool HasAssetFile(TiXmlElement* e) {
  for (TiXmlElement* c = e->FirstChildElement(); c != nullptr;
       c = c->NextSiblingElement()) {
    if (c->Attribute("file") != nullptr || HasAssetFile(c)) return true;
  }
  return false;
}

// Body `b` with k joints as k nested bodies, one joint each: the outer
// ones at the frames between the joints, holding the identified links
// (`links`, k - 1 columns) that one body's one inertial cannot; the last is
// the body itself, at the frame of its last joint.
void SplitBody(const mjModel& m, int b, TiXmlElement* body,
               const Eigen::Matrix<double, 10, Eigen::Dynamic>& links,
               const std::string& path,
               std::vector<Joint>::const_iterator joint) {
  static const char* kPlacement[] = {"pos",   "quat",   "euler",
                                     "axisangle", "xyaxes", "zaxes"};
  const int k = static_cast<int>(links.cols()) + 1;
  TiXmlElement inner = *body;
  std::vector<const TiXmlElement*> joints;
  for (const TiXmlElement* c = body->FirstChildElement(); c != nullptr;
       c = c->NextSiblingElement()) {
    if (c->ValueStr() == "joint") joints.push_back(c);
  }
  IDENT_DEMAND(static_cast<int>(joints.size()) == k);
  for (int t = 0; t < k - 1; ++t) {
    inner.RemoveChild(inner.FirstChildElement("joint"));
  }
  for (const char* key : kPlacement) inner.RemoveAttribute(key);
  const std::string name = internal::MjBodyName(m, b);
  for (int t = k - 2; t >= 0; --t) {
    TiXmlElement outer("body");
    std::string outer_name = name + "_" + joint[t].name;
    while (mj_name2id(&m, mjOBJ_BODY, outer_name.c_str()) >= 0) {
      outer_name += "_";
    }
    outer.SetAttribute("name", outer_name);
    if (t == 0) {
      for (const char* key : kPlacement) {
        if (const char* value = body->Attribute(key)) {
          outer.SetAttribute(key, value);
        }
      }
    }
    if (const char* value = body->Attribute("childclass")) {
      outer.SetAttribute("childclass", value);
    }
    outer.InsertEndChild(*joints[t]);
    const Eigen::Matrix<double, 10, 1> link = links.col(t);
    if (link.norm() > 0) {
      TiXmlElement inertial("inertial");
      SetInertialAttributes(
          InertialOf(link, path + ": joint '" + joint[t].name +
                               "' (the frame between two joints of body '" +
                               name + "')"),
          &inertial);
      outer.InsertEndChild(inertial);
    }
    outer.InsertEndChild(inner);
    inner = outer;
  }
  body->Parent()->ReplaceChild(body, inner);
}

void CheckNoInclude(const std::string& path, TiXmlElement* root) {
  std::vector<TiXmlElement*> includes;
  Collect(root, "include", &includes);
  IDENT_THROW_UNLESS(includes.empty(), path, ": <include file=\"",
                     includes.empty() || !includes[0]->Attribute("file")
                         ? ""
                         : includes[0]->Attribute("file"),
                     "\">: expected one file to edit the inertials of, got "
                     "an include (export from a model without includes)");
}

std::string EditedMjcf(const RobotModel& model, const DynamicParameters& p) {
  namespace fs = std::filesystem;
  const std::string& path = model.mjcf();
  const internal::MjcfChain chain = internal::ReadMjcfChain(path, ChainOf(model));
  const mjModel& m = *chain.model;
  const int n = model.num_joints();
  IDENT_DEMAND(static_cast<int>(chain.joint_ids.size()) == n);
  const Eigen::Matrix<double, 10, Eigen::Dynamic> merged =
      chain.description.parameters->links - chain.own;

  TiXmlDocument doc(path);
  IDENT_THROW_UNLESS(doc.LoadFile(), path, ": cannot read it as XML: ",
                     doc.ErrorDesc());
  TiXmlElement* root = doc.RootElement();
  CheckNoInclude(path, root);
  std::vector<TiXmlElement*> compilers;
  // MuJoCo numbers bodies in document order (depth first), and the joints
  // body by body in the order each body lists them.
  std::vector<TiXmlElement*> bodies = {nullptr}, joints;
  for (TiXmlElement* c = root->FirstChildElement("worldbody"); c != nullptr;
       c = c->NextSiblingElement("worldbody")) {
    Collect(c, "body", &bodies);
  }
  IDENT_THROW_UNLESS(static_cast<int>(bodies.size()) == m.nbody, path,
                     ": expected as many <body> elements as MuJoCo compiled (",
                     m.nbody - 1, "), got ", bodies.size() - 1);
  for (int b = 1; b < m.nbody; ++b) {
    const char* name = bodies[b]->Attribute("name");
    IDENT_THROW_UNLESS(name == nullptr || internal::MjBodyName(m, b) == name,
                       path, ": body ", b, ": expected '",
                       internal::MjBodyName(m, b), "' in document order, got '",
                       name, "'");
    for (TiXmlElement* c = bodies[b]->FirstChildElement(); c != nullptr;
         c = c->NextSiblingElement()) {
      if (c->ValueStr() == "joint" || c->ValueStr() == "freejoint") {
        joints.push_back(c);
      }
    }
  }
  IDENT_THROW_UNLESS(static_cast<int>(joints.size()) == m.njnt, path,
                     ": expected as many joints as MuJoCo compiled (", m.njnt,
                     "), got ", joints.size());

  Collect(root, "compiler", &compilers);
  bool explicit_all = false;
  for (TiXmlElement* c : compilers) {
    const char* from_geom = c->Attribute("inertiafromgeom");
    if ((from_geom != nullptr && std::string(from_geom) == "true") ||
        c->Attribute("settotalmass") != nullptr) {
      // Geoms (or a total mass) would override the inertials written: every
      // body gets its compiled inertial, the chain's the new ones.
      explicit_all = true;
      c->SetAttribute("inertiafromgeom", "auto");
      c->RemoveAttribute("settotalmass");
    }
  }
  auto set_inertial = [&](int b, const Inertial& in) {
    while (TiXmlElement* old = bodies[b]->FirstChildElement("inertial")) {
      bodies[b]->RemoveChild(old);
    }
    TiXmlElement inertial("inertial");
    SetInertialAttributes(in, &inertial);
    if (bodies[b]->FirstChild() != nullptr) {
      bodies[b]->InsertBeforeChild(bodies[b]->FirstChild(), inertial);
    } else {
      bodies[b]->InsertEndChild(inertial);
    }
  };
  std::vector<bool> edited(m.nbody, false);
  for (int i = 0; i < n; ++i) {
    const int b = chain.link_bodies[i];
    const std::string joint = model.joint(i).name;
    if (b < 0) continue;  // a frame between two joints: SplitBody
    set_inertial(b, InertialOf(p.links.col(i) - merged.col(i),
                               path + ": body '" + internal::MjBodyName(m, b) +
                                   "' (the identified link less the bodies "
                                   "merged into it)"));
    edited[b] = true;
  }
  if (explicit_all) {
    for (int b = 1; b < m.nbody; ++b) {
      if (edited[b] || m.body_mass[b] <= 0) continue;
      Inertial in;
      const Eigen::Isometry3d X = Eigen::Isometry3d(
          Eigen::Translation3d(Eigen::Vector3d(m.body_ipos + 3 * b)) *
          Eigen::Quaterniond(m.body_iquat[4 * b], m.body_iquat[4 * b + 1],
                             m.body_iquat[4 * b + 2], m.body_iquat[4 * b + 3]));
      in.mass = m.body_mass[b];
      in.com = X.translation();
      in.I = X.linear() *
             Eigen::Vector3d(m.body_inertia + 3 * b).asDiagonal() *
             X.linear().transpose();
      set_inertial(b, in);
    }
  }
  const DriveModel& drive = model.drive();  // checked by the caller
  for (int i = 0; i < n; ++i) {
    TiXmlElement* j = joints[chain.joint_ids[i]];
    if (drive.rotor_inertia) j->SetAttribute("armature", Num(p.drive(0, i)));
    if (drive.viscous) j->SetAttribute("damping", Num(p.drive(1, i)));
    if (drive.coulomb) j->SetAttribute("frictionloss", Num(p.drive(2, i)));
  }
  // Last, as it replaces elements: bodies with several joints split.
  for (int i = 0; i < n;) {
    if (chain.link_bodies[i] >= 0) {
      ++i;
      continue;
    }
    const int b = m.jnt_bodyid[chain.joint_ids[i]];
    int count = 1;
    while (chain.link_bodies[i + count - 1] < 0) ++count;
    SplitBody(m, b, bodies[b], p.links.middleCols(i, count - 1), path,
              model.joints().begin() + i);
    i += count;
  }
  // Asset files found from the input's folder wherever the output goes.
  if (HasAssetFile(root)) {
    const fs::path folder = fs::absolute(fs::path(path)).parent_path();
    if (compilers.empty()) {
      TiXmlElement compiler("compiler");
      root->InsertBeforeChild(root->FirstChild(), compiler);
      compilers.push_back(root->FirstChildElement("compiler"));
    }
    bool has_asset = false, has_mesh = false, has_texture = false;
    for (TiXmlElement* c : compilers) {
      for (const char* key : {"assetdir", "meshdir", "texturedir"}) {
        const char* dir = c->Attribute(key);
        if (dir == nullptr) continue;
        has_asset |= std::string(key) == "assetdir";
        has_mesh |= std::string(key) == "meshdir";
        has_texture |= std::string(key) == "texturedir";
        if (!fs::path(dir).is_absolute()) {
          c->SetAttribute(key, (folder / dir).lexically_normal().string());
        }
      }
    }
    if (!has_asset && !has_mesh) {
      compilers.front()->SetAttribute("meshdir", folder.string());
    }
    if (!has_asset && !has_texture) {
      compilers.front()->SetAttribute("texturedir", folder.string());
    }
  }
  const std::string offsets = OffsetsComment(model, p);
  if (!offsets.empty()) {
    TiXmlComment comment(offsets.c_str());
    root->InsertBeforeChild(root->FirstChild(), comment);
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

}  // namespace

void CheckMjcfExport(const RobotModel& model) {
  CheckTransmission(model);
  if (model.mjcf().empty()) return;
  TiXmlDocument doc(model.mjcf());
  IDENT_THROW_UNLESS(doc.LoadFile(), model.mjcf(), ": cannot read it as XML: ",
                     doc.ErrorDesc());
  CheckNoInclude(model.mjcf(), doc.RootElement());
}

std::string MjcfWithParameters(const RobotModel& model,
                               const DynamicParameters& parameters) {
  IDENT_THROW_UNLESS(parameters.links.cols() == model.num_joints() &&
                         parameters.drive.cols() == model.num_joints(),
                     "model '", model.name(), "': expected parameters for ",
                     model.num_joints(), " joints, got ",
                     parameters.links.cols());
  CheckDrive(model, parameters);
  return model.mjcf().empty() ? NewMjcf(model, parameters)
                              : EditedMjcf(model, parameters);
}

}  // namespace ident
