#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "excitation/excitation_design.h"
#include "excitation/fourier_trajectory.h"
#include "excitation/self_collision.h"
#include "excitation/trajectory_quality.h"
#include "ident/estimation/base_parameters.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"
#include "ident/support/error.h"

namespace ident {

/// What `excite` is asked for: a design (or a random feasible trajectory)
/// sampled at a controller rate.
struct ExcitationRequest {
  ExcitationOptions design;  // harmonics, period, seed, start, criterion...
  double rate = 100.0;       // of the exported samples [Hz]
  bool random = false;       // random and feasible instead of optimised
  /// When given, the CSV starts and ends there: quintic moves from home to
  /// the trajectory's start and back are added around it.
  Eigen::VectorXd home;
  /// Where the floor came from, for the JSON ("" when there is none).
  std::string floor_source;
};

/// A designed trajectory, its samples at the rate, and the JSON `excite`
/// writes beside the CSV (coefficients, margins on a 10x denser grid,
/// quality).
struct ExcitationRun {
  FourierTrajectory trajectory;
  JointLog samples;
  LimitMargins margins;  // on the dense grid
  WorkspaceMargins workspace_margins;  // self_collision: the true shapes'
  /// Per body pair kept apart (then those always touching), the smallest
  /// distance on the dense grid between capsules and between the true
  /// shapes (mesh hulls).
  std::vector<PairDistanceOverTrajectory> pair_distances;
  /// The links of the self-collision margin (of workspace_margins).
  std::pair<std::string, std::string> closest_links;
  double torque_margin = 0.0;  // N m; +inf when torques are not limited
  /// Set when the period was rounded to a whole number of samples at the
  /// rate (so that the last row is at rest): what was asked and what is.
  std::string period_note;
  nlohmann::json json;
};

/// No design ended inside the limits: the message names what the closest
/// restart still breaks, `json` is what its run would have written (with
/// "feasible": false), for a closer look.
class InfeasibleExcitationRun : public InputError {
 public:
  InfeasibleExcitationRun(const std::string& message, nlohmann::json json)
      : InputError(message), json(std::move(json)) {}
  nlohmann::json json;
};

/// Checks the request (finite period and rate, at most 1e7 samples per
/// period, the highest harmonic below the samples' Nyquist frequency,
/// enough samples for the base parameters), designs, checks the limits on
/// the dense grid and that the samples determine every base parameter.
/// `model_label` and `output_label` name the model and the output in
/// errors.
/// @throws InfeasibleExcitationRun when no design ends inside the limits;
/// InputError with the other messages of `excite`.
ExcitationRun RunExcitation(const RobotModel& model,
                            const BaseParameters& base,
                            const ExcitationRequest& request,
                            const std::string& model_label,
                            const std::string& output_label,
                            const ExcitationProgress& progress = {});

/// "q .., qd .., qdd ..[, floor .. m][, box .. m][, tau .. N m]": the dense
/// grid's margins of the limits the run kept.
std::string MarginsText(const ExcitationRun& run,
                        const ExcitationOptions& design);

/// The quality as `excite --evaluate` prints it (non-finite as null).
nlohmann::json QualityJson(const TrajectoryQuality& quality);

/// Refuses samples that leave base parameters undetermined, naming them
/// as `identify` does.
/// @throws InputError "WHAT: the trajectory does not excite the robot
/// enough to determine K base parameters (N samples): ...".
void RefuseUndetermined(const std::string& what,
                        const BaseParameters& base,
                        const TrajectoryQuality& quality);

}  // namespace ident
