#pragma once

#include <string>

#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// The sensor_msgs/msg/JointState messages of a ROS 2 bag (see Ros2Bag) on
/// `topic` (empty: the bag's one topic of that type) as a log of `model`'s
/// joints: each message's names matched to the model's joints, in any
/// order, extra names ignored; a message with none of them (another
/// publisher's, a gripper's) skipped. Time from the header stamps, counted
/// from the first message (the bag's receive times when every stamp is
/// zero); position as q, velocity as qd when every message has it, effort
/// as tau when every message has it.
/// @throws InputError naming the bag and the message: no such topic (with
/// the bag's), a topic of another type, a message that names some of the
/// model's joints but not all, arrays shorter than the names, no message.
JointLog ReadRos2BagLog(const std::string& path, const RobotModel& model,
                        const std::string& topic);

}  // namespace ident
