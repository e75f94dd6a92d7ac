#include "ident/urdf_reader.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "ident/error.h"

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

// Adds the inertia of `link` and of everything hanging from it through fixed
// joints (except `skip`, the next link of the chain) to `acc`.
void MergeFixedSubtree(const urdf::Link& link,
                       const Eigen::Isometry3d& X_F_link,
                       const std::string& skip,
                       const std::string& path,
                       Eigen::Matrix<double, 10, 1>* acc) {
  *acc += InertialInFrame(link, X_F_link, path);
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
        acc);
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

}  // namespace

RobotDescription ReadUrdf(const std::string& path,
                          const std::string& root_link,
                          const std::string& tip_link) {
  std::ifstream file(path);
  IDENT_THROW_UNLESS(file.good(), path, ": cannot open the file");
  std::stringstream text;
  text << file.rdbuf();
  urdf::ModelInterfaceSharedPtr urdf;
  std::string problem;
  {
    FirstErrorRecorder errors;
    urdf = urdf::parseURDF(text.str());
    problem = errors.first;
  }
  IDENT_THROW_UNLESS(urdf != nullptr,
                     path,
                     ": expected a valid URDF document, got one urdfdom "
                     "cannot parse (",
                     problem.empty() ? "no reason given" : problem,
                     ")");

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

  RobotDescription d;
  d.name = urdf->getName();
  std::vector<Eigen::Matrix<double, 10, 1>> links;
  // Placement accumulated since the last moving link (or the base).
  Eigen::Isometry3d X_acc = Eigen::Isometry3d::Identity();
  for (size_t c = 0; c < chain.size(); ++c) {
    const urdf::Joint& uj = *chain[c];
    const auto child = urdf->getLink(uj.child_link_name);
    const std::string next =
        c + 1 < chain.size() ? chain[c + 1]->child_link_name : "";
    const Eigen::Isometry3d origin =
        ToIsometry(uj.parent_to_joint_origin_transform);
    if (uj.type == urdf::Joint::FIXED) {
      X_acc = X_acc * origin;
      if (!links.empty()) {
        MergeFixedSubtree(*child, X_acc, next, path, &links.back());
      }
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
    MergeFixedSubtree(*child, X_acc, next, path, &links.back());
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

}  // namespace ident
