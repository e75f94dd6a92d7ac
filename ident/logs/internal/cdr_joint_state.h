#pragma once

// sensor_msgs/msg/JointState in ROS 2's serialization (CDR, the
// encapsulation rosbag2 stores): std_msgs/Header (stamp: int32 sec,
// uint32 nanosec; string frame_id), string[] name, float64[] position,
// velocity, effort; little- or big-endian by its 4-byte header.
#include <cstdint>
#include <string>
#include <vector>

namespace ident {
namespace internal {

struct JointStateMessage {
  std::int64_t stamp = 0;  // header stamp [ns]
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

/// @throws InputError "<where>: byte N: expected ..., got ..." for a
/// message cut short, an encapsulation other than CDR, or a count larger
/// than the bytes left.
JointStateMessage DecodeJointState(const std::string& cdr,
                                   const std::string& where);

/// The same message serialized (CDR little-endian), for tests and tools
/// that write bags.
std::string EncodeJointState(const JointStateMessage& message);

}  // namespace internal
}  // namespace ident
