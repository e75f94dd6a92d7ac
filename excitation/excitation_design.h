#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include "excitation/fourier_trajectory.h"
#include "excitation/workspace_limits.h"
#include "ident/dynamics/dynamics.h"
#include "ident/model/robot_model.h"
#include "ident/support/error.h"

namespace ident {

enum class ExcitationCriterion {
  kConditionNumber,  // log of the condition number (minimised)
  kLogDet,           // -log det, D-optimality (minimised)
};

struct ExcitationOptions {
  ExcitationCriterion criterion = ExcitationCriterion::kConditionNumber;
  int harmonics = 5;
  /// 2 pi / omega_f [s]. At 10 s random trajectories already sweep the
  /// ranges within the rate limits; at 5 s design matters more.
  double period = 5.0;
  /// States per period on which the criterion is evaluated.
  int grid = 200;
  int restarts = 3;
  /// Threads the restarts run on (0: every core). Each restart is computed
  /// the same on any thread, and the best is chosen in restart order, so
  /// the result does not depend on it.
  int threads = 0;
  /// L-BFGS iterations per restart, shared by the surrogate stages.
  int max_iterations = 150;
  std::uint32_t seed = 1;
  /// Weight of the squared limit violations (relative to each limit).
  double penalty = 1e4;
  /// Where the trajectory starts and ends (at rest); empty: free, the
  /// series' offset q0 is optimised too.
  Eigen::VectorXd start;
  /// Floor and box for the link origins and the flange (world frame), kept
  /// during the design with this clearance [m].
  WorkspaceLimits workspace;
  double workspace_clearance = 0.01;
  /// Keep |tau_i| <= tau_max_i / torque_margin under the model's nominal
  /// parameters (when it has them and finite torque limits); a factor above
  /// 1 leaves room for the parameters' uncertainty.
  bool torque_limits = true;
  double torque_margin = 1.0;
};

struct ExcitationResult {
  FourierTrajectory trajectory;
  /// The criterion reached on the grid (log cond, or -log det), without the
  /// limit penalty.
  double criterion = 0.0;
  int iterations = 0;
  std::string message;
};

/// No restart of a design ended inside its limits: the message names what
/// the closest restart still breaks; `closest` is its trajectory.
class InfeasibleExcitation : public InputError {
 public:
  InfeasibleExcitation(const std::string& message, FourierTrajectory closest)
      : InputError(message), closest(std::move(closest)) {}
  FourierTrajectory closest;
};

/// Called after each iteration: restart, iteration, cost (with penalty).
using ExcitationProgress =
    std::function<void(int restart, int iteration, double cost)>;

/// Designs a finite Fourier series trajectory (rest at the ends, inside the
/// q, qd, qdd limits) that minimises the condition number (or maximises the
/// log det) of the column-scaled base regressor on a time grid, by L-BFGS
/// (Ceres) from `restarts` seeded random feasible starts. The condition
/// number is approached through smooth surrogates of rising sharpness (see
/// ExcitationCost). The gradient is analytic through the series and the
/// regressor's state derivatives (central differences of the regressor per
/// state, exact in qdd), not differences of the whole criterion. The result
/// is scaled back inside the limits if the penalty left it outside.
/// @throws InfeasibleExcitation when no restart ends inside the limits;
/// InputError for impossible limits or options.
ExcitationResult DesignExcitation(const RobotModel& model,
                                  const ExcitationOptions& options,
                                  const ExcitationProgress& progress = {});

/// Checks the options (period, grid, restarts, iterations, start, torque
/// margin, workspace limits, and that a fixed start is inside the
/// workspace).
/// @throws InputError naming the option.
void CheckExcitationOptions(const RobotModel& model,
                            const ExcitationOptions& options);

/// min over joints of tau_max_i / torque_margin - |tau_i| at one state under
/// the model's nominal parameters (+inf when options.torque_limits is off or
/// the model has none); `joint`, when given, gets the joint of the minimum.
double TorqueMarginAt(const RobotModel& model,
                      const ExcitationOptions& options,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      InverseDynamicsWorkspace* ws,
                      int* joint = nullptr);

/// The smallest torque margin, min over joints of tau_max_i / torque_margin
/// - |tau_i|, under the model's nominal parameters on `samples` + 1 states
/// of one period; +inf when options.torque_limits is off or the model has
/// no nominal parameters or no finite torque limit; `joint`, when given,
/// gets the joint of the minimum (-1 when there is none).
double TorqueMargin(const RobotModel& model,
                    const ExcitationOptions& options,
                    const FourierTrajectory& trajectory,
                    int samples,
                    int* joint = nullptr);

/// Whether every limit the design keeps (joints, workspace, torques) holds
/// on `samples` + 1 states of one period.
bool DesignLimitsHold(const RobotModel& model,
                      const ExcitationOptions& options,
                      const FourierTrajectory& trajectory,
                      int samples);

/// Shrinks the motion about its centre (about the start when it is fixed)
/// in steps of 3 %, at most 20, until DesignLimitsHold on `samples` + 1
/// states; false if it still does not.
bool ShrinkIntoLimits(const RobotModel& model,
                      const ExcitationOptions& options,
                      int samples,
                      FourierTrajectory* trajectory);

/// The criterion (with the limit penalty) of a trajectory's coefficients,
/// and its gradient with respect to [a (column-major); b; q0 (only when
/// options.start is empty)] when asked: what DesignExcitation minimises,
/// exposed for tests. For the condition number, `sharpness` p gives the
/// surrogate 1/(2p) [log sum lambda_i^p + log sum lambda_i^-p] of
/// 1/2 log(lambda_max / lambda_min) (lambda: eigenvalues of Ws^T Ws), which
/// it exceeds by at most log(rank) / p; p = infinity is the exact value.
double ExcitationCost(const RobotModel& model,
                      const ExcitationOptions& options,
                      const FourierTrajectory& trajectory,
                      double sharpness,
                      Eigen::VectorXd* gradient);

}  // namespace ident
