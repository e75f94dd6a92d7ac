#pragma once

// One open log CSV as the reader's parts share it: the role of each column
// (log_columns.cc, from the header and the log format), its lines split
// into cells and the cells parsed (here and log_cells.cc).
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ident/logs/internal/line_reader.h"
#include "ident/logs/log_format.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"
#include "ident/support/error.h"

namespace ident {
namespace internal {

// A log line longer than this is refused before it is held: rows of a few
// hundred numbers are some kilobytes.
constexpr std::size_t kMaxLogLineBytes = 1u << 20;

enum class Role {
  kTime,
  kPosition,
  kVelocity,
  kAcceleration,
  kTorque,
  kCurrent,
  kJointName,
  kSkip
};

struct Column {
  Role role = Role::kSkip;
  int joint = 0;  // of the log (the {i} of the pattern), 0-based
};

// The text without blanks (and a CR) at its ends.
std::string Trim(std::string_view s);

// A number that is the whole cell (blanks and a leading '+' allowed).
bool ParseDouble(std::string_view text, double* value);

// An integer that is the whole cell (blanks allowed).
bool ParseInteger(std::string_view text, long long* value);

// "time", "position", ... for messages.
const char* RoleName(Role role);

// A header name without RFC 4180 quotes ("a ""b""" -> a "b").
std::string Unquote(const std::string& name);

}  // namespace internal

// One open CSV: its header, the role of each column, the line counter.
struct LogReader::File {
  std::string path;
  char delimiter = ',';
  std::vector<std::string> names;
  // The name of log joint i for "{name}" in a pattern: the format's
  // joint_order, else the model's joint names.
  std::vector<std::string> joint_names;
  std::vector<internal::Column> columns;
  // Per role, the column names of the pattern alternative in use (for
  // messages) and how many of them the header has.
  std::map<internal::Role, std::vector<std::string>> chosen;
  std::map<internal::Role, int> found;
  long line = 0;  // last line read, 1-based
  bool pending = false;  // text holds the first data row (no header)
  std::unique_ptr<LineReader> lines;
  std::string text;  // the header line
  std::vector<std::string_view> fields;  // views into the current line
  // Per column: whether it holds a number (not skipped, not a joint name),
  // and the number read while splitting, where that read the whole field.
  std::vector<char> numeric, parsed;
  std::vector<double> values;

  // Reads the next data line into fields; false at the end of the file.
  // Blank lines are allowed at the end only.
  bool Next() {
    std::string_view current;
    bool terminated = true;
    if (pending) {
      pending = false;
      current = text;
    } else {
      if (!lines->Next(line + 1, &current, &terminated)) return false;
      ++line;
    }
    if (internal::Trim(current).empty()) {
      const long blank = line;
      std::string_view rest;
      while (lines->Next(line + 1, &rest, &terminated)) {
        ++line;
        IDENT_THROW_UNLESS(internal::Trim(rest).empty(),
                           path,
                           ":",
                           blank,
                           ": expected a row of ",
                           names.size(),
                           " numbers, got an empty line");
      }
      return false;
    }
    const bool truncated = !terminated;  // the last line lacks its newline
    SplitAndParse(current);
    if (fields.size() != names.size()) {
      IDENT_THROW_UNLESS(!truncated,
                         path,
                         ":",
                         line,
                         ": truncated last line: expected ",
                         names.size(),
                         " columns, got ",
                         fields.size());
      internal::ThrowInputError(internal::StrCat(path,
                                                 ":",
                                                 line,
                                                 ": expected ",
                                                 names.size(),
                                                 " columns, got ",
                                                 fields.size()));
    }
    return true;
  }

  [[noreturn]] void BadCell(size_t c, const char* expected) const {
    internal::ThrowInputError(internal::StrCat(path,
                                               ":",
                                               line,
                                               ": column '",
                                               names[c],
                                               "': expected ",
                                               expected,
                                               ", got '",
                                               internal::Trim(fields[c]),
                                               "'"));
  }

  double Cell(size_t c) const {
    double value = 0.0;
    if (c < parsed.size() && parsed[c]) {
      value = values[c];
    } else if (!internal::ParseDouble(fields[c], &value)) {
      BadCell(c, "a number");
    }
    if (!std::isfinite(value)) BadCell(c, "a finite number");
    return value;
  }

  // The line split into fields at the delimiter and, in the same pass, the
  // number of each column that holds one: a field that from_chars reads to
  // its end is what ParseDouble would read (no blanks or '+' to trim), so
  // its value is kept and the field is not scanned twice. Any other field
  // is found with memchr and left to Cell, which parses it as before or
  // names it.
  void SplitAndParse(std::string_view line) {
    const size_t n = columns.size();
    if (numeric.size() != n) {
      // Only where the delimiter cannot be read as part of a number.
      const bool plain =
          delimiter != '\0' && std::strchr(",;|\t ", delimiter) != nullptr;
      numeric.resize(n);
      for (size_t c = 0; c < n; ++c) {
        numeric[c] = plain && columns[c].role != internal::Role::kSkip &&
                     columns[c].role != internal::Role::kJointName;
      }
      values.resize(n);
      parsed.resize(n);
    }
    fields.clear();
    const char* at = line.data();
    const char* const end = at + line.size();
    for (size_t c = 0;; ++c) {
      const char* field_end = nullptr;
      if (c < n && numeric[c]) {
        const auto [stop, error] = std::from_chars(at, end, values[c]);
        parsed[c] = error == std::errc() && (stop == end || *stop == delimiter);
        if (parsed[c]) field_end = stop;
      } else if (c < n) {
        parsed[c] = false;
      }
      if (field_end == nullptr) {
        const void* next = std::memchr(at, delimiter, end - at);
        field_end = next ? static_cast<const char*>(next) : end;
      }
      fields.emplace_back(at, field_end - at);
      if (field_end == end) return;
      at = field_end + 1;
    }
  }
};

namespace internal {

// Reads the header (or takes the format's names for a headerless file) and
// assigns a role to every column (log_columns.cc).
std::unique_ptr<LogReader::File> OpenLog(const std::string& path,
                                         const RobotModel& model,
                                         const LogFormat& format,
                                         bool torques_only);

// Whether all n joints of a role are present; throws if only some are.
bool HasAll(const LogReader::File& f, Role role);

// The model joint of that name, or -1.
int ModelJointByName(const RobotModel& model, const std::string& name);

// The model's joint names, comma-separated, for messages.
std::string ModelJointNames(const RobotModel& model);

}  // namespace internal
}  // namespace ident
