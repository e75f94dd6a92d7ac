// excite: an excitation trajectory for a model, exported for a controller.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "excitation/coefficients_file.h"
#include "excitation/excitation_design.h"
#include "excitation/fourier_trajectory.h"
#include "excitation/trajectory_quality.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "ident/support/internal/atomic_file.h"
#include "reports/excitation_preview.h"
#include "reports/excitation_run.h"
#include "reports/robot_inspection.h"

namespace fs = std::filesystem;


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
  std::vector<double> home;
  app.add_option("--home",
                 home,
                 "start and end the CSV at q1,..,qn: quintic moves (at rest, "
                 "within the limits) from there to the trajectory and back")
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
  double floor = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--floor",
                 floor,
                 "keep the link origins (from --workspace-from-link on) and "
                 "the flange at z >= H in the world frame [m]");
  std::vector<double> box;
  app.add_option("--box",
                 box,
                 "keep them inside xmin,ymin,zmin,xmax,ymax,zmax (world "
                 "frame) [m]")
      ->delimiter(',');
  app.add_option("--workspace-from-link",
                 design.workspace.first_link,
                 "first link frame (1-based) that --floor and --box "
                 "constrain (default 1: every link origin past the base)");
  app.add_option("--clearance",
                 design.workspace_clearance,
                 "distance kept from the floor and the box during the "
                 "design [m]");
  bool self_collision = false;
  app.add_flag("--self-collision",
               self_collision,
               "keep the model's collision capsules (YAML or URDF collision "
               "geometry) of links that are not neighbours apart");
  double link_distance = 0.0;
  app.add_option("--link-distance",
                 link_distance,
                 "with --self-collision: the smallest surface distance "
                 "allowed between two such links [m]");
  app.add_option("--torque-margin",
                 design.torque_margin,
                 "keep |tau| <= tau_max / F under the nominal parameters "
                 "(F >= 1 leaves room for their uncertainty)");
  bool html = false;
  app.add_flag("--html",
               html,
               "also write TRAJ.html beside the CSV: a page to look at the "
               "trajectory (joints against their limits, the flange's path "
               "with the floor and the box) before running it");
  bool ignore_torque = false;
  app.add_flag("--ignore-torque-limits",
               ignore_torque,
               "do not keep the torque limits during the design");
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
      ident::RefuseUndetermined(evaluate_path, base, quality);
      std::cout << ident::QualityJson(quality).dump(2) << "\n";
      return 0;
    }
    const ident::RobotModel model = ident::LoadRobotModel(model_path);
    const ident::BaseParameters base = ident::ComputeBaseParameters(model);
    ident::ExcitationRequest request;
    request.design = design;
    request.design.start =
        Eigen::Map<const Eigen::VectorXd>(start.data(), start.size());
    request.design.harmonics = harmonics;
    request.design.criterion = criterion == "logdet"
                                   ? ident::ExcitationCriterion::kLogDet
                                   : ident::ExcitationCriterion::kConditionNumber;
    request.design.period = period;
    request.design.torque_limits = !ignore_torque;
    if (!std::isnan(floor)) request.design.workspace.floor = floor;
    if (!box.empty()) {
      IDENT_THROW_UNLESS(box.size() == 6,
                         "--box: expected xmin,ymin,zmin,xmax,ymax,zmax (6 "
                         "numbers), got ",
                         box.size());
      request.design.workspace.box = Eigen::AlignedBox3d(
          Eigen::Vector3d(box[0], box[1], box[2]),
          Eigen::Vector3d(box[3], box[4], box[5]));
    }
    if (self_collision) {
      IDENT_THROW_UNLESS(
          !model.collision().empty() || !model.collision_error().empty(),
          model_path,
          ": --self-collision: expected collision capsules (joints[i]."
          "collision and base.collision in YAML, or the URDF's collision "
          "geometry), got none");
      request.design.workspace.self_collision =
          ident::SelfCollisionFromModel(model, link_distance);
      const auto& touching =
          request.design.workspace.self_collision->always_touching;
      for (const auto& [a, b] : touching) {
        std::fprintf(stderr,
                     "excite: bodies %d and %d touch in every sampled state "
                     "(their capsules are too large to separate): not "
                     "checked\n",
                     a, b);
      }
    } else {
      IDENT_THROW_UNLESS(!app.count("--link-distance"),
                         "--link-distance: expected together with "
                         "--self-collision, got it alone");
    }
    request.design.seed = seed;
    request.rate = rate;
    request.random = random;
    request.home = Eigen::Map<const Eigen::VectorXd>(home.data(), home.size());
    const ident::ExcitationRun run = ident::RunExcitation(
        model, base, request, model_path, output + " (not written)",
        [&](int restart, int iteration, double cost) {
          if (iteration % 10 == 0) {
            std::fprintf(stderr,
                         "excite: restart %d/%d, iteration %d, cost %.4f\n",
                         restart + 1,
                         design.restarts,
                         iteration,
                         cost);
          }
        });
    if (!run.period_note.empty()) {
      std::cerr << "excite: " << run.period_note << "\n";
    }
    const std::string json_path =
        (fs::path(output).has_extension()
             ? fs::path(output).replace_extension(".json")
             : fs::path(output + ".json"))
            .string();
    IDENT_THROW_UNLESS(json_path != output,
                       output,
                       ": expected a CSV path (its coefficients go beside it ",
                       "as .json), got a .json path");
    const std::string html_path =
        html ? fs::path(json_path).replace_extension(".html").string() : "";
    IDENT_THROW_UNLESS(html_path != output,
                       output,
                       ": expected a CSV path (the preview goes beside it as "
                       ".html), got a .html path");
    for (const std::string& out : {output, json_path, html_path}) {
      if (!out.empty()) ident::CheckNotAnInput(out, {model_path});
    }
    ident::AtomicFileWriter json_file(json_path);
    json_file.stream() << run.json.dump(2) << "\n";
    ident::AtomicFileWriter csv_file(output);
    ident::WriteLogCsv(csv_file.stream(), run.samples);
    std::vector<ident::AtomicFileWriter*> files = {&csv_file, &json_file};
    std::optional<ident::AtomicFileWriter> html_file;
    if (html) {
      html_file.emplace(html_path);
      html_file->stream() << ident::ExcitationPreviewHtml(
          model, request.design, run);
      files.push_back(&*html_file);
    }
    ident::CommitTogether(files);
    std::cerr << "excite: wrote " << output << (html ? ", " : " and ")
              << json_path << (html ? " and " + html_path : std::string())
              << " (margins " << ident::MarginsText(run, request.design)
              << ")\n";
    return 0;
  });
}
