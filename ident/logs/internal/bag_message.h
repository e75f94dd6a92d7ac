#pragma once

// One message of a ROS 2 bag, as the storage files give it.
#include <cstdint>
#include <functional>
#include <string>

namespace ident {
namespace internal {

struct BagTopicInfo {
  std::string name, type, serialization_format;
  std::int64_t message_count = 0;
};

/// visit(topic, receive time [ns], serialized message), in the file's
/// order; returns false to stop.
using BagMessageVisitor = std::function<bool(
    const std::string& topic, std::int64_t time, const std::string& data)>;

}  // namespace internal
}  // namespace ident
