#include "ident/log_reader.h"

#include <Eigen/LU>
#include <charconv>
#include <cmath>
#include <map>

#include "ident/error.h"

namespace ident {
namespace {

enum class Role { kTime, kPosition, kVelocity, kAcceleration, kTorque, kSkip };

struct Column {
  Role role = Role::kSkip;
  int joint = 0;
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

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) {
    --e;
  }
  return std::string(s.substr(b, e - b));
}

// Splits one CSV line into fields (no quoting: logs are numbers).
void Split(const std::string& line, std::vector<std::string_view>* fields) {
  fields->clear();
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      fields->emplace_back(line.data() + start, i - start);
      start = i + 1;
    }
  }
}

bool ParseDouble(std::string_view text, double* value) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
    text.remove_prefix(1);
  }
  while (!text.empty() &&
         (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

// One open CSV: its header, the role of each column, the line counter.
struct LogReader::File {
  std::string path;
  std::ifstream in;
  std::vector<std::string> names;
  std::vector<Column> columns;
  long line = 0;  // last line read, 1-based
  std::string text;
  std::vector<std::string_view> fields;

  // Reads the next data line into fields; false at the end of the file.
  bool Next() {
    if (!std::getline(in, text)) return false;
    ++line;
    const bool truncated = in.eof();  // the last line lacks its newline
    if (Trim(text).empty()) {
      IDENT_THROW_UNLESS(truncated && in.peek() == EOF,
                         path,
                         ":",
                         line,
                         ": expected a row of ",
                         names.size(),
                         " numbers, got an empty line");
      return false;
    }
    Split(text, &fields);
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

  double Cell(size_t c) const {
    double value = 0.0;
    if (!ParseDouble(fields[c], &value)) {
      internal::ThrowInputError(internal::StrCat(path,
                                                 ":",
                                                 line,
                                                 ": column '",
                                                 names[c],
                                                 "': expected a number, got '",
                                                 Trim(fields[c]),
                                                 "'"));
    }
    if (!std::isfinite(value)) {
      internal::ThrowInputError(
          internal::StrCat(path,
                           ":",
                           line,
                           ": column '",
                           names[c],
                           "': expected a finite number, got '",
                           Trim(fields[c]),
                           "'"));
    }
    return value;
  }
};

namespace {

// Reads the header and assigns a role to every column.
std::unique_ptr<LogReader::File> OpenLog(const std::string& path,
                                         const RobotModel& model,
                                         const LogFormat& format,
                                         bool torques_only) {
  auto f = std::make_unique<LogReader::File>();
  f->path = path;
  f->in.open(path);
  IDENT_THROW_UNLESS(f->in.good(), path, ": cannot open the file");
  IDENT_THROW_UNLESS(std::getline(f->in, f->text) && !Trim(f->text).empty(),
                     path,
                     ":1: expected a header row of column names, got ",
                     "an empty file");
  f->line = 1;
  Split(f->text, &f->fields);
  int numeric = 0;
  for (const std::string_view field : f->fields) {
    f->names.push_back(Trim(field));
    double unused;
    numeric += ParseDouble(field, &unused);
  }
  IDENT_THROW_UNLESS(numeric < static_cast<int>(f->names.size()),
                     path,
                     ":1: expected a header row of column names, got a row "
                     "of numbers");

  const int n = model.num_joints();
  std::map<std::string, Column> expected;
  if (!torques_only && !format.time_column.empty()) {
    expected[format.time_column] = {Role::kTime, 0};
  }
  for (int i = 0; i < n; ++i) {
    if (!torques_only) {
      expected[Substitute(format.position_pattern, i)] = {Role::kPosition, i};
      expected[Substitute(format.velocity_pattern, i)] = {Role::kVelocity, i};
      expected[Substitute(format.acceleration_pattern, i)] = {
          Role::kAcceleration, i};
    }
    if (torques_only || format.torque_path.empty()) {
      expected[Substitute(format.torque_pattern, i)] = {Role::kTorque, i};
    }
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
    const auto it = expected.find(name);
    if (it != expected.end()) {
      f->columns.push_back(it->second);
      continue;
    }
    // A joint column past the model's joints names the mismatch.
    for (int i = n; i < n + 64; ++i) {
      for (const std::string* pattern : {&format.position_pattern,
                                         &format.velocity_pattern,
                                         &format.acceleration_pattern,
                                         &format.torque_pattern}) {
        IDENT_THROW_UNLESS(name != Substitute(*pattern, i),
                           path,
                           ":1: column '",
                           name,
                           "': expected ",
                           n,
                           " joints as in model '",
                           model.name(),
                           "', got a ",
                           "column for joint ",
                           i + 1);
      }
    }
    IDENT_THROW_UNLESS(
        format.ignore_unknown_columns,
        path,
        ":1: column '",
        name,
        "': expected a known column (",
        format.time_column.empty() ? "" : format.time_column + ", ",
        Substitute(format.position_pattern, 0),
        "..",
        Substitute(format.torque_pattern, n - 1),
        "), got an unknown one");
    f->columns.push_back({Role::kSkip, 0});
  }
  return f;
}

// Whether all n joints of a role are present; throws if only some are.
bool HasAll(const LogReader::File& f,
            Role role,
            int n,
            const std::string& pattern) {
  std::vector<bool> present(n, false);
  for (const Column& c : f.columns) {
    if (c.role == role) present[c.joint] = true;
  }
  int count = 0;
  for (bool p : present) count += p;
  if (count == 0) return false;
  for (int i = 0; i < n; ++i) {
    IDENT_THROW_UNLESS(present[i],
                       f.path,
                       ":1: expected column '",
                       Substitute(pattern, i),
                       "' (",
                       n,
                       " joints), got none by that name");
  }
  return true;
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
  IDENT_THROW_UNLESS(
      HasAll(*main_, Role::kPosition, n, format.position_pattern),
      path,
      ":1: expected position columns ",
      Substitute(format.position_pattern, 0),
      "..",
      Substitute(format.position_pattern, n - 1),
      ", got none");
  has_velocity_ = HasAll(*main_, Role::kVelocity, n, format.velocity_pattern);
  has_acceleration_ =
      HasAll(*main_, Role::kAcceleration, n, format.acceleration_pattern);
  for (const Column& c : main_->columns) has_time_ |= c.role == Role::kTime;
  IDENT_THROW_UNLESS(has_time_ || format.sample_period > 0.0,
                     path,
                     ":1: expected a time column '",
                     format.time_column,
                     "' or a sample period, got neither");
  if (format.torque_path.empty()) {
    has_torque_ = HasAll(*main_, Role::kTorque, n, format.torque_pattern);
  } else {
    torques_ = OpenLog(format.torque_path, model, format, true);
    IDENT_THROW_UNLESS(
        HasAll(*torques_, Role::kTorque, n, format.torque_pattern),
        format.torque_path,
        ":1: expected torque columns ",
        Substitute(format.torque_pattern, 0),
        "..",
        Substitute(format.torque_pattern, n - 1),
        ", got none");
    has_torque_ = true;
  }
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
    for (size_t c = 0; c < main_->columns.size(); ++c) {
      const Column& col = main_->columns[c];
      switch (col.role) {
        case Role::kTime:
          block->t(rows) = main_->Cell(c);
          break;
        case Role::kPosition:
          block->q(rows, col.joint) = main_->Cell(c);
          break;
        case Role::kVelocity:
          block->qd(rows, col.joint) = main_->Cell(c);
          break;
        case Role::kAcceleration:
          block->qdd(rows, col.joint) = main_->Cell(c);
          break;
        case Role::kTorque:
          block->tau(rows, col.joint) = main_->Cell(c);
          break;
        case Role::kSkip:
          break;
      }
    }
    if (torques_) {
      for (size_t c = 0; c < torques_->columns.size(); ++c) {
        const Column& col = torques_->columns[c];
        if (col.role == Role::kTorque) {
          block->tau(rows, col.joint) = torques_->Cell(c);
        }
      }
    }
    if (has_time_) {
      IDENT_THROW_UNLESS(samples_read_ == 0 || block->t(rows) > last_time_,
                         main_->path,
                         ":",
                         main_->line,
                         ": column '",
                         format_.time_column,
                         "': expected time to increase, got ",
                         block->t(rows),
                         " after ",
                         last_time_);
    } else {
      block->t(rows) = samples_read_ * format_.sample_period;
    }
    last_time_ = block->t(rows);
    ++samples_read_;
  }
  block->t.conservativeResize(rows);
  block->q.conservativeResize(rows, n);
  if (has_velocity_) block->qd.conservativeResize(rows, n);
  if (has_acceleration_) block->qdd.conservativeResize(rows, n);
  if (has_torque_) block->tau.conservativeResize(rows, n);
  ConvertToJointSide(block, rows);
  return rows;
}

void LogReader::ConvertToJointSide(JointLog* block, Eigen::Index rows) const {
  if (rows == 0) return;
  const int n = model_.num_joints();
  if (format_.degrees) {
    Eigen::RowVectorXd scale(n);
    for (int i = 0; i < n; ++i) {
      scale(i) =
          model_.joint(i).type == JointType::kRevolute ? M_PI / 180.0 : 1.0;
    }
    block->q.array().rowwise() *= scale.array();
    if (has_velocity_) block->qd.array().rowwise() *= scale.array();
    if (has_acceleration_) block->qdd.array().rowwise() *= scale.array();
  }
  if (format_.motor_side) {
    // Row vectors: q_joint^T = q_motor^T Nq^-T, tau_joint^T = tau_motor^T Nq.
    const Eigen::MatrixXd& Nq = model_.motor_from_joint();
    const Eigen::MatrixXd Nq_inv_T = Nq.inverse().transpose();
    block->q = block->q * Nq_inv_T;
    if (has_velocity_) block->qd = block->qd * Nq_inv_T;
    if (has_acceleration_) block->qdd = block->qdd * Nq_inv_T;
    if (has_torque_) block->tau = block->tau * Nq;
  }
  if (!format_.position_offsets.empty()) {
    block->q.rowwise() += Eigen::Map<const Eigen::RowVectorXd>(
        format_.position_offsets.data(), n);
  }
}

JointLog ReadJointLog(const std::string& path,
                      const RobotModel& model,
                      const LogFormat& format) {
  LogReader reader(path, model, format);
  JointLog all, block;
  constexpr Eigen::Index kBlock = 1 << 16;
  std::vector<JointLog> blocks;
  Eigen::Index total = 0;
  while (const Eigen::Index rows = reader.ReadBlock(kBlock, &block)) {
    total += rows;
    blocks.push_back(block);
  }
  const int n = model.num_joints();
  all.has_velocity = reader.has_velocity();
  all.has_acceleration = reader.has_acceleration();
  all.has_torque = reader.has_torque();
  all.t.resize(total);
  all.q.resize(total, n);
  all.qd.resize(all.has_velocity ? total : 0, n);
  all.qdd.resize(all.has_acceleration ? total : 0, n);
  all.tau.resize(all.has_torque ? total : 0, n);
  Eigen::Index at = 0;
  for (const JointLog& b : blocks) {
    const Eigen::Index rows = b.num_samples();
    all.t.segment(at, rows) = b.t;
    all.q.middleRows(at, rows) = b.q;
    if (all.has_velocity) all.qd.middleRows(at, rows) = b.qd;
    if (all.has_acceleration) all.qdd.middleRows(at, rows) = b.qdd;
    if (all.has_torque) all.tau.middleRows(at, rows) = b.tau;
    at += rows;
  }
  IDENT_THROW_UNLESS(total > 0,
                     path,
                     ": expected at least one data row, got ",
                     "only the header");
  return all;
}

}  // namespace ident
