#include "ident/model/robot_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace {

JointTransformCoefficients MakeTransformCoefficients(const Joint& j) {
  const Eigen::Matrix3d& Rp = j.placement.linear();
  const Eigen::Vector3d& pp = j.placement.translation();
  const Eigen::Matrix3d& Rl = j.link_offset.linear();
  const Eigen::Vector3d& pl = j.link_offset.translation();
  const Eigen::Vector3d& a = j.axis;
  JointTransformCoefficients k;
  if (j.type == JointType::kRevolute) {
    // Rot(a, t) = a a^T + (1 - a a^T) cos t + [a]x sin t.
    const Eigen::Matrix3d A = a * a.transpose();
    const Eigen::Matrix3d B = Eigen::Matrix3d::Identity() - A;
    Eigen::Matrix3d C;
    // clang-format off
    C <<     0, -a.z(),  a.y(),
         a.z(),      0, -a.x(),
        -a.y(),  a.x(),      0;
    // clang-format on
    k.E0 = Rp * A * Rl;
    k.Ec = Rp * B * Rl;
    k.Es = Rp * C * Rl;
    k.r0 = pp + Rp * A * pl;
    k.rc = Rp * B * pl;
    k.rs = Rp * C * pl;
  } else {
    k.E0 = Rp * Rl;
    k.Ec.setZero();
    k.Es.setZero();
    k.r0 = pp + Rp * pl;
    k.rc = Rp * a;
    k.rs.setZero();
  }
  return k;
}

}  // namespace

const std::vector<std::string>& LinkParameterNames() {
  static const std::vector<std::string> kNames = {
      "m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"};
  return kNames;
}

RobotModel::RobotModel(RobotDescription description)
    : d_(std::move(description)) {
  const int n = num_joints();
  IDENT_THROW_UNLESS(n > 0,
                     "model '",
                     d_.name,
                     "': expected at least one ",
                     "joint, got none");
  IDENT_THROW_UNLESS(IsPrintableUtf8(d_.name),
                     "name: expected printable UTF-8 text, got bytes that "
                     "are not: '",
                     d_.name,
                     "'");
  for (const Joint& j : d_.joints) {
    IDENT_THROW_UNLESS(IsPrintableUtf8(j.name),
                       "model '",
                       d_.name,
                       "': joint name: expected printable UTF-8 text, got '",
                       j.name,
                       "'");
  }
  IDENT_THROW_UNLESS(d_.gravity.allFinite(),
                     "model '",
                     d_.name,
                     "': gravity: expected finite numbers");
  IDENT_THROW_UNLESS(d_.base.matrix().allFinite() && d_.tool.matrix().allFinite(),
                     "model '",
                     d_.name,
                     "': base and tool: expected finite placements");
  for (const Capsule& c : d_.collision) {
    IDENT_THROW_UNLESS(c.body >= 0 && c.body <= n && c.a.allFinite() &&
                           c.b.allFinite() && std::isfinite(c.radius) &&
                           c.radius >= 0,
                       "model '", d_.name,
                       "': collision capsule: expected a body in 0..", n,
                       ", finite end points and a radius >= 0, got body ",
                       c.body, " radius ", c.radius);
  }
  // In body order, whatever order the file gave them in.
  std::stable_sort(d_.collision.begin(), d_.collision.end(),
                   [](const Capsule& a, const Capsule& b) { return a.body < b.body; });
  if (d_.collision_hulls.empty()) {
    for (const Capsule& c : d_.collision) {
      ConvexShape shape;
      shape.body = c.body;
      shape.points = {c.a, c.b};
      shape.radius = c.radius;
      d_.collision_hulls.push_back(shape);
    }
  }
  for (const ConvexShape& s : d_.collision_hulls) {
    IDENT_THROW_UNLESS(s.body >= 0 && s.body <= n && !s.points.empty(),
                       "model '", d_.name,
                       "': collision shape: expected a body in 0..", n,
                       " and at least one point, got body ", s.body);
  }
  parent_.resize(n);
  support_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = d_.joints[i];
    for (int k = 0; k < i; ++k) {
      // Logs, limits and --hold name joints: two by one name are ambiguous.
      IDENT_THROW_UNLESS(d_.joints[k].name != j.name, "model '", d_.name,
                         "': joint '", j.name, "': expected each joint name "
                         "once, got it for joints ", k + 1, " and ", i + 1);
    }
    parent_[i] = j.parent == Joint::kPreviousJoint ? i - 1 : j.parent;
    // Parents first: every recursion runs in joint order.
    IDENT_THROW_UNLESS(parent_[i] >= -1 && parent_[i] < i, "model '",
                       d_.name, "': joint '", j.name, "' parent: expected the "
                       "base or an earlier joint (1..", i, "), got joint ",
                       parent_[i] + 1);
    is_chain_ = is_chain_ && parent_[i] == i - 1;
    if (parent_[i] >= 0) support_[i] = support_[parent_[i]];
    support_[i].push_back(i);
  }
  ResolvePayloadLink();
  gravity_in_base_ = d_.base.linear().transpose() * d_.gravity;
  S_.resize(n);
  for (int i = 0; i < n; ++i) {
    Joint& j = d_.joints[i];
    const double norm = j.axis.norm();
    IDENT_THROW_UNLESS(std::isfinite(norm) && norm > 1e-9,
                       "model '",
                       d_.name,
                       "': joint '",
                       j.name,
                       "': expected a non-zero axis, got norm ",
                       norm);
    j.axis /= norm;
    IDENT_THROW_UNLESS(j.limits.q_min <= j.limits.q_max,
                       "model '",
                       d_.name,
                       "': joint '",
                       j.name,
                       "': limits.q: expected min <= max, got [",
                       j.limits.q_min,
                       ", ",
                       j.limits.q_max,
                       "]");
    const Eigen::Matrix3d& R = j.link_offset.linear();
    const Eigen::Vector3d& p = j.link_offset.translation();
    if (j.type == JointType::kRevolute) {
      S_[i] << R.transpose() * j.axis, R.transpose() * j.axis.cross(p);
    } else {
      S_[i] << Eigen::Vector3d::Zero(), R.transpose() * j.axis;
    }
  }

  X_.resize(n);
  for (int i = 0; i < n; ++i) X_[i] = MakeTransformCoefficients(d_.joints[i]);

  if (d_.motor_from_joint.size() == 0) {
    Nq_ = Eigen::MatrixXd::Identity(n, n);
  } else {
    Nq_ = d_.motor_from_joint;
    IDENT_THROW_UNLESS(Nq_.rows() == n && Nq_.cols() == n,
                       "model '",
                       d_.name,
                       "': transmission: expected a ",
                       n,
                       "x",
                       n,
                       " matrix, got ",
                       Nq_.rows(),
                       "x",
                       Nq_.cols());
    IDENT_THROW_UNLESS(Nq_.allFinite(),
                       "model '",
                       d_.name,
                       "': transmission: expected finite numbers");
    for (int k = 0; k < n; ++k) {
      IDENT_THROW_UNLESS(Nq_(k, k) != 0.0,
                         "model '",
                         d_.name,
                         "': transmission: expected a non-zero gear ratio for "
                         "joint ",
                         k + 1,
                         ", got 0");
    }
    IDENT_THROW_UNLESS(Nq_.fullPivLu().isInvertible(),
                       "model '",
                       d_.name,
                       "': transmission: expected an invertible coupling "
                       "matrix");
  }
  U_ = Nq_;
  for (int k = 0; k < n; ++k) U_.row(k) /= Nq_(k, k);
  U_entries_.resize(n);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      if (U_(k, j) != 0.0) U_entries_[k].emplace_back(j, U_(k, j));
    }
  }

  if (d_.parameters) {
    const DynamicParameters& p = *d_.parameters;
    IDENT_THROW_UNLESS(p.links.cols() == n,
                       "model '",
                       d_.name,
                       "': parameters.links: expected ",
                       n,
                       " rows, got ",
                       p.links.cols());
    IDENT_THROW_UNLESS(p.drive.cols() == n,
                       "model '",
                       d_.name,
                       "': parameters.drive: expected ",
                       n,
                       " rows, got ",
                       p.drive.cols());
  }
}

std::vector<std::string> RobotModel::ParameterNames() const {
  std::vector<std::string> names;
  const int n = num_joints();
  names.reserve(num_parameters());
  for (int i = 0; i < n; ++i) {
    for (const std::string& base : LinkParameterNames()) {
      names.push_back(base + std::to_string(i + 1));
    }
  }
  for (int i = 0; i < n; ++i) {
    const std::string k = std::to_string(i + 1);
    if (d_.drive.rotor_inertia) names.push_back("Ia" + k);
    if (d_.drive.viscous) names.push_back("fv" + k);
    if (d_.drive.coulomb) names.push_back("fc" + k);
    if (d_.drive.offset) names.push_back("fo" + k);
  }
  return names;
}

Eigen::VectorXd RobotModel::ToVector(const DynamicParameters& p) const {
  const int n = num_joints();
  IDENT_DEMAND(p.links.cols() == n && p.drive.cols() == n);
  Eigen::VectorXd pi(num_parameters());
  pi.head(10 * n) = p.links.reshaped();
  int c = 10 * n;
  for (int i = 0; i < n; ++i) {
    if (d_.drive.rotor_inertia) pi(c++) = p.drive(0, i);
    if (d_.drive.viscous) pi(c++) = p.drive(1, i);
    if (d_.drive.coulomb) pi(c++) = p.drive(2, i);
    if (d_.drive.offset) pi(c++) = p.drive(3, i);
  }
  return pi;
}

DynamicParameters RobotModel::FromVector(const Eigen::VectorXd& pi) const {
  const int n = num_joints();
  IDENT_DEMAND(pi.size() == num_parameters());
  DynamicParameters p = ZeroParameters();
  p.links = pi.head(10 * n).reshaped(10, n);
  int c = 10 * n;
  for (int i = 0; i < n; ++i) {
    if (d_.drive.rotor_inertia) p.drive(0, i) = pi(c++);
    if (d_.drive.viscous) p.drive(1, i) = pi(c++);
    if (d_.drive.coulomb) p.drive(2, i) = pi(c++);
    if (d_.drive.offset) p.drive(3, i) = pi(c++);
  }
  return p;
}

DynamicParameters RobotModel::ZeroParameters() const {
  DynamicParameters p;
  p.links.setZero(10, num_joints());
  p.drive.setZero(4, num_joints());
  return p;
}

Eigen::Isometry3d RobotModel::JointTransform(int i, double q) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d E;
  Eigen::Vector3d r;
  JointTransform(i, q, &E, &r);
  X.linear() = E;
  X.translation() = r;
  return X;
}

Eigen::Matrix3d InertiaAboutOrigin(const Eigen::Matrix<double, 10, 1>& p) {
  Eigen::Matrix3d I;
  // clang-format off
  I << p(4), p(5), p(7),
       p(5), p(6), p(8),
       p(7), p(8), p(9);
  // clang-format on
  return I;
}

Eigen::Matrix4d PseudoInertia(const Eigen::Matrix<double, 10, 1>& p) {
  const Eigen::Matrix3d I = InertiaAboutOrigin(p);
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = p.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = p.segment<3>(1).transpose();
  J(3, 3) = p(0);
  return J;
}

bool IsPhysicallyValid(const Eigen::Matrix<double, 10, 1>& p,
                       double tolerance) {
  if (!p.allFinite() || p(0) < -tolerance) return false;
  const Eigen::Matrix4d J = PseudoInertia(p);
  const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(J);
  return eig.eigenvalues().minCoeff() >= -tolerance * scale;
}

Eigen::Matrix<double, 10, 1> LinkParametersFromCom(
    double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_com) {
  // Parallel axis theorem: I_O = I_C + m (c^T c 1 - c c^T).
  const Eigen::Matrix3d I =
      I_com + mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() -
                      c * c.transpose());
  Eigen::Matrix<double, 10, 1> p;
  p << mass, mass * c, I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
  return p;
}

Eigen::Matrix<double, 10, 1> LinkParametersInFrame(
    const Eigen::Matrix<double, 10, 1>& p, const Eigen::Isometry3d& X_AB) {
  const double m = p(0);
  const Eigen::Matrix3d& R = X_AB.linear();
  const Eigen::Vector3d& t = X_AB.translation();
  const Eigen::Vector3d h_A = p.segment<3>(1);
  const Eigen::Matrix3d I_A = InertiaAboutOrigin(p);
  // Shift to frame B's origin in A's axes: I_B' = I_A + S(t)S(h) + S(h - m
  // t)S(t) (parallel axis theorem written with first moments, valid for m = 0),
  // then rotate into B's axes.
  auto S = [](const Eigen::Vector3d& v) {
    Eigen::Matrix3d M;
    // clang-format off
    M <<     0, -v.z(),  v.y(),
         v.z(),      0, -v.x(),
        -v.y(),  v.x(),      0;
    // clang-format on
    return M;
  };
  const Eigen::Vector3d h_shift = h_A - m * t;  // first moment about B origin
  const Eigen::Matrix3d I_shift = I_A + S(t) * S(h_A) + S(h_shift) * S(t);
  const Eigen::Matrix3d I_B = R.transpose() * I_shift * R;
  const Eigen::Vector3d h_B = R.transpose() * h_shift;
  Eigen::Matrix<double, 10, 1> out;
  out << m, h_B, I_B(0, 0), I_B(0, 1), I_B(1, 1), I_B(0, 2), I_B(1, 2),
      I_B(2, 2);
  return out;
}

void RobotModel::ResolvePayloadLink() {
  payload_carrier_ = num_joints() - 1;
  payload_frame_ = d_.tool;
  payload_frame_name_ = "flange";
  if (d_.payload_link.empty()) return;
  std::vector<std::string> moving;
  for (size_t b = 1; b < d_.body_links.size(); ++b) {
    for (size_t k = 0; k < d_.body_links[b].size(); ++k) {
      moving.push_back(d_.body_links[b][k]);
      if (d_.body_links[b][k] != d_.payload_link) continue;
      const bool framed = b < d_.body_link_frames.size() &&
                          k < d_.body_link_frames[b].size();
      // A body's first link is its frame; a reader that records no frames
      // for the others (MJCF) cannot place a payload on them.
      IDENT_THROW_UNLESS(framed || k == 0, "model '", d_.name,
                         "': --payload-link '", d_.payload_link,
                         "': expected a link whose frame the model records, "
                         "got one merged into '", d_.body_links[b][0],
                         "' (name that one)");
      payload_carrier_ = static_cast<int>(b) - 1;
      payload_frame_ =
          framed ? d_.body_link_frames[b][k] : Eigen::Isometry3d::Identity();
      payload_frame_name_ = d_.payload_link;
      return;
    }
  }
  const bool on_base =
      !d_.body_links.empty() &&
      std::find(d_.body_links[0].begin(), d_.body_links[0].end(),
                d_.payload_link) != d_.body_links[0].end();
  internal::ThrowInputError(internal::StrCat(
      "model '", d_.name, "': --payload-link '", d_.payload_link,
      "': expected a link the model's joints move (a URDF link), got ",
      on_base ? "a link fixed to the base"
              : "none by that name" +
                    internal::NearestNames(d_.payload_link, moving)));
}

}  // namespace ident
