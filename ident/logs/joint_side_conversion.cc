// A log's rows turned to the model's joints: the joint each column holds
// (from a joint-name column, checked on every row), degrees to radians,
// motor side to joint side through the transmission, currents to torques
// through the torque constants, and the position offsets.
#include <Eigen/LU>
#include <cmath>
#include <string>
#include <vector>

#include "ident/logs/internal/log_file.h"
#include "ident/logs/log_reader.h"

namespace ident {

using internal::ModelJointByName;
using internal::ModelJointNames;
using internal::Role;
using internal::Trim;
using internal::Unquote;

// The log's joint names on this row: on the first, they fix the model
// joint of each column; later rows must repeat them.
void LogReader::CheckJointNames() {
  File& m = *main_;
  const int n = model_.num_joints();
  std::vector<std::string> names(n);
  std::vector<size_t> column_of(n);
  for (size_t c = 0; c < m.columns.size(); ++c) {
    if (m.columns[c].role != Role::kJointName) continue;
    names[m.columns[c].joint] = Unquote(Trim(m.fields[c]));
    column_of[m.columns[c].joint] = c;
  }
  if (joint_names_.empty()) {
    std::vector<bool> used(n, false);
    for (int i = 0; i < n; ++i) {
      const int j = ModelJointByName(model_, names[i]);
      if (j < 0 || used[j]) {
        m.BadCell(column_of[i],
                  (std::string(j < 0 ? "a joint of model '" : "a joint not yet named, of model '") +
                   model_.name() + "' (" + ModelJointNames(model_) + ")")
                      .c_str());
      }
      used[j] = true;
      model_joint_[i] = j;
    }
    joint_names_ = names;
    return;
  }
  for (int i = 0; i < n; ++i) {
    if (names[i] != joint_names_[i]) {
      m.BadCell(column_of[i],
                ("'" + joint_names_[i] + "' as on the first row (the joint "
                 "order must not change)").c_str());
    }
  }
}

void LogReader::ConvertToJointSide(JointLog* log,
                                   Eigen::Index first,
                                   Eigen::Index rows) const {
  if (rows == 0) return;
  const int n = model_.num_joints();
  // The rows read; no rows of a quantity the log lacks (its array is empty).
  auto part = [first, rows](Eigen::MatrixXd& x, bool has) {
    return has ? x.middleRows(first, rows) : x.middleRows(0, 0);
  };
  auto q = part(log->q, true);
  auto qd = part(log->qd, has_velocity_);
  auto qdd = part(log->qdd, has_acceleration_);
  auto tau = part(log->tau, has_torque_);
  if (format_.degrees) {
    Eigen::RowVectorXd scale(n);
    for (int i = 0; i < n; ++i) {
      scale(i) =
          model_.joint(i).type == JointType::kRevolute ? M_PI / 180.0 : 1.0;
    }
    q.array().rowwise() *= scale.array();
    if (has_velocity_) qd.array().rowwise() *= scale.array();
    if (has_acceleration_) qdd.array().rowwise() *= scale.array();
  }
  if (format_.motor_side) {
    // Row vectors: q_joint^T = q_motor^T Nq^-T, tau_joint^T = tau_motor^T Nq.
    const Eigen::MatrixXd& Nq = model_.motor_from_joint();
    const Eigen::MatrixXd Nq_inv_T = Nq.inverse().transpose();
    q = q * Nq_inv_T;
    if (has_velocity_) qd = qd * Nq_inv_T;
    if (has_acceleration_) qdd = qdd * Nq_inv_T;
    if (has_torque_ && !from_currents_) tau = tau * Nq;
  }
  if (from_currents_) {
    // tau_motor = k i, then to the joint side: tau = Nq^T tau_motor.
    tau = (tau.array().rowwise() * torque_constants_.transpose().array())
              .matrix() *
          model_.motor_from_joint();
  }
  if (!format_.position_offsets.empty()) {
    q.rowwise() += Eigen::Map<const Eigen::RowVectorXd>(
        format_.position_offsets.data(), n);
  }
}

}  // namespace ident
