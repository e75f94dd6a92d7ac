// ROS 2 bags in mcap storage: a file either gives its topics and messages
// (each JointState one decoded or refused) and a log of the UArm II's
// joints, or is refused with an InputError.
#include "ident/logs/internal/cdr_joint_state.h"
#include "ident/logs/joint_state_log.h"
#include "ident/logs/ros2_bag.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".mcap");
  static const ident::RobotModel model = ident::LoadRobotModel(
      std::string(IDENT_DATASETS_DIR) + "/uarm2/model.yaml");
  try {
    const ident::Ros2Bag bag(path);
    for (const ident::BagTopic& topic : bag.Topics()) {
      bag.ForEachMessage(topic.name, [&](std::int64_t, const std::string& m) {
        try {
          ident::internal::DecodeJointState(m, path);
        } catch (const ident::InputError&) {
        }
      });
    }
    ident::ReadRos2BagLog(path, model, "");
  } catch (const ident::InputError&) {
  }
  return 0;
}
