#pragma once

#include <Eigen/Core>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "ident/robot_model.h"

namespace ident {

/// How a log CSV names and scales its columns. Column patterns carry "{i}"
/// for the 1-based joint number or "{i0}" for the 0-based one (ROS-style
/// "position_{i0}").
struct LogFormat {
  /// Time column [s]; when the file has none, sample_period must be set.
  std::string time_column = "t";
  double sample_period = 0.0;
  std::string position_pattern = "q{i}";
  std::string velocity_pattern = "qd{i}";
  std::string acceleration_pattern = "qdd{i}";
  std::string torque_pattern = "tau{i}";
  /// Torques in a second CSV with the same number of rows (e.g. the TX40's
  /// curr_data.csv); its columns follow torque_pattern.
  std::string torque_path;
  /// Angles (and their rates) in degrees: converted once, on reading.
  bool degrees = false;
  /// Positions (and rates) and torques are motor side: converted through the
  /// model's transmission, q = Nq^-1 q_motor and tau = Nq^T tau_motor.
  bool motor_side = false;
  /// Added to the joint positions after conversion (one per joint, or none).
  std::vector<double> position_offsets;
  /// Columns that match no pattern are an error unless this is set.
  bool ignore_unknown_columns = false;
};

/// Samples of a log, joint side, SI units; row k is sample k.
struct JointLog {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, qd, qdd, tau;
  bool has_velocity = false;
  bool has_acceleration = false;
  bool has_torque = false;
  Eigen::Index num_samples() const { return t.size(); }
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

  bool has_velocity() const { return has_velocity_; }
  bool has_acceleration() const { return has_acceleration_; }
  bool has_torque() const { return has_torque_; }

  /// One open CSV (defined in the .cc).
  struct File;

 private:
  void ConvertToJointSide(JointLog* block, Eigen::Index rows) const;

  const RobotModel& model_;
  LogFormat format_;
  std::unique_ptr<File> main_, torques_;
  bool has_velocity_ = false, has_acceleration_ = false, has_torque_ = false;
  bool has_time_ = false;
  double last_time_ = 0.0;
  Eigen::Index samples_read_ = 0;
};

/// Reads a whole log.
JointLog ReadJointLog(const std::string& path,
                      const RobotModel& model,
                      const LogFormat& format = {});

}  // namespace ident
