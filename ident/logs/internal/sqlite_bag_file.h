#pragma once

// A rosbag2 SQLite 3 file (.db3): tables topics(id, name, type,
// serialization_format, ...) and messages(id, topic_id, timestamp, data).
#include <map>
#include <string>

#include "ident/logs/internal/bag_message.h"

namespace ident {
namespace internal {

/// Topics by id, and every message in time order.
/// @throws InputError naming the file for one SQLite cannot open or that
/// lacks rosbag2's tables.
void ReadSqliteBagFile(const std::string& path,
                       std::map<int, BagTopicInfo>* topics,
                       const BagMessageVisitor& visit);

}  // namespace internal
}  // namespace ident
