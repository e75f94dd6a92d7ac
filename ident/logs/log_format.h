#pragma once

#include <string>
#include <vector>

namespace ident {

/// How a log CSV names and scales its columns.
///
/// A column pattern is one of:
/// - a name with "{i}" for the 1-based joint number, "{i0}" for the
///   0-based one or "{name}" for the joint's name ("q{i}", ROS-style
///   "field.position{i0}", "q_{name}");
/// - an explicit list of one name per joint, comma-separated ("a,b,c");
/// - alternatives separated by '|' ("q{i0}|q_{i0}"): the first one whose n
///   columns are all in the header is used.
/// A name "#k" is the 0-based column k, for files without a header row.
/// An empty pattern means the log has no such columns.
struct LogFormat {
  /// For a ROS 2 bag: the sensor_msgs/msg/JointState topic (empty: the
  /// bag's one topic of that type).
  std::string topic;
  /// Time column [s after scaling]; when the file has none, sample_period
  /// must be set. Integer time stamps (nanoseconds since an epoch) are read
  /// exactly and counted from the first row.
  std::string time_column = "t";
  double time_scale = 1.0;
  double sample_period = 0.0;
  /// By number, or by joint name (a tree's arms: q_left_s0, tau_right_w2).
  std::string position_pattern = "q{i}|q_{name}";
  std::string velocity_pattern = "qd{i}|qd_{name}";
  std::string acceleration_pattern = "qdd{i}|qdd_{name}";
  std::string torque_pattern = "tau{i}|tau_{name}";
  /// Motor currents [A after scaling] instead of torques: tau_motor = k_i i_i
  /// with torque_constants (else the model's), then through the
  /// transmission to the joint side. Set, it replaces torque_pattern.
  std::string current_pattern;
  std::vector<double> torque_constants;
  /// Multiply the values of each kind as read (units: e.g. 1e-3 for mN m).
  double position_scale = 1.0, velocity_scale = 1.0, acceleration_scale = 1.0,
         torque_scale = 1.0, current_scale = 1.0;
  /// The log's joints by name, in the order of its columns ({i} = 1 is the
  /// first); matched against the model's joint names. Or columns holding
  /// each log joint's name on every row (ROS "field.name{i0}").
  std::vector<std::string> joint_order;
  std::string joint_name_pattern;
  /// Names of the columns of a file without a header row (its first row
  /// then holds numbers); without them such a file is refused.
  std::vector<std::string> headerless_names;
  char delimiter = ',';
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

/// The names of the presets: "ur-rtde", "ros-joint-states", "franka".
const std::vector<std::string>& LogFormatPresetNames();

/// A named preset for `num_joints` joints, or the format described by a
/// YAML file (a name ending in .yaml or .yml), starting from `base` (the
/// options given on the command line).
/// @throws InputError for an unknown preset or a bad file.
LogFormat LoadLogFormat(const std::string& name_or_path,
                        int num_joints,
                        const LogFormat& base = {});

}  // namespace ident
