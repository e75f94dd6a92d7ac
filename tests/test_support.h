#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ident/logs/log_reader.h"
#include "ident/model/robot_model.h"
#include "ident/support/error.h"

namespace ident::testing {

/// Compares two matrices entry by entry with |a - b| <= tol * max(1, |b|)
/// and reports the worst entry (Drake CompareMatrices style).
::testing::AssertionResult MatricesNear(const Eigen::MatrixXd& a,
                                        const Eigen::MatrixXd& b,
                                        double tol);

/// Path of a shipped dataset file, e.g. DatasetPath("uarm2/model.yaml").
std::string DatasetPath(const std::string& relative);

/// Loads datasets/<name>/model.yaml.
RobotModel LoadDataset(const std::string& name);

/// Random physically valid parameters (random boxes, random orientation and
/// centre of mass) and drive parameters for every drive kind.
DynamicParameters RandomParameters(const RobotModel& model, std::mt19937* rng);

/// Random state with q inside the limits and qd, qdd ~ N(0, 1).
void RandomState(const RobotModel& model,
                 std::mt19937* rng,
                 Eigen::VectorXd* q,
                 Eigen::VectorXd* qd,
                 Eigen::VectorXd* qdd);

/// A path in the test temporary folder unique to this process: ctest runs
/// test cases in parallel, each in its own process.
std::string UniqueTempPath(const std::string& name);

/// The whole file, or "" if it cannot be read.
std::string FileContents(const std::string& path);

/// Paths under `dir` (recursively), relative to it, sorted.
std::vector<std::string> ListFolder(const std::string& dir);

/// A JSON file parsed (a report, a sidecar).
nlohmann::json ReadJson(const std::string& path);

/// Per base parameter of a report (its `base_parameters`), the error over
/// the reported std, (value - combination . truth) / std, with the truth
/// by standard parameter name (a simulated log's `true_parameters`).
std::vector<double> ReportZ(const nlohmann::json& report,
                            const nlohmann::json& truth);

/// Result of running one of the toolkit's executables.
/// Whether errors over their reported sigma have E[z^2] = 1, from the
/// per-seed means of z^2 (the z of one seed are correlated through the
/// estimate, the seeds are not): the t statistic of mean - 1 over its
/// standard error against the two-sided 1 % point of Student's t with
/// seeds - 1 degrees of freedom. With a dozen seeds a sigma 20 % off
/// (E z^2 0.69 or 1.44) fails it.
struct MeanZSquared {
  double mean = 0, standard_error = 0, t = 0, critical = 0;
  bool Holds() const { return std::abs(t) < critical; }
};
MeanZSquared TestMeanZSquared(const std::vector<double>& per_seed);

/// One seed's z = error / std: appended to `z` (when given), and their
/// mean square returned (the seed's entry for TestMeanZSquared).
double SeedZSquared(const Eigen::VectorXd& error, const Eigen::VectorXd& std,
                    std::vector<double>* z = nullptr);

struct ProgramRun {
  int exit_code = -1;  // 128 + the signal for a program killed by one
  bool signaled = false;
  std::string out;  // stdout
  std::string err;  // stderr
};

/// Runs build/ident/<program> with the (shell-quoted by the caller) args.
ProgramRun RunProgram(const std::string& program, const std::string& args);

/// A periodic trajectory: per joint a finite Fourier series of `harmonics`
/// terms with seeded random coefficients (base frequency 0.1 Hz), scaled to
/// half of the joint range around its middle; q, qd, qdd exact.
JointLog FourierTrajectory(const RobotModel& model,
                           double seconds,
                           double rate_hz,
                           int harmonics,
                           std::uint32_t seed);

/// Every shipped model.
const std::vector<std::string>& ShippedModels();

/// The same model with a different drive selection (all four kinds on).
RobotModel WithDrive(const RobotModel& model, const DriveModel& drive);

/// The model with gravity replaced.
RobotModel WithGravity(const RobotModel& model, const Eigen::Vector3d& g);

}  // namespace ident::testing
