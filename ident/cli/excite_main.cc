// excite: an excitation trajectory for a model, exported for a controller.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "excitation/coefficients_file.h"
#include "excitation/excitation_design.h"
#include "excitation/fourier_trajectory.h"
#include "excitation/trajectory_quality.h"
#include "ident/atomic_file.h"
#include "ident/cli/cli_common.h"
#include "ident/measurement_simulation.h"
#include "ident/model_file.h"
#include "reports/robot_inspection.h"

namespace fs = std::filesystem;

namespace {

nlohmann::json QualityJson(const ident::TrajectoryQuality& q) {
  auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"condition_number", finite(q.condition_number)},
          {"condition_number_scaling",
           "base regressor over the samples, columns scaled to unit norm"},
          {"log_det", finite(q.log_det)},
          {"margins",
           {{"q", finite(q.q_margin)},
            {"qd", finite(q.qd_margin)},
            {"qdd", finite(q.qdd_margin)},
            {"tau", finite(q.tau_margin)}}},
          {"samples", q.samples}};
}

// Samples per period of a CSV beyond which a trajectory is refused: ten
// million rows are 2 GB of CSV for a 7-joint arm.
constexpr double kMaxSamplesPerPeriod = 1e7;

// The base parameters a trajectory leaves undetermined, as identify names
// them.
void RefuseUndetermined(const std::string& what,
                        const ident::BaseParameters& base,
                        const ident::TrajectoryQuality& quality) {
  if (quality.undetermined.empty()) return;
  std::string names;
  for (const int k : quality.undetermined) {
    names += (names.empty() ? "" : "; ") + base.combinations[k];
  }
  ident::internal::ThrowInputError(
      what + ": the trajectory does not excite the robot enough to "
             "determine " +
      std::to_string(quality.undetermined.size()) +
      " base parameters (" + std::to_string(quality.samples) +
      " samples): " + names);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Write an excitation trajectory (finite Fourier series, at rest at both "
      "ends, inside the q, qd, qdd limits) as a CSV at the controller rate "
      "and its coefficients as JSON beside it, optimised for the condition "
      "number (or log det) of the column-scaled base regressor, or random "
      "and feasible with --random."};
  std::string model_path, output, evaluate_path;
  int harmonics = 5;
  double period = 5.0, rate = 100.0;
  std::uint32_t seed = 1;
  bool random = false;
  ident::ExcitationOptions design;
  app.add_option("model", model_path, "model YAML or URDF")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", output, "trajectory CSV to write");
  app.add_option("--evaluate",
                 evaluate_path,
                 "report the condition number and limit margins of an "
                 "existing trajectory (CSV t,q,qd,qdd, or a coefficients "
                 "JSON sampled at --rate) instead")
      ->check(CLI::ExistingFile);
  app.add_option("--harmonics", harmonics, "harmonics per joint (>= 2)");
  app.add_option("--period", period, "period 2 pi / omega_f [s]");
  app.add_option("--rate", rate, "controller rate of the CSV [Hz]");
  std::vector<double> start;
  app.add_option("--start",
                 start,
                 "start (and end) configuration q1,..,qn, at rest; default: "
                 "free (the offset q0 is optimised)")
      ->delimiter(',');
  app.add_option("--seed", seed, "seed of the coefficients (and restarts)");
  app.add_flag("--random",
               random,
               "write a random feasible trajectory, not an optimised one");
  std::string criterion = "cond";
  app.add_option("--criterion", criterion, "cond or logdet")
      ->check(CLI::IsMember({"cond", "logdet"}));
  app.add_option("--grid",
                 design.grid,
                 "states per period on which the criterion is evaluated");
  app.add_option("--restarts", design.restarts, "optimisation restarts");
  app.add_option(
      "--iterations", design.max_iterations, "L-BFGS iterations per restart");
  if (const int code = ident::ParseCommandLine(app, argc, argv); code >= 0) {
    return code;
  }
  if (evaluate_path.empty() && output.empty()) {
    std::fprintf(stderr,
                 "excite: usage: expected -o TRAJ.csv or --evaluate "
                 "TRAJ.csv, got neither (see --help)\n");
    return 2;
  }
  return ident::RunFrontEnd("excite", [&] {
    if (!evaluate_path.empty()) {
      const ident::RobotModel model = ident::LoadRobotModel(model_path);
      const bool coefficients =
          evaluate_path.size() >= 5 &&
          evaluate_path.compare(evaluate_path.size() - 5, 5, ".json") == 0;
      IDENT_THROW_UNLESS(rate > 0 && std::isfinite(rate),
                         "--rate: expected a positive rate, got ",
                         rate);
      const ident::JointLog samples =
          coefficients ? ident::ReadFourierCoefficients(evaluate_path,
                                                        model.num_joints())
                             .Sample(rate)
                       : ident::ReadJointLog(evaluate_path, model);
      const ident::BaseParameters base = ident::ComputeBaseParameters(model);
      const ident::TrajectoryQuality quality =
          ident::EvaluateTrajectory(model, base, samples);
      RefuseUndetermined(evaluate_path, base, quality);
      std::cout << QualityJson(quality).dump(2) << "\n";
      return 0;
    }
    IDENT_THROW_UNLESS(period > 0 && std::isfinite(period),
                       "--period: expected a positive, finite time [s], got ",
                       period);
    IDENT_THROW_UNLESS(rate > 0 && std::isfinite(rate),
                       "--rate: expected a positive, finite rate [Hz], got ",
                       rate);
    IDENT_THROW_UNLESS(period * rate <= kMaxSamplesPerPeriod,
                       "--period/--rate: expected at most ",
                       kMaxSamplesPerPeriod,
                       " samples per period, got ",
                       period * rate);
    // The highest harmonic must be sampled: below the CSV's Nyquist rate.
    IDENT_THROW_UNLESS(harmonics / period < 0.5 * rate,
                       "--harmonics: expected the highest harmonic (",
                       harmonics,
                       " / ",
                       period,
                       " s = ",
                       harmonics / period,
                       " Hz) below the Nyquist frequency of the CSV (",
                       0.5 * rate,
                       " Hz)");
    const ident::RobotModel model = ident::LoadRobotModel(model_path);
    const ident::BaseParameters base = ident::ComputeBaseParameters(model);
    // Each sample gives n equations: the period must hold enough of them.
    const double needed = std::ceil(static_cast<double>(base.rank) /
                                    model.num_joints());
    IDENT_THROW_UNLESS(std::floor(period * rate) + 1 >= needed,
                       "--period/--rate: expected at least ",
                       needed,
                       " samples per period to determine the ",
                       base.rank,
                       " base parameters, got ",
                       std::floor(period * rate) + 1);
    const Eigen::VectorXd start_q =
        Eigen::Map<const Eigen::VectorXd>(start.data(), start.size());
    IDENT_THROW_UNLESS(start.empty() || int(start.size()) == model.num_joints(),
                       "--start: expected ",
                       model.num_joints(),
                       " comma-separated joint values, got ",
                       start.size());
    ident::FourierTrajectory trajectory;
    if (random) {
      trajectory = ident::RandomFeasibleTrajectory(
          model, harmonics, 2 * M_PI / period, seed, start_q);
    } else {
      design.start = start_q;
      design.harmonics = harmonics;
      design.criterion = criterion == "logdet"
                             ? ident::ExcitationCriterion::kLogDet
                             : ident::ExcitationCriterion::kConditionNumber;
      design.period = period;
      design.seed = seed;
      const ident::ExcitationResult result = ident::DesignExcitation(
          model, design, [&](int restart, int iteration, double cost) {
            if (iteration % 10 == 0) {
              std::fprintf(stderr,
                           "excite: restart %d/%d, iteration %d, cost %.4f\n",
                           restart + 1,
                           design.restarts,
                           iteration,
                           cost);
            }
          });
      trajectory = result.trajectory;
    }
    // Limits on a grid 10x denser than the exported one (at most two
    // million states: past that the CSV's own grid is already dense).
    const double rows = period * rate;
    const int dense = static_cast<int>(std::max(rows, std::min(10 * rows, 2e6)));
    const ident::LimitMargins margins =
        ident::CheckLimits(model, trajectory, dense);
    IDENT_THROW_UNLESS(margins.Holds(),
                       model_path,
                       ": the trajectory breaks a limit on the dense grid "
                       "(margins q ",
                       margins.q,
                       ", qd ",
                       margins.qd,
                       ", qdd ",
                       margins.qdd,
                       "); nothing written");
    nlohmann::json j;
    j["model"] = model.name();
    j["omega_f"] = trajectory.omega_f;
    j["period"] = trajectory.period();
    j["rate"] = rate;
    j["seed"] = seed;
    {
      Eigen::VectorXd q(model.num_joints()), qd(q.size()), qdd(q.size());
      trajectory.Evaluate(0.0, q, qd, qdd);
      j["start"] = ident::ToJson(q);
    }
    j["optimised"] = !random;
    j["criterion"] = random ? "none (random)"
                     : criterion == "logdet"
                         ? "-log det of the unit-column base regressor"
                         : "log condition number of the unit-column base "
                           "regressor";
    j["q0"] = ident::ToJson(trajectory.q0);
    j["a"] = ident::ToJson(trajectory.a);
    j["b"] = ident::ToJson(trajectory.b);
    j["margins_dense_grid"] = {
        {"q", margins.q}, {"qd", margins.qd}, {"qdd", margins.qdd}};
    const ident::JointLog samples = trajectory.Sample(rate);
    const ident::TrajectoryQuality quality =
        ident::EvaluateTrajectory(model, base, samples);
    RefuseUndetermined(output + " (not written)", base, quality);
    j["quality"] = QualityJson(quality);
    const std::string json_path =
        (fs::path(output).has_extension()
             ? fs::path(output).replace_extension(".json")
             : fs::path(output + ".json"))
            .string();
    IDENT_THROW_UNLESS(json_path != output,
                       output,
                       ": expected a CSV path (its coefficients go beside it ",
                       "as .json), got a .json path");
    for (const std::string& out : {output, json_path}) {
      ident::CheckNotAnInput(out, {model_path});
    }
    ident::AtomicFileWriter json_file(json_path);
    json_file.stream() << j.dump(2) << "\n";
    ident::AtomicFileWriter csv_file(output);
    ident::WriteLogCsv(csv_file.stream(), samples);
    ident::CommitTogether({&csv_file, &json_file});
    std::cerr << "excite: wrote " << output << " and " << json_path
              << " (margins q " << margins.q << ", qd " << margins.qd
              << ", qdd " << margins.qdd << ")\n";
    return 0;
  });
}
