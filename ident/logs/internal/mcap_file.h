#pragma once

// An MCAP file (https://mcap.dev/spec) as rosbag2 writes it: records read
// in order from the data section, chunks decompressed (zstd, lz4 frames).
#include <map>
#include <string>
#include <vector>

#include "ident/logs/internal/bag_message.h"

namespace ident {
namespace internal {

/// Topics (channels with their schema's name as the type) and every
/// message, in file order.
/// @throws InputError "path: byte N: expected ..., got ..." for a file
/// that is not MCAP, a record cut short, a chunk that does not
/// decompress to its size or whose compression is unknown.
void ReadMcapFile(const std::string& path,
                  std::map<int, BagTopicInfo>* topics,
                  const BagMessageVisitor& visit);

}  // namespace internal
}  // namespace ident
