#include "ident/logs/log_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <new>

#include "ident/logs/internal/log_file.h"
#include "ident/logs/joint_state_log.h"
#include "ident/logs/ros2_bag.h"
#include "ident/support/error.h"
#include "ident/support/internal/all_finite.h"
#include "ident/support/internal/huge_pages.h"

namespace ident {

using internal::Column;
using internal::HasAll;
using internal::ModelJointByName;
using internal::ModelJointNames;
using internal::OpenLog;
using internal::ParseInteger;
using internal::Role;

LogReader::LogReader(const std::string& path,
                     const RobotModel& model,
                     const LogFormat& format)
    : model_(model), format_(format) {
  const int n = model.num_joints();
  IDENT_THROW_UNLESS(format.position_offsets.empty() ||
                         static_cast<int>(format.position_offsets.size()) == n,
                     "--position-offsets: expected ",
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
                     "' or a sample period (--sample-period, or the format's "
                     "sample_period), got both (drop one)");
  IDENT_THROW_UNLESS(has_time_ || format.sample_period > 0.0,
                     path,
                     ":1: expected a time column '",
                     format.time_column,
                     "' or a sample period (--sample-period, or the format's "
                     "sample_period), got neither");
  // Constants given for a log of torques would be taken silently.
  IDENT_THROW_UNLESS(!format.current_pattern.empty() ||
                         format.torque_constants.empty(),
                     path,
                     ": --torque-constants: have no effect on a log of torques "
                     "(they convert current columns, which the format does "
                     "not name: --current-columns or a preset of currents)");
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
                       "--torque-constants: expected ",
                       n,
                       " values, got ",
                       k.size());
    for (double v : k) {
      IDENT_THROW_UNLESS(v > 0 && std::isfinite(v),
                         "--torque-constants: expected positive numbers ",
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
  if (IsRos2Bag(path)) return ReadRos2BagLog(path, model, format.topic);
  LogReader reader(path, model, format);
  JointLog all = reader.ReadAll();
  IDENT_THROW_UNLESS(all.num_samples() > 0,
                     path,
                     ": expected at least one data row, got ",
                     "only the header");
  return all;
}

}  // namespace ident
