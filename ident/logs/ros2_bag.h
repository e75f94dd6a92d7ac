#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ident {

/// A topic of a ROS 2 bag over all its files.
struct BagTopic {
  std::string name, type, serialization_format;
  std::int64_t message_count = 0;
};

/// Whether `path` names a ROS 2 bag: a folder, or a .db3 or .mcap file.
bool IsRos2Bag(const std::string& path);

/// A bag that `ros2 bag record` wrote: its folder, read in the order its
/// metadata.yaml lists the files (relative_file_paths), or without one
/// every .db3 or .mcap file in it in the order of the index their names
/// end with (run_0, run_1, ...); or one .db3 or .mcap file alone.
class Ros2Bag {
 public:
  /// @throws InputError naming the folder or file: no storage files, a
  /// file metadata.yaml lists that is missing, files of both storages.
  explicit Ros2Bag(const std::string& path);

  const std::string& path() const { return path_; }
  /// "sqlite3" or "mcap".
  const std::string& storage() const { return storage_; }
  const std::vector<std::string>& files() const { return files_; }

  /// Every topic with its message count, by reading the files.
  /// @throws InputError as the storage readers.
  std::vector<BagTopic> Topics() const;

  /// visit(receive time [ns], serialized message) for each message on
  /// `topic`, file by file, each file's messages in time order.
  /// @throws InputError as the storage readers.
  void ForEachMessage(
      const std::string& topic,
      const std::function<void(std::int64_t, const std::string&)>& visit)
      const;

 private:
  std::string path_, storage_;
  std::vector<std::string> files_;
};

}  // namespace ident
