#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ident/model/capsule.h"
#include "ident/model/convex_shape.h"
#include "ident/support/sincos.h"

namespace ident {

using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class JointType { kRevolute, kPrismatic };
enum class DhConvention { kStandard, kModified };

/// One row of a DH table. Standard (distal): (a_i, alpha_i, d_i, theta_i) as
/// in H_{i-1}^i = Rz(theta) Tz(d) Tx(a) Rx(alpha). Modified (proximal, Craig):
/// (a_{i-1}, alpha_{i-1}, d_i, theta_i) as in Rx(alpha) Tx(a) Rz(theta) Tz(d).
/// theta (revolute) or d (prismatic) is the constant offset of the joint
/// variable.
struct DhRow {
  double a = 0.0;
  double alpha = 0.0;
  double d = 0.0;
  double theta = 0.0;
};

/// Joint limits; a missing limit is +infinity (or the default range).
struct JointLimits {
  double q_min = -M_PI;
  double q_max = M_PI;
  /// Whether the model gave q_min and q_max (not the default range): only
  /// given ones say what a logged position can be.
  bool q_given = false;
  double qd_max = std::numeric_limits<double>::infinity();
  double qdd_max = std::numeric_limits<double>::infinity();
  double tau_max = std::numeric_limits<double>::infinity();
};

/// A joint and the link it carries. The placement of link frame i in its
/// parent link frame (link i-1 in a chain, link `parent` in a tree) is
///   X_{p,i}(q) = placement * Motion(axis, q + offset) * link_offset,
/// which covers both DH conventions (standard DH needs link_offset, since its
/// link frame i sits at the distal end) and URDF (link_offset = identity).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in joint frame
  double offset = 0.0;
  Eigen::Isometry3d link_offset = Eigen::Isometry3d::Identity();
  JointLimits limits;
  std::optional<DhRow> dh;  // kept for display when read from a DH table
  /// The joint whose link this joint is mounted on: kPreviousJoint (the
  /// chain's i-1, the default), kBase, or the index of an earlier joint (a
  /// tree: joints come in an order where every parent precedes its
  /// children).
  static constexpr int kPreviousJoint = -2;
  static constexpr int kBase = -1;
  int parent = kPreviousJoint;
};

/// Which drive parameters (per joint, joint side) the regressor carries.
/// tau_drive = Ia*qdd + fv*qd + fc*sign(qd) + fo, written for the motor
/// velocity when a transmission couples joints.
struct DriveModel {
  bool rotor_inertia = false;
  bool viscous = false;
  bool coulomb = false;
  bool offset = false;
  int num_per_joint() const {
    return int(rotor_inertia) + int(viscous) + int(coulomb) + int(offset);
  }
};

/// Dynamic parameters of a whole robot.
/// links.col(i) = [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] of link i+1,
/// first moment m*c and inertia about the origin of link frame i+1, in that
/// frame (Pinocchio's toDynamicParameters order). drive.col(i) = [Ia, fv, fc,
/// fo] of joint i+1.
struct DynamicParameters {
  Eigen::Matrix<double, 10, Eigen::Dynamic> links;
  Eigen::Matrix<double, 4, Eigen::Dynamic> drive;
};

/// Everything a model file says, before checks. Readers fill this in.
struct RobotDescription {
  std::string name;
  /// The file it was loaded from (LoadRobotModel), "" when built in code.
  std::string source;
  /// For a URDF (an MJCF): the links (bodies) the chain runs from and to
  /// (empty otherwise), and per body (0 the base) the URDF links (MJCF
  /// bodies) merged into it.
  std::string root_link, tip_link;
  std::string urdf;  // the URDF file read, "" for a DH model
  std::string mjcf;  // the MJCF file read, "" unless the model is one
  std::vector<std::vector<std::string>> body_links;
  /// Per body, each of its body_links' frames in the body's frame (empty
  /// when the reader does not record them).
  std::vector<std::vector<Eigen::Isometry3d>> body_link_frames;
  /// The link a payload is fixed to (--payload-link): a name in
  /// body_links; empty, the flange (the tool frame of the last link).
  std::string payload_link;
  /// The URDF's links that are in no body: above the chosen root.
  std::vector<std::string> links_outside;
  /// Moving joints off the chain (fingers), by name, and the position each
  /// is held at: their links are merged into the body they hang from.
  std::vector<std::pair<std::string, double>> held_joints;
  /// Pairs of links (URDF link or joint names, "base") whose collision
  /// a self-collision check leaves out (the model YAML's
  /// collision_exclude).
  std::vector<std::pair<std::string, std::string>> collision_exclude;
  std::optional<DhConvention> dh;
  std::vector<Joint> joints;
  /// In the world frame, which is the base frame unless `base` places the
  /// robot (on a pedestal, a tilted mount).
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  /// World from base frame (frame 0 of the chain).
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  /// Last link frame to the tool (flange) frame.
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  /// Collision geometry for self-collision checks (may be empty): the
  /// capsules the design keeps apart, and the convex shapes they bound
  /// (a mesh's hull), which the final check measures. A model given only
  /// capsules (YAML) gets them as its shapes.
  std::vector<Capsule> collision;
  std::vector<ConvexShape> collision_hulls;
  /// Why the model's collision geometry cannot be used (a URDF mesh of a
  /// format we do not read); empty when it can. Only a self-collision check
  /// needs it, so the model still loads.
  std::string collision_error;
  DriveModel drive;
  /// Nq with q_motor = Nq * q_joint (diagonal gear ratios plus couplings);
  /// empty means identity (direct drive).
  Eigen::MatrixXd motor_from_joint;
  /// Motor torque per ampere, motor side [N m/A] (empty: none given), for
  /// logs that record currents.
  std::vector<double> torque_constants;
  std::optional<DynamicParameters> parameters;
  /// Per link (10 x n; empty: none), the part of its nominal parameters
  /// that belongs to bodies a model file keeps as they are when the model
  /// is exported into it: a URDF's held branches (fingers), an MJCF's
  /// merged bodies (welded ones too). An export writes the rest.
  Eigen::Matrix<double, 10, Eigen::Dynamic> kept_in_file;
};

/// X_{i-1,i}(q) written as E = E0 + cos(q') Ec + sin(q') Es and
/// r = r0 + cos(q') rc + sin(q') rs (revolute, q' = q + offset) or
/// r = r0 + q' rc (prismatic, Ec = Es = 0): Rodrigues' formula pushed through
/// the fixed placements, so that evaluating a joint costs one sincos and a
/// few multiply-adds whatever its axis and convention.
struct JointTransformCoefficients {
  Eigen::Matrix3d E0, Ec, Es;
  Eigen::Vector3d r0, rc, rs;
};

/// Immutable, checked robot: a serial chain, or a tree from a fixed base,
/// of joints, each a fixed placement on its parent link and a motion about
/// (or along) one axis. Joints are ordered parents first.
class RobotModel {
 public:
  /// @throws InputError if the description is inconsistent (sizes, axes,
  /// transmission, parameters).
  explicit RobotModel(RobotDescription description);

  const std::string& name() const { return d_.name; }
  /// The model file it was loaded from, or "".
  const std::string& source() const { return d_.source; }
  const std::string& root_link() const { return d_.root_link; }
  const std::string& tip_link() const { return d_.tip_link; }
  const std::string& urdf() const { return d_.urdf; }
  const std::string& mjcf() const { return d_.mjcf; }
  /// RobotDescription::kept_in_file, zero (10 x n) when it was empty.
  Eigen::Matrix<double, 10, Eigen::Dynamic> kept_in_file() const {
    if (d_.kept_in_file.cols() == num_joints()) return d_.kept_in_file;
    return Eigen::Matrix<double, 10, Eigen::Dynamic>::Zero(10, num_joints());
  }
  const std::vector<std::pair<std::string, double>>& held_joints() const {
    return d_.held_joints;
  }
  const std::vector<std::string>& links_outside() const {
    return d_.links_outside;
  }
  const std::vector<std::vector<std::string>>& body_links() const {
    return d_.body_links;
  }
  /// Where a payload is fixed: the link (0-based) that carries it, the
  /// payload's frame in that link's frame, and the frame's name ("flange",
  /// or the --payload-link).
  int payload_carrier() const { return payload_carrier_; }
  const Eigen::Isometry3d& payload_frame() const { return payload_frame_; }
  const std::string& payload_frame_name() const {
    return payload_frame_name_;
  }
  /// A body (0 the base) by name: its URDF link, else "base" or the name of
  /// the joint that moves it.
  std::string body_name(int body) const {
    if (body >= 0 && body < static_cast<int>(d_.body_links.size()) &&
        !d_.body_links[body].empty()) {
      return d_.body_links[body].front();
    }
    return body <= 0 ? std::string("base") : d_.joints[body - 1].name;
  }
  const std::vector<std::pair<std::string, std::string>>& collision_exclude()
      const {
    return d_.collision_exclude;
  }
  int num_joints() const { return static_cast<int>(d_.joints.size()); }
  const Joint& joint(int i) const { return d_.joints[i]; }
  /// The joint whose link joint i is mounted on, -1 for the base; always
  /// less than i.
  int parent(int i) const { return parent_[i]; }
  /// Joint i and the joints it is carried by, from the base out: the rows
  /// where link i appears in the regressor.
  const std::vector<int>& support(int i) const { return support_[i]; }
  /// Whether every joint hangs from the previous one.
  bool is_chain() const { return is_chain_; }
  /// Whether joint a is joint b or carries it (a is on b's support).
  bool Supports(int a, int b) const {
    while (b > a) b = parent_[b];
    return a == b;
  }
  /// The body (0 the base, i + 1 link i) that `body` is mounted on; -1 for
  /// the base.
  int parent_body(int body) const {
    return body <= 0 ? -1 : parent_[body - 1] + 1;
  }
  const std::vector<Joint>& joints() const { return d_.joints; }
  const std::optional<DhConvention>& dh() const { return d_.dh; }
  /// Gravity in the base frame (the description's, rotated from the world
  /// frame): what the dynamics use.
  const Eigen::Vector3d& gravity() const { return gravity_in_base_; }
  /// World from base frame.
  const Eigen::Isometry3d& base() const { return d_.base; }
  const Eigen::Isometry3d& tool() const { return d_.tool; }
  const std::vector<Capsule>& collision() const { return d_.collision; }
  const std::vector<ConvexShape>& collision_hulls() const {
    return d_.collision_hulls;
  }
  const std::string& collision_error() const { return d_.collision_error; }
  const DriveModel& drive() const { return d_.drive; }
  const Eigen::MatrixXd& motor_from_joint() const { return Nq_; }
  const std::vector<double>& torque_constants() const {
    return d_.torque_constants;
  }
  const std::optional<DynamicParameters>& parameters() const {
    return d_.parameters;
  }
  const RobotDescription& description() const { return d_; }

  /// Motion subspace of joint i in link frame i: [angular; linear at origin].
  const Vector6d& motion_subspace(int i) const { return S_[i]; }
  /// Row k of Nq divided by Nq(k,k): maps joint velocities to the velocity
  /// of motor k expressed on the joint side.
  const Eigen::MatrixXd& drive_directions() const { return U_; }
  /// The non-zero entries (joint, weight) of row k of drive_directions().
  const std::vector<std::pair<int, double>>& drive_direction_entries(
      int k) const {
    return U_entries_[k];
  }

  /// 10 n link parameters + the drive columns.
  int num_parameters() const {
    return 10 * num_joints() + num_joints() * d_.drive.num_per_joint();
  }
  /// Names like "Izz2", "fv1", in regressor column order.
  std::vector<std::string> ParameterNames() const;
  /// The parameter vector pi in regressor column order.
  Eigen::VectorXd ToVector(const DynamicParameters& p) const;
  /// Inverse of ToVector (drive kinds not in the model are zero).
  DynamicParameters FromVector(const Eigen::VectorXd& pi) const;
  /// Zero parameters of the right size.
  DynamicParameters ZeroParameters() const;

  /// Transform from link frame i to its parent frame at joint value q:
  /// x_parent = E x_i + r.
  Eigen::Isometry3d JointTransform(int i, double q) const;
  void JointTransform(int i,
                      double q,
                      Eigen::Matrix3d* E,
                      Eigen::Vector3d* r) const {
    const double qo = q + d_.joints[i].offset;
    double s = 0.0, c = 1.0;  // unused for a prismatic joint
    if (d_.joints[i].type == JointType::kRevolute) SinCos(qo, &s, &c);
    JointTransform(i, qo, c, s, E, r);
  }
  /// The same from qo = q + joint(i).offset and c, s = SinCos(qo), for a
  /// caller that evaluates a chain's sines in one vectorised loop (unused
  /// for a prismatic joint).
  void JointTransform(int i,
                      double qo,
                      double c,
                      double s,
                      Eigen::Matrix3d* E,
                      Eigen::Vector3d* r) const {
    const JointTransformCoefficients& k = X_[i];
    if (d_.joints[i].type == JointType::kRevolute) {
      *E = k.E0 + c * k.Ec + s * k.Es;
      *r = k.r0 + c * k.rc + s * k.rs;
    } else {
      *E = k.E0;
      *r = k.r0 + qo * k.rc;
    }
  }
  /// The coefficients JointTransform evaluates for joint i.
  const JointTransformCoefficients& transform_coefficients(int i) const {
    return X_[i];
  }

 private:
  // Finds payload_carrier_ and payload_frame_ from d_.payload_link.
  void ResolvePayloadLink();

  RobotDescription d_;
  std::vector<int> parent_;
  std::vector<std::vector<int>> support_;
  bool is_chain_ = true;
  int payload_carrier_ = 0;
  Eigen::Isometry3d payload_frame_ = Eigen::Isometry3d::Identity();
  std::string payload_frame_name_ = "flange";
  Eigen::Vector3d gravity_in_base_;
  Eigen::MatrixXd Nq_;
  Eigen::MatrixXd U_;
  std::vector<std::vector<std::pair<int, double>>> U_entries_;
  std::vector<Vector6d> S_;
  std::vector<JointTransformCoefficients> X_;
};

/// Names of the 10 inertial parameters of one link, in order.
const std::vector<std::string>& LinkParameterNames();

/// True when the link parameters are those of a real body: m >= 0 and the
/// pseudo-inertia positive semidefinite (implies triangle inequalities).
bool IsPhysicallyValid(const Eigen::Matrix<double, 10, 1>& link,
                       double tolerance = 1e-12);

/// Standard parameters of a body from its mass, centre of mass c (link
/// frame) and inertia about the centre of mass (link frame axes).
Eigen::Matrix<double, 10, 1> LinkParametersFromCom(
    double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_com);

/// The same body's parameters expressed in frame B, given them in frame A
/// and the pose X_AB of frame B in frame A.
Eigen::Matrix<double, 10, 1> LinkParametersInFrame(
    const Eigen::Matrix<double, 10, 1>& link_in_A,
    const Eigen::Isometry3d& X_AB);

/// 3x3 inertia about the link origin from the 10-vector.
Eigen::Matrix3d InertiaAboutOrigin(const Eigen::Matrix<double, 10, 1>& link);

/// The pseudo-inertia J = [Sigma h; h^T m], Sigma = tr(I)/2 1 - I, of the
/// link (Wensing et al. 2017): linear in the 10-vector, PSD for real bodies.
Eigen::Matrix4d PseudoInertia(const Eigen::Matrix<double, 10, 1>& link);

}  // namespace ident
