#include "ident/model/urdf_writer.h"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <map>
#include <optional>
#include <sstream>

#include "ident/model/internal/urdf_document.h"
#include "ident/model/robot_model.h"
#include "ident/support/error.h"

namespace ident {
namespace {

using internal::ParseUrdfFile;

// The links whose inertial changes: a new one (mass, centre of mass and
// inertia about it, in the link frame) or none.
struct NewInertial {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};
using InertialEdits = std::map<std::string, std::optional<NewInertial>>;

// Marks the inertials of `link`'s fixed descendants (up to the next moving
// joints) for removal.
void ClearFixedSubtree(const urdf::Link& link, InertialEdits* edits) {
  for (const auto& child : link.child_links) {
    if (child->parent_joint->type != urdf::Joint::FIXED) continue;
    (*edits)[child->name] = std::nullopt;
    ClearFixedSubtree(*child, edits);
  }
}

std::string Digits17(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

}  // namespace

namespace {

// The URDF with new inertials and, given `drive`, new joint dynamics, for
// the model joints `moving` (a chain's or a tree's, in the model's order).
std::string EditedUrdf(const std::string& path,
                       const std::vector<std::string>& moving,
                       const Eigen::Matrix<double, 10, Eigen::Dynamic>& links,
                       const DynamicParameters* parameters,
                       const DriveModel* drive) {
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdfFile(path);
  IDENT_THROW_UNLESS(static_cast<Eigen::Index>(moving.size()) == links.cols(),
                     path, ": expected inertials for ", moving.size(),
                     " moving joints, got ", links.cols());
  InertialEdits edits;
  for (size_t k = 0; k < moving.size(); ++k) {
    const urdf::JointConstSharedPtr joint = urdf->getJoint(moving[k]);
    IDENT_THROW_UNLESS(joint != nullptr && joint->type != urdf::Joint::FIXED,
                       path, ": joint '", moving[k], "': expected a moving "
                       "joint of the URDF (the model's), got ",
                       joint ? "a fixed one" : "none by that name");
    const auto child = urdf->getLink(joint->child_link_name);
    const Eigen::Matrix<double, 10, 1> p = links.col(static_cast<Eigen::Index>(k));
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
    // The links fixed to it are merged into it; held branches keep theirs.
    ClearFixedSubtree(*child, &edits);
  }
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
  if (drive != nullptr) {
    std::string unheld;
    for (TiXmlElement* joint = robot->FirstChildElement("joint");
         joint != nullptr; joint = joint->NextSiblingElement("joint")) {
      const char* name = joint->Attribute("name");
      if (name == nullptr) continue;
      const auto at = std::find(moving.begin(), moving.end(), name);
      if (at == moving.end()) continue;
      const Eigen::Index k = at - moving.begin();
      const double fv = parameters->drive(1, k), fc = parameters->drive(2, k);
      IDENT_THROW_UNLESS((!drive->viscous || fv >= 0) &&
                             (!drive->coulomb || fc >= 0),
                         path, ": joint '", name, "': expected a non-negative "
                         "damping and friction to export, got ", fv, " and ",
                         fc);
      if (drive->viscous || drive->coulomb) {
        TiXmlElement* dynamics = joint->FirstChildElement("dynamics");
        if (dynamics == nullptr) {
          joint->InsertEndChild(TiXmlElement("dynamics"));
          dynamics = joint->FirstChildElement("dynamics");
        }
        if (drive->viscous) dynamics->SetAttribute("damping", Digits17(fv));
        if (drive->coulomb) dynamics->SetAttribute("friction", Digits17(fc));
      }
      if (drive->rotor_inertia) {
        unheld += " " + std::string(name) + " Ia " +
                  Digits17(parameters->drive(0, k));
      }
      if (drive->offset) {
        unheld += " " + std::string(name) + " fo " +
                  Digits17(parameters->drive(3, k));
      }
    }
    if (!unheld.empty()) {
      const std::string text =
          " ident: rotor inertias Ia [kg m^2] and torque offsets fo [N m], "
          "which URDF cannot hold (the model YAML of --export-model does):" +
          unheld + " ";
      robot->InsertBeforeChild(robot->FirstChild(), TiXmlComment(text.c_str()));
    }
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

}  // namespace

std::string UrdfWithInertials(
    const std::string& path,
    const std::vector<std::string>& joints,
    const Eigen::Matrix<double, 10, Eigen::Dynamic>& links) {
  return EditedUrdf(path, joints, links, nullptr, nullptr);
}

std::string UrdfWithDynamics(const std::string& path,
                             const std::vector<std::string>& joints,
                             const DynamicParameters& parameters,
                             const DriveModel& drive) {
  return EditedUrdf(path, joints, parameters.links, &parameters, &drive);
}

}  // namespace ident
