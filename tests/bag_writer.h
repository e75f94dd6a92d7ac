#pragma once

// ROS 2 bags written as rosbag2 writes them, for tests: SQLite 3 (.db3)
// or MCAP (chunks uncompressed, zstd or lz4), split into files, with or
// without metadata.yaml.
#include <string>
#include <vector>

#include "ident/logs/internal/cdr_joint_state.h"

namespace ident::testing {

struct BagWriteOptions {
  std::string storage = "mcap";   // or "sqlite3"
  std::string compression;        // MCAP chunks: "", "zstd", "lz4"
  int files = 1;                  // split into this many
  bool metadata = true;           // write metadata.yaml
  int messages_per_chunk = 64;
  std::string topic = "/joint_states";
};

/// Writes `messages` (receive time = header stamp) into the folder `dir`
/// as NAME_0.ext, NAME_1.ext ... (NAME the folder's name); returns the
/// file paths.
std::vector<std::string> WriteJointStateBag(
    const std::string& dir,
    const std::vector<internal::JointStateMessage>& messages,
    const BagWriteOptions& options);

}  // namespace ident::testing
