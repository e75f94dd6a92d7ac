// ROS 2 bags in mcap storage (see ros2_bag_fuzz.h).
#include "tests/fuzz/ros2_bag_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  ident::fuzz::ReadBag(data, size, ".mcap");
  return 0;
}
