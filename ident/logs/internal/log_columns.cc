// The roles of a log's columns: the header read (or a headerless file's
// names taken from the format), each role's pattern matched against it,
// and every column either given a role or refused by name.
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ident/logs/internal/log_file.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace internal {
namespace {

// A pattern for log joint `joint`: {i0}, {i} its 0- and 1-based number,
// {name} its name (empty for a joint without one, past the model's).
std::string Substitute(const std::string& pattern, int joint,
                       const std::vector<std::string>& joint_names) {
  std::string out = pattern;
  const std::string name_key = "{name}";
  for (size_t at = out.find(name_key); at != std::string::npos;
       at = out.find(name_key)) {
    if (joint >= static_cast<int>(joint_names.size())) return "";
    out.replace(at, name_key.size(), joint_names[joint]);
  }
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
std::vector<std::string> JointColumnNames(
    const std::string& alternative, int n,
    const std::vector<std::string>& joint_names) {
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
  for (int i = 0; i < n; ++i) {
    names.push_back(Substitute(alternative, i, joint_names));
  }
  return names;
}

// Which joint a missing column is for: "15 joints" as before for a chain
// or a name-less joint, else "joint 9 of 15, 'right_s0'".
std::string MissingJoint(const LogReader::File& f, Role role, size_t i) {
  const size_t n = f.chosen.at(role).size();
  if (role == Role::kTime || i >= f.joint_names.size() ||
      f.joint_names[i].empty()) {
    return std::to_string(n) + " joints";
  }
  return "joint " + std::to_string(i + 1) + " of " + std::to_string(n) +
         ", '" + f.joint_names[i] + "'";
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
                            : JointColumnNames(alternative, count,
                                               f->joint_names);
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

}  // namespace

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
  f->joint_names = format.joint_order;
  if (f->joint_names.empty()) {
    for (const Joint& j : model.joints()) f->joint_names.push_back(j.name);
  }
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
    for (size_t i = 0; i < names.size(); ++i) {
      IDENT_THROW_UNLESS(FindColumn(f->names, names[i]) >= 0, path,
                         ":1: expected column '", names[i], "' (",
                         MissingJoint(*f, role, i), "), got none by that "
                         "name");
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
          IDENT_THROW_UNLESS(name != Substitute(alternative, i, {}),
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

bool HasAll(const LogReader::File& f, Role role) {
  const auto found = f.found.find(role);
  if (found == f.found.end() || found->second == 0) return false;
  const std::vector<std::string>& names = f.chosen.at(role);
  for (size_t i = 0; i < names.size(); ++i) {
    IDENT_THROW_UNLESS(FindColumn(f.names, names[i]) >= 0, f.path,
                       ":1: expected column '", names[i], "' (",
                       MissingJoint(f, role, i), "), got none by that name");
  }
  return true;
}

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

}  // namespace internal
}  // namespace ident
