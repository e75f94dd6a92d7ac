#include "ident/logs/internal/sqlite_bag_file.h"

#include <sqlite3.h>

#include <memory>

#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace internal {
namespace {

struct Closer {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};

std::string Text(sqlite3_stmt* s, int column) {
  const unsigned char* text = sqlite3_column_text(s, column);
  return text == nullptr ? "" : reinterpret_cast<const char*>(text);
}

}  // namespace

void ReadSqliteBagFile(const std::string& path,
                       std::map<int, BagTopicInfo>* topics,
                       const BagMessageVisitor& visit) {
  CheckInputFile(path);
  sqlite3* raw = nullptr;
  // Read only, and immutable: no journal or lock files beside the bag.
  std::string uri = "file:";
  for (const char c : path) {
    uri += c == '%' ? "%25" : c == '?' ? "%3f" : c == '#' ? "%23"
                                                          : std::string(1, c);
  }
  uri += "?immutable=1";
  const int opened = sqlite3_open_v2(
      uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  std::unique_ptr<sqlite3, Closer> db(raw);
  IDENT_THROW_UNLESS(opened == SQLITE_OK, path,
                     ": expected a rosbag2 SQLite file, got one SQLite "
                     "cannot open (", sqlite3_errstr(opened), ")");
  auto prepare = [&](const char* sql) {
    sqlite3_stmt* statement = nullptr;
    const int status =
        sqlite3_prepare_v2(db.get(), sql, -1, &statement, nullptr);
    std::unique_ptr<sqlite3_stmt, Closer> owned(statement);
    IDENT_THROW_UNLESS(status == SQLITE_OK, path,
                       ": expected rosbag2's tables topics(id, name, type, "
                       "serialization_format) and messages(topic_id, "
                       "timestamp, data), got: ", sqlite3_errmsg(db.get()));
    return owned;
  };
  {
    auto s = prepare(
        "SELECT id, name, type, serialization_format FROM topics");
    int status;
    while ((status = sqlite3_step(s.get())) == SQLITE_ROW) {
      BagTopicInfo& topic = (*topics)[sqlite3_column_int(s.get(), 0)];
      topic.name = Text(s.get(), 1);
      topic.type = Text(s.get(), 2);
      topic.serialization_format = Text(s.get(), 3);
    }
    IDENT_THROW_UNLESS(status == SQLITE_DONE, path, ": topics: expected "
                       "rows, got an error: ", sqlite3_errmsg(db.get()));
  }
  auto s = prepare(
      "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id");
  int status;
  while ((status = sqlite3_step(s.get())) == SQLITE_ROW) {
    const auto topic = topics->find(sqlite3_column_int(s.get(), 0));
    IDENT_THROW_UNLESS(topic != topics->end(), path,
                       ": messages: expected a topic_id of the topics "
                       "table, got ", sqlite3_column_int(s.get(), 0));
    ++topic->second.message_count;
    const void* blob = sqlite3_column_blob(s.get(), 2);
    const int size = sqlite3_column_bytes(s.get(), 2);
    const std::string data =
        blob == nullptr ? "" : std::string(static_cast<const char*>(blob), size);
    if (!visit(topic->second.name, sqlite3_column_int64(s.get(), 1), data)) {
      return;
    }
  }
  IDENT_THROW_UNLESS(status == SQLITE_DONE, path, ": messages: expected "
                     "rows, got an error: ", sqlite3_errmsg(db.get()));
}

}  // namespace internal
}  // namespace ident
