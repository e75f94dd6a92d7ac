#pragma once

#include <Eigen/Core>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "ident/logs/log_format.h"
#include "ident/model/robot_model.h"

namespace ident {

/// Samples of a log, joint side, SI units; row k is sample k.
struct JointLog {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, qd, qdd, tau;
  bool has_velocity = false;
  bool has_acceleration = false;
  bool has_torque = false;
  Eigen::Index num_samples() const { return t.size(); }

  /// A trajectory of `rows` samples of `joints` joints: t, q, qd and qdd
  /// zeroed, no torques.
  static JointLog Trajectory(Eigen::Index rows, Eigen::Index joints) {
    JointLog log;
    log.t.setZero(rows);
    log.q.setZero(rows, joints);
    log.qd.setZero(rows, joints);
    log.qdd.setZero(rows, joints);
    log.has_velocity = log.has_acceleration = true;
    return log;
  }
};

/// Reads a log CSV block by block, checking every cell, so that long logs
/// stream in bounded memory.
class LogReader {
 public:
  /// Opens the file(s) and checks the header(s).
  /// @throws InputError naming the file, the line and the column.
  LogReader(const std::string& path,
            const RobotModel& model,
            const LogFormat& format = {});
  ~LogReader();

  /// Reads up to max_rows samples into *block (resized); returns the number
  /// read, 0 at the end.
  /// @throws InputError on a bad cell, a short row, time not increasing...
  Eigen::Index ReadBlock(Eigen::Index max_rows, JointLog* block);

  /// Reads up to max_rows samples into rows [first, first + max_rows) of
  /// *log, whose arrays are at least that long (qd, qdd and tau as this
  /// reader has them); returns the number read, 0 at the end.
  /// @throws InputError as ReadBlock.
  Eigen::Index ReadRows(Eigen::Index first,
                        Eigen::Index max_rows,
                        JointLog* log);

  /// An upper bound on the samples left: the file's lines not read yet, or
  /// -1 when the input cannot be counted ahead (not a regular file).
  Eigen::Index RowsLeftAtMost() const;

  /// The samples left, read straight into arrays of `capacity` rows (0:
  /// RowsLeftAtMost), with no blocks joined afterwards: at 1M samples their
  /// copy into fresh memory cost as much as the parsing. The arrays double
  /// when full and more rows follow (a file that grew since it was
  /// counted), and are cut to the rows read (a copy, for blank lines at
  /// the end).
  /// @throws InputError as ReadBlock.
  JointLog ReadAll(Eigen::Index capacity = 0);

  bool has_velocity() const { return has_velocity_; }
  bool has_acceleration() const { return has_acceleration_; }
  bool has_torque() const { return has_torque_; }

  /// One open CSV (defined in the .cc).
  struct File;

 private:
  void ConvertToJointSide(JointLog* log,
                          Eigen::Index first,
                          Eigen::Index rows) const;
  void ReadRow(Eigen::Index row, JointLog* block);
  void CheckJointNames();

  // Model joint of each log joint (the {i} of the patterns).
  std::vector<int> model_joint_;
  // Torque per ampere per model joint, when the log gives currents.
  Eigen::VectorXd torque_constants_;

  const RobotModel& model_;
  LogFormat format_;
  std::unique_ptr<File> main_, torques_;
  bool has_velocity_ = false, has_acceleration_ = false, has_torque_ = false;
  bool has_time_ = false;
  bool from_currents_ = false;
  double last_time_ = 0.0;
  long long time_origin_ = 0;  // first integer time stamp
  bool integer_time_ = false;
  std::vector<std::string> joint_names_;  // of the first row (ROS logs)
  Eigen::Index samples_read_ = 0;
};

/// Reads a whole log: a CSV, or a ROS 2 bag (IsRos2Bag: its JointState
/// topic, format.topic, through ReadRos2BagLog).
JointLog ReadJointLog(const std::string& path,
                      const RobotModel& model,
                      const LogFormat& format = {});

}  // namespace ident
