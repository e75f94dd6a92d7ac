#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tasks/model_choice.h"
#include <vector>

#include "excitation/excitation_design.h"
#include "ident/logs/log_reader.h"
#include "tasks/identify_task.h"

namespace ident {

/// Everything `excite` is asked, one field per option of the CLI (its name
/// in snake_case, its default).
struct ExciteTaskOptions {
  std::string model;     // YAML or URDF
  ModelChoice chain;  // --root, --tip, --hold, --package-path
  std::string output;    // trajectory CSV (JSON beside it); "": none written
  std::string evaluate;  // score this trajectory (CSV or coefficients JSON)
  int harmonics = 5;
  double period = 5.0;  // [s]
  double rate = 100.0;  // of the CSV [Hz]
  std::vector<double> start, home;
  std::uint32_t seed = 1;
  bool random = false;
  std::string criterion = "cond";  // or logdet
  /// --grid, --restarts, --iterations, --workspace-from-link, --clearance,
  /// --torque-margin.
  ExcitationOptions design;
  double floor = std::numeric_limits<double>::quiet_NaN();  // NaN: none
  std::vector<double> box;  // xmin, ymin, zmin, xmax, ymax, zmax
  bool self_collision = false;
  /// Link pairs self-collision leaves out, besides the model YAML's
  /// collision_exclude: "link1,link2" each (--allow-pair), and those a
  /// MoveIt SRDF disables (--srdf).
  std::vector<std::string> allow_pair;
  std::string srdf;  // "": the robot's SRDF found beside its URDF, if any
  bool no_srdf = false;  // --no-srdf: not even that one
  /// A model from a URDF gets a floor at its mounting plane by default;
  /// this lifts it.
  bool no_floor = false;
  double link_distance = 0.0;
  bool html = false;
  /// Files for a controller beside the CSV (--export, repeatable): "ros2"
  /// (TRAJ.ros2.yaml, a FollowJointTrajectory goal), "urscript"
  /// (TRAJ.script); "csv" is the CSV itself, always written at --rate.
  std::vector<std::string> exports;
  double lookahead_time = 0.1;  // servoj's, for urscript [s]
  double servo_gain = 300.0;    // servoj's, for urscript
  bool ignore_torque_limits = false;
  /// MoveIt's scaling factors [kSmallestLimitScale, 1] on every joint's
  /// velocity and acceleration limits.
  static constexpr double kSmallestLimitScale = 1e-6;
  double velocity_scale = 1.0;
  double acceleration_scale = 1.0;
  std::set<std::string> given;  // the options given, by their CLI names

  bool Given(const std::string& name) const { return given.count(name) > 0; }
};

/// What a run of excite gives.
struct ExciteTaskResult {
  /// The coefficients JSON written beside the CSV, or for --evaluate the
  /// trajectory's quality.
  nlohmann::json json;
  JointLog samples;  // the CSV's rows (design only)
  std::vector<std::string> written;  // the files written
  std::string margins;  // "q .., qd .., ..." on the dense grid (design)
};

/// Designs (or draws at random) an excitation trajectory, checks it on the
/// dense grid and writes the CSV, its JSON and the preview as one commit;
/// or, with `evaluate`, scores an existing trajectory. `progress` gets the
/// optimiser's iterations and the notes (rounded period, capsules that
/// always touch).
/// @throws InputError with the messages of `excite`.
ExciteTaskResult RunExciteTask(const ExciteTaskOptions& options,
                               const TaskProgress& progress = {});

/// The same for a model already loaded (options.model then only names it).
ExciteTaskResult RunExciteTask(const ExciteTaskOptions& options,
                               const RobotModel& model,
                               const TaskProgress& progress = {});

}  // namespace ident
