#include "ident/logs/joint_state_log.h"

#include <algorithm>
#include <map>

#include "ident/logs/internal/cdr_joint_state.h"
#include "ident/logs/ros2_bag.h"
#include "ident/support/error.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace {

constexpr char kJointState[] = "sensor_msgs/msg/JointState";

std::string ListOf(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return "[" + out + "]";
}

}  // namespace

JointLog ReadRos2BagLog(const std::string& path, const RobotModel& model,
                        const std::string& topic) {
  const Ros2Bag bag(path);
  const std::vector<BagTopic> topics = bag.Topics();
  std::string chosen = topic;
  if (chosen.empty()) {
    std::vector<std::string> states;
    for (const BagTopic& t : topics) {
      if (t.type == kJointState) states.push_back(t.name);
    }
    IDENT_THROW_UNLESS(states.size() == 1, path, ": expected one topic of "
                       "type ", kJointState, " (or --topic), got ",
                       states.size(), states.empty() ? "" : ": " + ListOf(states));
    chosen = states.front();
  } else {
    const auto found = std::find_if(topics.begin(), topics.end(),
                                    [&](const BagTopic& t) {
                                      return t.name == chosen;
                                    });
    std::vector<std::string> names;
    for (const BagTopic& t : topics) names.push_back(t.name);
    IDENT_THROW_UNLESS(found != topics.end(), path, ": --topic ", chosen,
                       ": expected a topic of the bag, got none by that name",
                       internal::NearestNames(chosen, names));
    IDENT_THROW_UNLESS(found->type == kJointState, path, ": --topic ", chosen,
                       ": expected type ", kJointState, ", got ", found->type);
  }
  const int n = model.num_joints();
  std::vector<std::int64_t> stamps, received;
  std::vector<double> q, qd, tau;  // row-major, n per message
  bool velocity = true, effort = true;
  std::int64_t index = 0;
  bag.ForEachMessage(chosen, [&](std::int64_t time, const std::string& data) {
    const std::string where =
        internal::StrCat(path, ": ", chosen, " message ", index++);
    const internal::JointStateMessage m =
        internal::DecodeJointState(data, where);
    std::vector<int> column(n, -1);
    int matched = 0;
    for (int j = 0; j < n; ++j) {
      const auto at = std::find(m.name.begin(), m.name.end(),
                                model.joint(j).name);
      if (at != m.name.end()) {
        column[j] = static_cast<int>(at - m.name.begin());
        ++matched;
      }
    }
    if (matched == 0) return;  // another publisher's joints
    for (int j = 0; j < n; ++j) {
      IDENT_THROW_UNLESS(column[j] >= 0, where, ": expected joint '",
                         model.joint(j).name, "' of the model among its "
                         "names, got ", ListOf(m.name));
    }
    IDENT_THROW_UNLESS(m.position.size() == m.name.size(), where,
                       ": expected a position per name (", m.name.size(),
                       "), got ", m.position.size());
    velocity &= m.velocity.size() == m.name.size();
    effort &= m.effort.size() == m.name.size();
    stamps.push_back(m.stamp);
    received.push_back(time);
    for (int j = 0; j < n; ++j) {
      q.push_back(m.position[column[j]]);
      qd.push_back(velocity ? m.velocity[column[j]] : 0.0);
      tau.push_back(effort ? m.effort[column[j]] : 0.0);
    }
  });
  const Eigen::Index rows = static_cast<Eigen::Index>(stamps.size());
  IDENT_THROW_UNLESS(rows > 0, path, ": ", chosen, ": expected messages "
                     "naming the model's joints ", [&] {
                       std::vector<std::string> names;
                       for (const Joint& j : model.joints()) names.push_back(j.name);
                       return ListOf(names);
                     }(), ", got none");
  // Header stamps are the samples' times; a driver that leaves them zero
  // leaves the bag's receive times.
  const bool stamped =
      std::any_of(stamps.begin(), stamps.end(), [](std::int64_t s) { return s != 0; });
  const std::vector<std::int64_t>& clock = stamped ? stamps : received;
  for (Eigen::Index k = 1; k < rows; ++k) {
    IDENT_THROW_UNLESS(clock[k] > clock[k - 1], path, ": ", chosen,
                       ": expected ", stamped ? "header stamps" : "receive times",
                       " increasing from message to message, got ", clock[k],
                       " ns after ", clock[k - 1], " ns (sample ", k, ")");
  }
  JointLog log;
  log.t.resize(rows);
  for (Eigen::Index k = 0; k < rows; ++k) {
    // Integer nanoseconds from the first: exact before the conversion.
    log.t(k) = static_cast<double>(clock[k] - clock[0]) * 1e-9;
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                 Eigen::RowMajor>;
  log.q = Eigen::Map<const RowMajor>(q.data(), rows, n);
  log.has_velocity = velocity;
  if (velocity) log.qd = Eigen::Map<const RowMajor>(qd.data(), rows, n);
  log.has_torque = effort;
  if (effort) log.tau = Eigen::Map<const RowMajor>(tau.data(), rows, n);
  return log;
}

}  // namespace ident
