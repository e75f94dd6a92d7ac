// A serialized sensor_msgs/msg/JointState: decoded, and the decoding
// encoded back to the same message, or refused with an InputError.
#include <cstdlib>

#include "ident/logs/internal/cdr_joint_state.h"
#include "ident/support/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const ident::internal::JointStateMessage m =
        ident::internal::DecodeJointState(bytes, "fuzz");
    const ident::internal::JointStateMessage back =
        ident::internal::DecodeJointState(
            ident::internal::EncodeJointState(m), "fuzz");
    if (back.name != m.name || back.stamp != m.stamp ||
        back.position.size() != m.position.size() ||
        back.velocity.size() != m.velocity.size() ||
        back.effort.size() != m.effort.size()) {
      std::abort();  // what is read is not what is written
    }
  } catch (const ident::InputError&) {
  }
  return 0;
}
