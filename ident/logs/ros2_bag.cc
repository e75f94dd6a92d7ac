#include "ident/logs/ros2_bag.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "ident/logs/internal/mcap_file.h"
#include "ident/logs/internal/sqlite_bag_file.h"
#include "ident/support/error.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

std::string StorageOf(const fs::path& file) {
  const std::string ext = file.extension().string();
  return ext == ".db3" ? "sqlite3" : ext == ".mcap" ? "mcap" : "";
}

// The index a split file's name ends with (run_12.mcap: 12), -1 if none.
long long SplitIndex(const fs::path& file) {
  const std::string stem = file.stem().string();
  size_t digits = stem.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(stem[digits - 1]))) {
    --digits;
  }
  if (digits == stem.size() || stem.size() - digits > 15) return -1;
  return std::stoll(stem.substr(digits));
}

void ReadFile(const std::string& storage, const std::string& file,
              std::map<int, internal::BagTopicInfo>* topics,
              const internal::BagMessageVisitor& visit) {
  if (storage == "mcap") {
    internal::ReadMcapFile(file, topics, visit);
  } else {
    internal::ReadSqliteBagFile(file, topics, visit);
  }
}

}  // namespace

bool IsRos2Bag(const std::string& path) {
  std::error_code error;
  return fs::is_directory(path, error) || !StorageOf(path).empty();
}

Ros2Bag::Ros2Bag(const std::string& path) : path_(path) {
  std::error_code error;
  if (!fs::is_directory(path, error)) {
    storage_ = StorageOf(path);
    IDENT_THROW_UNLESS(!storage_.empty(), path,
                       ": expected a bag folder, a .db3 or a .mcap file");
    files_ = {path};
    return;
  }
  const fs::path folder(path);
  const fs::path metadata = folder / "metadata.yaml";
  if (fs::exists(metadata, error)) {
    YAML::Node info;
    try {
      info = YAML::LoadFile(metadata.string())["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      internal::ThrowInputError(metadata.string() +
                                ": expected rosbag2's metadata, got " + e.msg);
    }
    IDENT_THROW_UNLESS(info && info["relative_file_paths"] &&
                           info["relative_file_paths"].IsSequence(),
                       metadata.string(),
                       ": rosbag2_bagfile_information.relative_file_paths: "
                       "expected the list of the bag's files, got none");
    for (const YAML::Node& file : info["relative_file_paths"]) {
      const fs::path full = folder / file.as<std::string>();
      IDENT_THROW_UNLESS(fs::is_regular_file(full, error), metadata.string(),
                         ": relative_file_paths: expected ", full.string(),
                         ", got no such file (a split bag with a file "
                         "missing)");
      files_.push_back(full.string());
    }
  } else {
    // No metadata (lost, or a recording cut short): the storage files by
    // the index their names end with.
    std::vector<std::pair<long long, std::string>> found;
    for (const auto& entry : fs::directory_iterator(folder, error)) {
      if (!entry.is_regular_file(error) || StorageOf(entry.path()).empty()) {
        continue;
      }
      found.emplace_back(SplitIndex(entry.path()), entry.path().string());
    }
    std::sort(found.begin(), found.end());
    for (size_t k = 0; k < found.size(); ++k) {
      IDENT_THROW_UNLESS(
          found.size() == 1 ||
              (found[k].first >= 0 && found[k].first == found[0].first + long(k)),
          path, ": expected split files numbered without a gap (", "run_0, "
          "run_1, ...) when there is no metadata.yaml, got ",
          fs::path(found[k].second).filename().string(),
          k > 0 ? " after " + fs::path(found[k - 1].second).filename().string()
                : std::string(" first"));
      files_.push_back(found[k].second);
    }
  }
  IDENT_THROW_UNLESS(!files_.empty(), path,
                     ": expected a log file, or a ROS 2 bag folder "
                     "(metadata.yaml, .db3 or .mcap files), got a folder with "
                     "none of them");
  storage_ = StorageOf(files_.front());
  for (const std::string& file : files_) {
    IDENT_THROW_UNLESS(StorageOf(file) == storage_, path, ": expected one "
                       "storage format, got ", fs::path(files_.front())
                           .filename().string(), " and ",
                       fs::path(file).filename().string());
  }
}

std::vector<BagTopic> Ros2Bag::Topics() const {
  std::map<std::string, BagTopic> by_name;
  std::vector<std::string> order;
  for (const std::string& file : files_) {
    std::map<int, internal::BagTopicInfo> topics;
    ReadFile(storage_, file, &topics,
             [](const std::string&, std::int64_t, const std::string&) {
               return true;
             });
    for (const auto& [id, info] : topics) {
      auto [at, fresh] = by_name.try_emplace(info.name);
      if (fresh) {
        order.push_back(info.name);
        at->second.name = info.name;
        at->second.type = info.type;
        at->second.serialization_format = info.serialization_format;
      }
      at->second.message_count += info.message_count;
    }
  }
  std::vector<BagTopic> out;
  for (const std::string& name : order) out.push_back(by_name[name]);
  return out;
}

void Ros2Bag::ForEachMessage(
    const std::string& topic,
    const std::function<void(std::int64_t, const std::string&)>& visit)
    const {
  for (const std::string& file : files_) {
    std::map<int, internal::BagTopicInfo> topics;
    // MCAP keeps the order messages were written in, which need not be
    // their time order: sorted here, as SQLite's query sorts them.
    std::vector<std::pair<std::int64_t, std::string>> messages;
    ReadFile(storage_, file, &topics,
             [&](const std::string& name, std::int64_t time,
                 const std::string& data) {
               if (name == topic) messages.emplace_back(time, data);
               return true;
             });
    std::stable_sort(messages.begin(), messages.end(),
                     [](const auto& a, const auto& b) {
                       return a.first < b.first;
                     });
    for (const auto& [time, data] : messages) visit(time, data);
  }
}

}  // namespace ident
