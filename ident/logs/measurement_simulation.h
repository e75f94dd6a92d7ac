#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "ident/logs/controller_clock.h"
#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"

namespace ident {

/// What the sensors of a real robot add. Per-joint values are vectors of
/// size n; an empty vector means none.
struct MeasurementNoise {
  Eigen::VectorXd position_sigma;  // Gaussian noise on q [rad or m]
  Eigen::VectorXd torque_sigma;    // Gaussian noise on tau [N m]
  /// Encoder quantisation step on q [rad or m] (0: none), applied after
  /// the noise.
  Eigen::VectorXd encoder_step;
  /// Fraction of samples whose torque gets an outlier of
  /// outlier_size * torque_sigma (random sign per joint, or all positive:
  /// one-sided spikes, as from a contact or a saturating sensor).
  double outlier_fraction = 0.0;
  double outlier_size = 20.0;
  bool outliers_one_sided = false;
};

struct SimulationOptions {
  /// Open loop: tau by inverse dynamics at each row as given. Closed loop:
  /// forward dynamics under PD + computed-torque feedforward.
  bool closed_loop = false;
  /// PD gains per joint (closed loop); empty: 400 and 40 (1/s^2, 1/s) scaled
  /// by the diagonal of the nominal M(q0).
  Eigen::VectorXd kp, kd;
  /// RK4 steps per trajectory row (closed loop).
  int substeps = 4;
  /// Write every k-th sample: the logging rate below the simulation rate.
  int log_every = 1;
  /// Parameters of the controller's model (closed loop); default: the true
  /// ones. A different model shows tracking errors as on hardware.
  std::optional<DynamicParameters> nominal;
  /// Omit qd and qdd from the log, as a robot that records positions only.
  bool positions_only = false;
  /// The controller's clock: jittered instants and missed cycles (the
  /// trajectory is sampled at those instants, in open and closed loop).
  ClockImperfections clock;
  std::uint32_t seed = 1;
};

/// A simulated log and what produced it.
struct SimulatedLog {
  JointLog log;    // what the robot records (noisy)
  JointLog truth;  // the noise-free motion and torques
  int num_outliers = 0;
};

/// Simulates the log a real robot would record along a trajectory (rows of
/// `trajectory`: t, q, qd, qdd) with the given true parameters.
/// @throws InputError on sizes or a trajectory without qd, qdd.
SimulatedLog SimulateMeasurements(const RobotModel& model,
                                  const DynamicParameters& truth,
                                  const JointLog& trajectory,
                                  const SimulationOptions& options,
                                  const MeasurementNoise& noise);

/// Writes a log CSV (t, q1..qn[, qd, qdd], tau1..taun) atomically, every
/// number with 17 significant digits so that reading it back is exact.
void WriteLogCsv(const std::string& path, const JointLog& log);
/// The same CSV onto a stream (17 significant digits); the torque columns
/// are named torque_name1..n (e.g. "i" for a log of motor currents).
void WriteLogCsv(std::ostream& out,
                 const JointLog& log,
                 const std::string& torque_name = "tau");

}  // namespace ident
