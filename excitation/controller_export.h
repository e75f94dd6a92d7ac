#pragma once

#include <string>
#include <vector>

#include "ident/logs/log_reader.h"

namespace ident {

/// The samples of a trajectory (row k at time k / rate) as the goal of a
/// control_msgs/action/FollowJointTrajectory action, in the YAML that
/// `ros2 action send_goal <controller>/follow_joint_trajectory
/// control_msgs/action/FollowJointTrajectory "$(cat FILE)"` takes: a
/// trajectory_msgs/JointTrajectory with the joint names, and per sample the
/// positions, velocities, accelerations (17 digits) and time_from_start
/// ({sec, nanosec}, exactly k / rate to the nanosecond).
/// @throws InputError for a name count that is not the joint count.
std::string FollowJointTrajectoryGoalYaml(
    const std::vector<std::string>& joint_names,
    const JointLog& samples,
    double rate);

struct UrScriptOptions {
  /// servoj's lookahead_time [s], in [0.03, 0.2], and gain, in [100, 2000]
  /// (the ranges URScript accepts).
  double lookahead_time = 0.1;
  double gain = 300.0;
  /// The movej to the first sample, at a speed safe from anywhere.
  double approach_speed = 0.25;         // [rad/s]
  double approach_acceleration = 0.5;   // [rad/s^2]
};

/// The samples as a URScript program for a UR arm (6 joints): a movej to
/// the first sample, then servoj through every sample with t = 1 / rate
/// (a multiple of the controller's 2 ms), then a stopj at the last, which
/// the trajectory reaches at rest.
/// @throws InputError for a count other than 6 joints, a rate whose period
/// is not a multiple of 2 ms, or options out of their ranges.
std::string UrScriptProgram(const JointLog& samples,
                            double rate,
                            const UrScriptOptions& options = {});

/// What UrScriptProgram refuses, checked before a trajectory exists (so
/// that a design is not run for a file that cannot be written).
/// @throws InputError as UrScriptProgram.
void CheckUrScriptExport(int num_joints, double rate,
                         const UrScriptOptions& options);

}  // namespace ident
