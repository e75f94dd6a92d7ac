#pragma once
// ROS 2 bags (one storage per target, by the file's extension): a file
// either gives its topics and messages (each JointState one decoded or
// refused) and a log of the UArm II's joints, or is refused with an
// InputError.
#include "ident/logs/internal/cdr_joint_state.h"
#include "ident/logs/joint_state_log.h"
#include "ident/logs/ros2_bag.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

namespace ident::fuzz {

inline void ReadBag(const std::uint8_t* data, std::size_t size,
                    const char* extension) {
  const std::string path = WriteInput(data, size, extension);
  static const RobotModel model =
      LoadRobotModel(std::string(IDENT_DATASETS_DIR) + "/uarm2/model.yaml");
  try {
    const Ros2Bag bag(path);
    for (const BagTopic& topic : bag.Topics()) {
      bag.ForEachMessage(topic.name, [&](std::int64_t, const std::string& m) {
        try {
          internal::DecodeJointState(m, path);
        } catch (const InputError&) {
        }
      });
    }
    ReadRos2BagLog(path, model, "");
  } catch (const InputError&) {
  }
}

}  // namespace ident::fuzz
