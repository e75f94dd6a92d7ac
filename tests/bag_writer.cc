#include "tests/bag_writer.h"

#include <lz4frame.h>
#include <sqlite3.h>
#include <zstd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace ident::testing {
namespace {

constexpr char kType[] = "sensor_msgs/msg/JointState";

void Put(std::string* out, std::uint64_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) *out += static_cast<char>(v >> (8 * k));
}
void PutString(std::string* out, const std::string& s) {
  Put(out, s.size(), 4);
  *out += s;
}
std::string Record(std::uint8_t opcode, const std::string& content) {
  std::string out(1, static_cast<char>(opcode));
  Put(&out, content.size(), 8);
  return out + content;
}

std::string Compressed(const std::string& plain, const std::string& how) {
  if (how.empty()) return plain;
  if (how == "zstd") {
    std::string out(ZSTD_compressBound(plain.size()), '\0');
    out.resize(ZSTD_compress(out.data(), out.size(), plain.data(),
                             plain.size(), 3));
    return out;
  }
  std::string out(LZ4F_compressFrameBound(plain.size(), nullptr), '\0');
  out.resize(LZ4F_compressFrame(out.data(), out.size(), plain.data(),
                                plain.size(), nullptr));
  return out;
}

void WriteMcap(const std::string& path,
               const std::vector<internal::JointStateMessage>& messages,
               size_t begin, size_t end, const BagWriteOptions& o) {
  std::string file = "\x89MCAP0\r\n";
  std::string header;
  PutString(&header, "ros2");
  PutString(&header, "ident tests");
  file += Record(0x01, header);
  std::string schema;
  Put(&schema, 1, 2);
  PutString(&schema, kType);
  PutString(&schema, "ros2msg");
  PutString(&schema, "");
  file += Record(0x03, schema);
  std::string channel;
  Put(&channel, 1, 2);
  Put(&channel, 1, 2);
  PutString(&channel, o.topic);
  PutString(&channel, "cdr");
  Put(&channel, 0, 4);  // no metadata
  file += Record(0x04, channel);
  for (size_t first = begin; first < end; first += o.messages_per_chunk) {
    const size_t last = std::min(end, first + o.messages_per_chunk);
    std::string records;
    for (size_t k = first; k < last; ++k) {
      std::string message;
      Put(&message, 1, 2);
      Put(&message, k, 4);
      Put(&message, messages[k].stamp, 8);
      Put(&message, messages[k].stamp, 8);
      message += internal::EncodeJointState(messages[k]);
      records += Record(0x05, message);
    }
    const std::string stored = Compressed(records, o.compression);
    std::string chunk;
    Put(&chunk, messages[first].stamp, 8);
    Put(&chunk, messages[last - 1].stamp, 8);
    Put(&chunk, records.size(), 8);
    Put(&chunk, 0, 4);  // no CRC
    PutString(&chunk, o.compression);
    Put(&chunk, stored.size(), 8);
    chunk += stored;
    file += Record(0x06, chunk);
  }
  std::string data_end;
  Put(&data_end, 0, 4);
  file += Record(0x0F, data_end);
  std::string footer;
  Put(&footer, 0, 8);
  Put(&footer, 0, 8);
  Put(&footer, 0, 4);
  file += Record(0x02, footer);
  file += "\x89MCAP0\r\n";
  std::ofstream(path, std::ios::binary) << file;
}

void Check(int status, sqlite3* db) {
  if (status != SQLITE_OK && status != SQLITE_DONE) {
    throw std::runtime_error(sqlite3_errmsg(db));
  }
}

void WriteSqlite(const std::string& path,
                 const std::vector<internal::JointStateMessage>& messages,
                 size_t begin, size_t end, const BagWriteOptions& o) {
  std::filesystem::remove(path);
  sqlite3* db = nullptr;
  Check(sqlite3_open(path.c_str(), &db), db);
  Check(sqlite3_exec(db,
                     "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT "
                     "NOT NULL, type TEXT NOT NULL, serialization_format TEXT "
                     "NOT NULL, offered_qos_profiles TEXT NOT NULL);"
                     "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id "
                     "INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB "
                     "NOT NULL);BEGIN;",
                     nullptr, nullptr, nullptr),
        db);
  const std::string topic = "INSERT INTO topics VALUES(1, '" + o.topic +
                            "', '" + kType + "', 'cdr', '')";
  Check(sqlite3_exec(db, topic.c_str(), nullptr, nullptr, nullptr), db);
  sqlite3_stmt* insert = nullptr;
  Check(sqlite3_prepare_v2(db,
                           "INSERT INTO messages(topic_id, timestamp, data) "
                           "VALUES(1, ?, ?)",
                           -1, &insert, nullptr),
        db);
  for (size_t k = begin; k < end; ++k) {
    const std::string data = internal::EncodeJointState(messages[k]);
    sqlite3_bind_int64(insert, 1, messages[k].stamp);
    sqlite3_bind_blob(insert, 2, data.data(), static_cast<int>(data.size()),
                      SQLITE_TRANSIENT);
    Check(sqlite3_step(insert), db);
    sqlite3_reset(insert);
  }
  sqlite3_finalize(insert);
  Check(sqlite3_exec(db, "COMMIT;", nullptr, nullptr, nullptr), db);
  sqlite3_close(db);
}

}  // namespace

std::vector<std::string> WriteJointStateBag(
    const std::string& dir,
    const std::vector<internal::JointStateMessage>& messages,
    const BagWriteOptions& o) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const std::string name = fs::path(dir).filename().string();
  const std::string ext = o.storage == "mcap" ? ".mcap" : ".db3";
  std::vector<std::string> files;
  std::string list;
  for (int f = 0; f < o.files; ++f) {
    const size_t begin = messages.size() * f / o.files;
    const size_t end = messages.size() * (f + 1) / o.files;
    const std::string file = name + "_" + std::to_string(f) + ext;
    files.push_back((fs::path(dir) / file).string());
    if (o.storage == "mcap") {
      WriteMcap(files.back(), messages, begin, end, o);
    } else {
      WriteSqlite(files.back(), messages, begin, end, o);
    }
    list += "  - " + file + "\n";
  }
  if (o.metadata) {
    std::ofstream(fs::path(dir) / "metadata.yaml")
        << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: "
        << o.storage << "\n  relative_file_paths:\n" << list;
  }
  return files;
}

}  // namespace ident::testing
