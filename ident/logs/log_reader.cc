#include "ident/logs/log_reader.h"

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <new>

#include "ident/logs/internal/line_reader.h"
#include "ident/support/error.h"
#include "ident/support/internal/all_finite.h"
#include "ident/support/internal/huge_pages.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace {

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

std::string Substitute(const std::string& pattern, int joint) {
  std::string out = pattern;
  for (const auto& [key, value] :
       {std::pair<std::string, int>{"{i0}", joint},
        std::pair<std::string, int>{"{i}", joint + 1}}) {
    for (size_t at = out.find(key); at != std::string::npos;
         at = out.find(key)) {
      out.replace(at, key.size(), std::to_string(value));
    }
  }
  return out;
}

std::vector<std::string> SplitOn(const std::string& text, char separator) {
  std::vector<std::string> out;
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == separator) {
      out.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

// The column names of one alternative of a pattern for n joints: an
// explicit comma-separated list, or a name with {i}/{i0}.
std::vector<std::string> JointColumnNames(const std::string& alternative,
                                          int n) {
  if (alternative.find(',') != std::string::npos) {
    std::vector<std::string> names = SplitOn(alternative, ',');
    IDENT_THROW_UNLESS(static_cast<int>(names.size()) == n,
                       "log format: column list '",
                       alternative,
                       "': expected ",
                       n,
                       " names (one per joint), got ",
                       names.size());
    return names;
  }
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) names.push_back(Substitute(alternative, i));
  return names;
}

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) {
    --e;
  }
  return std::string(s.substr(b, e - b));
}

// A header name without RFC 4180 quotes ("a ""b""" -> a "b").
std::string Unquote(const std::string& name) {
  if (name.size() < 2 || name.front() != '"' || name.back() != '"') {
    return name;
  }
  std::string out;
  for (size_t i = 1; i + 1 < name.size(); ++i) {
    out.push_back(name[i]);
    if (name[i] == '"' && name[i + 1] == '"') ++i;
  }
  return out;
}

// Splits a header line, where names may be quoted (and hold delimiters).
std::vector<std::string> SplitHeader(const std::string& line, char delimiter) {
  std::vector<std::string> names;
  std::string current;
  bool quoted = false;
  for (size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || (!quoted && line[i] == delimiter)) {
      names.push_back(Unquote(Trim(current)));
      current.clear();
      continue;
    }
    if (line[i] == '"') quoted = !quoted;
    current.push_back(line[i]);
  }
  return names;
}

std::string_view TrimView(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
    text.remove_prefix(1);
  }
  while (!text.empty() &&
         (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

bool ParseDouble(std::string_view text, double* value) {
  text = TrimView(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

bool ParseInteger(std::string_view text, long long* value) {
  text = TrimView(text);
  if (text.empty()) return false;
  const auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

const char* RoleName(Role role) {
  switch (role) {
    case Role::kTime:
      return "time";
    case Role::kPosition:
      return "position";
    case Role::kVelocity:
      return "velocity";
    case Role::kAcceleration:
      return "acceleration";
    case Role::kTorque:
      return "torque";
    case Role::kCurrent:
      return "current";
    case Role::kJointName:
      return "joint name";
    case Role::kSkip:
      break;
  }
  return "unused";
}

}  // namespace

// One open CSV: its header, the role of each column, the line counter.
struct LogReader::File {
  std::string path;
  char delimiter = ',';
  std::vector<std::string> names;
  std::vector<Column> columns;
  // Per role, the column names of the pattern alternative in use (for
  // messages) and how many of them the header has.
  std::map<Role, std::vector<std::string>> chosen;
  std::map<Role, int> found;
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
    if (Trim(current).empty()) {
      const long blank = line;
      std::string_view rest;
      while (lines->Next(line + 1, &rest, &terminated)) {
        ++line;
        IDENT_THROW_UNLESS(Trim(rest).empty(),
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
                                               Trim(fields[c]),
                                               "'"));
  }

  double Cell(size_t c) const {
    double value = 0.0;
    if (c < parsed.size() && parsed[c]) {
      value = values[c];
    } else if (!ParseDouble(fields[c], &value)) {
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
        numeric[c] = plain && columns[c].role != Role::kSkip &&
                     columns[c].role != Role::kJointName;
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

namespace {

// Column c of the header matches `name` (or "#c").
int FindColumn(const std::vector<std::string>& names, const std::string& name) {
  if (name.size() > 1 && name[0] == '#' &&
      name.find_first_not_of("0123456789", 1) == std::string::npos &&
      name.size() < 10) {
    const int index = std::stoi(name.substr(1));
    return index < static_cast<int>(names.size()) ? index : -1;
  }
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// Assigns columns of the header to one role: the first alternative of the
// pattern whose columns are all there, else the one with the most.
void AssignRole(LogReader::File* f,
                Role role,
                const std::string& pattern,
                int count) {
  if (pattern.empty()) return;
  std::vector<std::string> best;
  int best_found = 0;
  for (const std::string& alternative : SplitOn(pattern, '|')) {
    const std::vector<std::string> names =
        role == Role::kTime ? std::vector<std::string>{alternative}
                            : JointColumnNames(alternative, count);
    int found = 0;
    for (const std::string& name : names) found += FindColumn(f->names, name) >= 0;
    if (best.empty() || found > best_found) {
      best = names;
      best_found = found;
    }
    if (found == static_cast<int>(names.size())) break;
  }
  f->chosen[role] = best;
  f->found[role] = best_found;
  for (size_t i = 0; i < best.size(); ++i) {
    const int c = FindColumn(f->names, best[i]);
    if (c < 0) continue;
    Column& column = f->columns[c];
    IDENT_THROW_UNLESS(column.role == Role::kSkip,
                       f->path,
                       ":1: column '",
                       f->names[c],
                       "': expected one use, got it as ",
                       RoleName(column.role),
                       " and as ",
                       RoleName(role));
    column = {role, static_cast<int>(i)};
  }
}

// Reads the header (or takes the format's names for a headerless file) and
// assigns a role to every column.
std::unique_ptr<LogReader::File> OpenLog(const std::string& path,
                                         const RobotModel& model,
                                         const LogFormat& format,
                                         bool torques_only) {
  CheckInputFile(path);
  auto f = std::make_unique<LogReader::File>();
  f->path = path;
  f->delimiter = format.delimiter;
  f->lines = std::make_unique<LineReader>(path, kMaxLogLineBytes);
  std::string_view first;
  bool terminated = true;
  const bool any = f->lines->Next(1, &first, &terminated);
  f->text = std::string(first);
  if (f->text.rfind("\xEF\xBB\xBF", 0) == 0) f->text.erase(0, 3);  // BOM
  IDENT_THROW_UNLESS(any && !Trim(f->text).empty(),
                     path,
                     ":1: expected a header row of column names, got ",
                     any ? "an empty line" : "an empty file");
  f->line = 1;
  const std::vector<std::string> header = SplitHeader(f->text, f->delimiter);
  int numeric = 0;
  for (const std::string& field : header) {
    double unused;
    numeric += ParseDouble(field, &unused);
  }
  if (numeric == static_cast<int>(header.size())) {
    IDENT_THROW_UNLESS(!format.headerless_names.empty(),
                       path,
                       ":1: expected a header row of column names, got a row "
                       "of numbers (a file without a header needs a log "
                       "format that names its columns)");
    IDENT_THROW_UNLESS(header.size() == format.headerless_names.size(),
                       path,
                       ":1: expected ",
                       format.headerless_names.size(),
                       " columns (the log format's names), got ",
                       header.size());
    f->names = format.headerless_names;
    f->pending = true;
  } else {
    f->names = header;
  }
  std::map<std::string, int> seen;
  for (size_t c = 0; c < f->names.size(); ++c) {
    const std::string& name = f->names[c];
    IDENT_THROW_UNLESS(seen.count(name) == 0,
                       path,
                       ":1: column '",
                       name,
                       "': expected unique column names, got it twice "
                       "(columns ",
                       seen[name] + 1,
                       " and ",
                       c + 1,
                       ")");
    seen[name] = static_cast<int>(c);
  }
  f->columns.assign(f->names.size(), Column{});

  const int n = model.num_joints();
  if (!torques_only) {
    AssignRole(f.get(), Role::kTime, format.time_column, 1);
    AssignRole(f.get(), Role::kPosition, format.position_pattern, n);
    AssignRole(f.get(), Role::kVelocity, format.velocity_pattern, n);
    AssignRole(f.get(), Role::kAcceleration, format.acceleration_pattern, n);
    AssignRole(f.get(), Role::kCurrent, format.current_pattern, n);
    AssignRole(f.get(), Role::kJointName, format.joint_name_pattern, n);
  }
  if (torques_only || (format.torque_path.empty() &&
                       format.current_pattern.empty())) {
    AssignRole(f.get(), Role::kTorque, format.torque_pattern, n);
  }
  // A role with only some of its columns names the first missing one,
  // before any unknown column (often the misspelt one) is reported.
  for (const auto& [role, names] : f->chosen) {
    if (f->found[role] == 0) continue;
    for (const std::string& name : names) {
      IDENT_THROW_UNLESS(FindColumn(f->names, name) >= 0,
                         path,
                         ":1: expected column '",
                         name,
                         "' (",
                         names.size(),
                         " joints), got none by that name");
    }
  }
  for (size_t c = 0; c < f->names.size(); ++c) {
    if (f->columns[c].role != Role::kSkip) continue;
    const std::string& name = f->names[c];
    // A joint column past the model's joints names the mismatch.
    for (const auto& [role, names] : f->chosen) {
      if (role == Role::kTime || names.empty()) continue;
      for (const std::string& alternative :
           SplitOn(role == Role::kPosition   ? format.position_pattern
                   : role == Role::kVelocity ? format.velocity_pattern
                   : role == Role::kAcceleration
                       ? format.acceleration_pattern
                   : role == Role::kTorque    ? format.torque_pattern
                   : role == Role::kCurrent   ? format.current_pattern
                                              : format.joint_name_pattern,
                   '|')) {
        if (alternative.find(',') != std::string::npos) continue;
        for (int i = n; i < n + 64; ++i) {
          IDENT_THROW_UNLESS(name != Substitute(alternative, i),
                             path,
                             ":1: column '",
                             name,
                             "': expected ",
                             n,
                             " joints as in model '",
                             model.name(),
                             "', got a column for joint ",
                             i + 1);
        }
      }
    }
    if (format.ignore_unknown_columns) continue;
    const auto first = [&](Role role) {
      const auto it = f->chosen.find(role);
      return it == f->chosen.end() || it->second.empty()
                 ? std::string()
                 : it->second.front();
    };
    const auto last = [&](Role role) {
      const auto it = f->chosen.find(role);
      return it == f->chosen.end() || it->second.empty()
                 ? std::string()
                 : it->second.back();
    };
    const Role tau_role =
        f->chosen.count(Role::kTorque) ? Role::kTorque : Role::kCurrent;
    const std::string time = first(Role::kTime);
    internal::ThrowInputError(internal::StrCat(
        path,
        ":1: column '",
        name,
        "': expected a known column (",
        time.empty() ? "" : time + ", ",
        torques_only ? first(Role::kTorque) : first(Role::kPosition),
        "..",
        last(tau_role),
        "), got an unknown one"));
  }
  return f;
}

// Whether all n joints of a role are present; throws if only some are.
bool HasAll(const LogReader::File& f, Role role) {
  const auto found = f.found.find(role);
  if (found == f.found.end() || found->second == 0) return false;
  const std::vector<std::string>& names = f.chosen.at(role);
  for (const std::string& name : names) {
    IDENT_THROW_UNLESS(FindColumn(f.names, name) >= 0,
                       f.path,
                       ":1: expected column '",
                       name,
                       "' (",
                       names.size(),
                       " joints), got none by that name");
  }
  return true;
}

// The index of each model joint name, for matching a log's joint names.
int ModelJointByName(const RobotModel& model, const std::string& name) {
  for (int i = 0; i < model.num_joints(); ++i) {
    if (model.joint(i).name == name) return i;
  }
  return -1;
}

std::string ModelJointNames(const RobotModel& model) {
  std::string list;
  for (const Joint& j : model.joints()) list += (list.empty() ? "" : ", ") + j.name;
  return list;
}

}  // namespace

LogReader::LogReader(const std::string& path,
                     const RobotModel& model,
                     const LogFormat& format)
    : model_(model), format_(format) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(format.position_offsets.empty() ||
                         static_cast<int>(format.position_offsets.size()) == n,
                     "position offsets: expected ",
                     n,
                     " values, got ",
                     format.position_offsets.size());
  main_ = OpenLog(path, model, format, false);
  IDENT_THROW_UNLESS(HasAll(*main_, Role::kPosition),
                     path,
                     ":1: expected position columns ",
                     main_->chosen.count(Role::kPosition)
                         ? main_->chosen[Role::kPosition].front() + ".." +
                               main_->chosen[Role::kPosition].back()
                         : std::string("(none in the log format)"),
                     ", got none");
  has_velocity_ = HasAll(*main_, Role::kVelocity);
  has_acceleration_ = HasAll(*main_, Role::kAcceleration);
  has_time_ = HasAll(*main_, Role::kTime);
  IDENT_THROW_UNLESS(!(has_time_ && format.sample_period > 0.0),
                     path,
                     ":1: expected a time column '",
                     main_->chosen[Role::kTime].front(),
                     "' or a sample period, got both (drop the sample period "
                     "or the column)");
  IDENT_THROW_UNLESS(has_time_ || format.sample_period > 0.0,
                     path,
                     ":1: expected a time column '",
                     format.time_column,
                     "' or a sample period, got neither");
  if (!format.current_pattern.empty()) {
    IDENT_THROW_UNLESS(HasAll(*main_, Role::kCurrent),
                       path,
                       ":1: expected current columns ",
                       main_->chosen[Role::kCurrent].front(),
                       "..",
                       main_->chosen[Role::kCurrent].back(),
                       ", got none");
    const std::vector<double>& k = format.torque_constants.empty()
                                       ? model.torque_constants()
                                       : format.torque_constants;
    IDENT_THROW_UNLESS(!k.empty(),
                       path,
                       ": the log gives currents: expected torque constants ",
                       "(--torque-constants, the log format's or the model's "
                       "torque_constants), got none");
    IDENT_THROW_UNLESS(static_cast<int>(k.size()) == n,
                       "torque constants: expected ",
                       n,
                       " values, got ",
                       k.size());
    for (double v : k) {
      IDENT_THROW_UNLESS(v > 0 && std::isfinite(v),
                         "torque constants: expected positive numbers ",
                         "[N m/A], got ",
                         v);
    }
    torque_constants_ = Eigen::Map<const Eigen::VectorXd>(k.data(), n);
    from_currents_ = has_torque_ = true;
  } else if (format.torque_path.empty()) {
    has_torque_ = HasAll(*main_, Role::kTorque);
  } else {
    torques_ = OpenLog(format.torque_path, model, format, true);
    IDENT_THROW_UNLESS(HasAll(*torques_, Role::kTorque),
                       format.torque_path,
                       ":1: expected torque columns ",
                       torques_->chosen[Role::kTorque].front(),
                       "..",
                       torques_->chosen[Role::kTorque].back(),
                       ", got none");
    has_torque_ = true;
  }
  // The model joint of each log joint: by name when the format orders the
  // joints, else the same.
  model_joint_.resize(n);
  for (int i = 0; i < n; ++i) model_joint_[i] = i;
  if (!format.joint_order.empty()) {
    IDENT_THROW_UNLESS(static_cast<int>(format.joint_order.size()) == n,
                       "joint order: expected ",
                       n,
                       " joint names, got ",
                       format.joint_order.size());
    std::vector<bool> used(n, false);
    for (int i = 0; i < n; ++i) {
      const int j = ModelJointByName(model, format.joint_order[i]);
      IDENT_THROW_UNLESS(j >= 0 && !used[j],
                         "joint order: joint ",
                         i + 1,
                         ": expected a ",
                         j >= 0 ? "different" : "",
                         " joint of model '",
                         model.name(),
                         "' (",
                         ModelJointNames(model),
                         "), got '",
                         format.joint_order[i],
                         "'");
      used[j] = true;
      model_joint_[i] = j;
    }
  }
  IDENT_THROW_UNLESS(format.joint_name_pattern.empty() ||
                         HasAll(*main_, Role::kJointName),
                     path,
                     ":1: expected joint name columns ",
                     format.joint_name_pattern,
                     ", got none");
}

LogReader::~LogReader() = default;

Eigen::Index LogReader::ReadBlock(Eigen::Index max_rows, JointLog* block) {
  const int n = model_.num_joints();
  block->t.resize(max_rows);
  block->q.resize(max_rows, n);
  block->qd.resize(has_velocity_ ? max_rows : 0, n);
  block->qdd.resize(has_acceleration_ ? max_rows : 0, n);
  block->tau.resize(has_torque_ ? max_rows : 0, n);
  block->has_velocity = has_velocity_;
  block->has_acceleration = has_acceleration_;
  block->has_torque = has_torque_;
  const Eigen::Index rows = ReadRows(0, max_rows, block);
  block->t.conservativeResize(rows);
  block->q.conservativeResize(rows, n);
  if (has_velocity_) block->qd.conservativeResize(rows, n);
  if (has_acceleration_) block->qdd.conservativeResize(rows, n);
  if (has_torque_) block->tau.conservativeResize(rows, n);
  return rows;
}

Eigen::Index LogReader::ReadRows(Eigen::Index first,
                                 Eigen::Index max_rows,
                                 JointLog* log) {
  Eigen::Index rows = 0;
  for (; rows < max_rows; ++rows) {
    if (!main_->Next()) {
      IDENT_THROW_UNLESS(!torques_ || !torques_->Next(),
                         torques_->path,
                         ":",
                         torques_->line,
                         ": expected as many rows as ",
                         main_->path,
                         " (",
                         samples_read_,
                         "), got more");
      break;
    }
    if (torques_) {
      IDENT_THROW_UNLESS(torques_->Next(),
                         torques_->path,
                         ": expected as many rows as ",
                         main_->path,
                         ", got only ",
                         samples_read_);
    }
    ReadRow(first + rows, log);
    ++samples_read_;
  }
  ConvertToJointSide(log, first, rows);
  // Scales, degrees and the transmission can overflow what was finite.
  // Checked a column at a time (contiguous), then row by row for the line
  // to name.
  const auto finite_rows = [&](const Eigen::MatrixXd& values) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      if (!internal::AllFinite(&values(first, c), rows)) return false;
    }
    return true;
  };
  if (rows > 0 && finite_rows(log->q) &&
      (!has_velocity_ || finite_rows(log->qd)) &&
      (!has_acceleration_ || finite_rows(log->qdd)) &&
      (!has_torque_ || finite_rows(log->tau))) {
    return rows;
  }
  for (Eigen::Index r = first; r < first + rows; ++r) {
    const bool finite =
        log->q.row(r).allFinite() &&
        (!has_velocity_ || log->qd.row(r).allFinite()) &&
        (!has_acceleration_ || log->qdd.row(r).allFinite()) &&
        (!has_torque_ || log->tau.row(r).allFinite());
    IDENT_THROW_UNLESS(finite,
                       main_->path,
                       ":",
                       main_->line - (first + rows - 1 - r),
                       ": expected values that stay finite after scaling and "
                       "conversion to the joint side, got an overflow");
  }
  return rows;
}

Eigen::Index LogReader::RowsLeftAtMost() const {
  const long lines = CountLines(main_->path);
  if (lines < 0) return -1;
  // The first data row is already read when the file has no header.
  const long left =
      std::max<long>(0, lines - main_->line + (main_->pending ? 1 : 0));
  // A row of c numbers takes at least 2c bytes: a file of blank or short
  // lines (bad input, refused at its first row) does not size arrays
  // beyond what its bytes could hold.
  std::error_code error;
  const auto bytes = std::filesystem::file_size(main_->path, error);
  if (error) return left;
  const auto columns = std::max<std::size_t>(1, main_->names.size());
  return std::min<long>(left, static_cast<long>(bytes / (2 * columns)) + 1);
}

void LogReader::ReadRow(Eigen::Index row, JointLog* block) {
  const LogFormat& f = format_;
  File& m = *main_;
  if (!f.joint_name_pattern.empty()) CheckJointNames();
  for (size_t c = 0; c < m.columns.size(); ++c) {
    const Column& col = m.columns[c];
    const int j = model_joint_[col.joint];
    switch (col.role) {
      case Role::kTime: {
        // Integer stamps (nanoseconds since an epoch) keep every digit by
        // being counted from the first one before scaling.
        long long stamp = 0;
        if (samples_read_ == 0) {
          integer_time_ = f.time_scale != 1.0 && ParseInteger(m.fields[c], &stamp);
          time_origin_ = integer_time_ ? stamp : 0;
        }
        if (integer_time_) {
          if (!ParseInteger(m.fields[c], &stamp)) m.BadCell(c, "an integer time stamp");
          block->t(row) = static_cast<double>(stamp - time_origin_) * f.time_scale;
        } else {
          block->t(row) = m.Cell(c) * f.time_scale;
        }
        break;
      }
      case Role::kPosition:
        block->q(row, j) = m.Cell(c) * f.position_scale;
        break;
      case Role::kVelocity:
        block->qd(row, j) = m.Cell(c) * f.velocity_scale;
        break;
      case Role::kAcceleration:
        block->qdd(row, j) = m.Cell(c) * f.acceleration_scale;
        break;
      case Role::kTorque:
        block->tau(row, j) = m.Cell(c) * f.torque_scale;
        break;
      case Role::kCurrent:
        block->tau(row, j) = m.Cell(c) * f.current_scale;
        break;
      case Role::kJointName:
      case Role::kSkip:
        break;
    }
  }
  if (torques_) {
    for (size_t c = 0; c < torques_->columns.size(); ++c) {
      const Column& col = torques_->columns[c];
      if (col.role == Role::kTorque) {
        block->tau(row, model_joint_[col.joint]) =
            torques_->Cell(c) * f.torque_scale;
      }
    }
  }
  if (has_time_) {
    IDENT_THROW_UNLESS(std::isfinite(block->t(row)),
                       m.path,
                       ":",
                       m.line,
                       ": column '",
                       m.chosen[Role::kTime].front(),
                       "': expected a finite time, got ",
                       block->t(row));
    IDENT_THROW_UNLESS(samples_read_ == 0 || block->t(row) > last_time_,
                       m.path,
                       ":",
                       m.line,
                       ": column '",
                       m.chosen[Role::kTime].front(),
                       "': expected time to increase, got ",
                       block->t(row),
                       " after ",
                       last_time_);
  } else {
    block->t(row) = static_cast<double>(samples_read_) * f.sample_period;
  }
  last_time_ = block->t(row);
}

// The log's joint names on this row: on the first, they fix the model
// joint of each column; later rows must repeat them.
void LogReader::CheckJointNames() {
  File& m = *main_;
  const int n = model_.num_joints();
  std::vector<std::string> names(n);
  std::vector<size_t> column_of(n);
  for (size_t c = 0; c < m.columns.size(); ++c) {
    if (m.columns[c].role != Role::kJointName) continue;
    names[m.columns[c].joint] = Unquote(Trim(m.fields[c]));
    column_of[m.columns[c].joint] = c;
  }
  if (joint_names_.empty()) {
    std::vector<bool> used(n, false);
    for (int i = 0; i < n; ++i) {
      const int j = ModelJointByName(model_, names[i]);
      if (j < 0 || used[j]) {
        m.BadCell(column_of[i],
                  (std::string(j < 0 ? "a joint of model '" : "a joint not yet named, of model '") +
                   model_.name() + "' (" + ModelJointNames(model_) + ")")
                      .c_str());
      }
      used[j] = true;
      model_joint_[i] = j;
    }
    joint_names_ = names;
    return;
  }
  for (int i = 0; i < n; ++i) {
    if (names[i] != joint_names_[i]) {
      m.BadCell(column_of[i],
                ("'" + joint_names_[i] + "' as on the first row (the joint "
                 "order must not change)").c_str());
    }
  }
}

void LogReader::ConvertToJointSide(JointLog* log,
                                   Eigen::Index first,
                                   Eigen::Index rows) const {
  if (rows == 0) return;
  const int n = model_.num_joints();
  // The rows read; no rows of a quantity the log lacks (its array is empty).
  auto part = [first, rows](Eigen::MatrixXd& x, bool has) {
    return has ? x.middleRows(first, rows) : x.middleRows(0, 0);
  };
  auto q = part(log->q, true);
  auto qd = part(log->qd, has_velocity_);
  auto qdd = part(log->qdd, has_acceleration_);
  auto tau = part(log->tau, has_torque_);
  if (format_.degrees) {
    Eigen::RowVectorXd scale(n);
    for (int i = 0; i < n; ++i) {
      scale(i) =
          model_.joint(i).type == JointType::kRevolute ? M_PI / 180.0 : 1.0;
    }
    q.array().rowwise() *= scale.array();
    if (has_velocity_) qd.array().rowwise() *= scale.array();
    if (has_acceleration_) qdd.array().rowwise() *= scale.array();
  }
  if (format_.motor_side) {
    // Row vectors: q_joint^T = q_motor^T Nq^-T, tau_joint^T = tau_motor^T Nq.
    const Eigen::MatrixXd& Nq = model_.motor_from_joint();
    const Eigen::MatrixXd Nq_inv_T = Nq.inverse().transpose();
    q = q * Nq_inv_T;
    if (has_velocity_) qd = qd * Nq_inv_T;
    if (has_acceleration_) qdd = qdd * Nq_inv_T;
    if (has_torque_ && !from_currents_) tau = tau * Nq;
  }
  if (from_currents_) {
    // tau_motor = k i, then to the joint side: tau = Nq^T tau_motor.
    tau = (tau.array().rowwise() * torque_constants_.transpose().array())
              .matrix() *
          model_.motor_from_joint();
  }
  if (!format_.position_offsets.empty()) {
    q.rowwise() += Eigen::Map<const Eigen::RowVectorXd>(
        format_.position_offsets.data(), n);
  }
}

JointLog LogReader::ReadAll(Eigen::Index capacity) {
  const int n = model_.num_joints();
  JointLog all;
  all.has_velocity = has_velocity_;
  all.has_acceleration = has_acceleration_;
  all.has_torque = has_torque_;
  // What the log lacks stays 0 x n, as ReadBlock leaves it.
  all.q.resize(0, n);
  all.qd.resize(0, n);
  all.qdd.resize(0, n);
  all.tau.resize(0, n);
  auto resize = [&all, n](Eigen::Index rows) {
    auto resize_one = [rows](auto* x, Eigen::Index cols) {
      x->conservativeResize(rows, cols);
      AdviseHugePages(x->data(), sizeof(double) * x->size());
    };
    resize_one(&all.t, 1);
    resize_one(&all.q, n);
    if (all.has_velocity) resize_one(&all.qd, n);
    if (all.has_acceleration) resize_one(&all.qdd, n);
    if (all.has_torque) resize_one(&all.tau, n);
  };
  if (capacity <= 0) capacity = RowsLeftAtMost();
  if (capacity <= 0) capacity = Eigen::Index{1} << 16;
  try {
    resize(capacity);
  } catch (const std::bad_alloc&) {
    // Counted but not allocatable up front: grow as the rows come.
    capacity = Eigen::Index{1} << 16;
    resize(capacity);
  }
  Eigen::Index total = 0;
  JointLog next;  // the row after a full capacity, if there is one
  for (;;) {
    total += ReadRows(total, capacity - total, &all);
    if (total < capacity || ReadBlock(1, &next) == 0) break;
    capacity *= 2;
    resize(capacity);
    all.t(total) = next.t(0);
    all.q.row(total) = next.q.row(0);
    if (all.has_velocity) all.qd.row(total) = next.qd.row(0);
    if (all.has_acceleration) all.qdd.row(total) = next.qdd.row(0);
    if (all.has_torque) all.tau.row(total) = next.tau.row(0);
    ++total;
  }
  if (total != capacity) resize(total);
  return all;
}

JointLog ReadJointLog(const std::string& path,
                      const RobotModel& model,
                      const LogFormat& format) {
  LogReader reader(path, model, format);
  JointLog all = reader.ReadAll();
  IDENT_THROW_UNLESS(all.num_samples() > 0,
                     path,
                     ": expected at least one data row, got ",
                     "only the header");
  return all;
}

}  // namespace ident
