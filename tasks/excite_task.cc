#include "tasks/excite_task.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>

#include "excitation/constraints_alone.h"
#include "excitation/controller_export.h"
#include "excitation/coefficients_file.h"
#include "excitation/self_collision.h"
#include "ident/estimation/base_parameters.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "ident/model/srdf_reader.h"
#include "ident/support/error.h"
#include "ident/support/internal/atomic_file.h"
#include "ident/support/internal/nearest_names.h"
#include "reports/excitation_preview.h"
#include "tasks/excitation_run.h"

namespace fs = std::filesystem;

namespace ident {
namespace {

// --evaluate: the quality of an existing trajectory.
ExciteTaskResult Evaluate(const ExciteTaskOptions& options,
                          const RobotModel& model) {
  const std::string& path = options.evaluate;
  const bool coefficients =
      path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  IDENT_THROW_UNLESS(options.rate > 0 && std::isfinite(options.rate),
                     "--rate: expected a positive rate, got ",
                     options.rate);
  const JointLog samples =
      coefficients
          ? ReadFourierCoefficients(path, model.num_joints()).Sample(options.rate)
          : ReadJointLog(path, model);
  const BaseParameters base = ComputeBaseParameters(model);
  const TrajectoryQuality quality = EvaluateTrajectory(model, base, samples);
  RefuseUndetermined(path, base, quality);
  ExciteTaskResult result;
  result.json = QualityJson(quality);
  return result;
}

// The body (0 the base) a link name means: "base", a joint's name (the
// link it moves), or a URDF link merged into a body; -1 for a link of the
// URDF above the chosen root (nothing of the model to keep apart).
int BodyOf(const RobotModel& model, const std::string& name,
           const std::string& where) {
  std::vector<std::string> names = {"base"};
  if (name == "base") return 0;
  const auto& outside = model.links_outside();
  if (std::find(outside.begin(), outside.end(), name) != outside.end()) {
    return -1;
  }
  for (int j = 0; j < model.num_joints(); ++j) {
    if (model.joint(j).name == name) return j + 1;
    names.push_back(model.joint(j).name);
  }
  const auto& bodies = model.body_links();
  for (size_t b = 0; b < bodies.size(); ++b) {
    for (const std::string& link : bodies[b]) {
      if (link == name) return static_cast<int>(b);
      names.push_back(link);
    }
  }
  throw InputError(where + ": link '" + name +
                   "': expected a link or joint of the model, got none by "
                   "that name" + internal::NearestNames(name, names));
}

// Leaves out of `limits` the capsule pairs of the body pairs named by the
// model YAML, the SRDF and --allow-pair; returns how many body pairs.
int ExcludeNamedPairs(const RobotModel& model,
                      const ExciteTaskOptions& options,
                      const std::string& srdf,
                      SelfCollisionLimits* limits) {
  std::vector<std::pair<std::pair<std::string, std::string>, std::string>>
      named;
  for (const auto& p : model.collision_exclude()) {
    named.push_back({p, options.model + ": collision_exclude"});
  }
  if (!srdf.empty()) {
    for (const auto& p : ReadSrdfDisabledPairs(srdf)) {
      named.push_back({p, srdf});
    }
  }
  for (const std::string& text : options.allow_pair) {
    const size_t comma = text.find(',');
    IDENT_THROW_UNLESS(comma != std::string::npos &&
                           text.find(',', comma + 1) == std::string::npos,
                       "--allow-pair: expected link1,link2, got '", text, "'");
    named.push_back({{text.substr(0, comma), text.substr(comma + 1)},
                     "--allow-pair"});
  }
  std::set<std::pair<int, int>> bodies;
  for (const auto& [pair, where] : named) {
    const int a = BodyOf(model, pair.first, where);
    const int b = BodyOf(model, pair.second, where);
    if (a < 0 || b < 0) continue;  // a link not in the model
    if (a == b) continue;  // links lumped into one body: never a pair
    bodies.insert({std::min(a, b), std::max(a, b)});
  }
  auto& pairs = limits->pairs;
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&](const std::pair<int, int>& p) {
                               const int a = limits->capsules[p.first].body;
                               const int b = limits->capsules[p.second].body;
                               return bodies.count({std::min(a, b),
                                                    std::max(a, b)}) > 0;
                             }),
              pairs.end());
  // Named pairs that always touch are left out by name, not as touching.
  auto& touching = limits->always_touching;
  touching.erase(std::remove_if(touching.begin(), touching.end(),
                                [&](const std::pair<int, int>& p) {
                                  return bodies.count(p) > 0;
                                }),
                 touching.end());
  return static_cast<int>(bodies.size());
}

// The CSV's rate: --rate, else for a URScript export the UR controller's
// 500 Hz, which servoj follows sample by sample.
double SampleRate(const ExciteTaskOptions& options) {
  const bool urscript = std::find(options.exports.begin(),
                                  options.exports.end(),
                                  "urscript") != options.exports.end();
  return urscript && !options.Given("--rate") ? 500.0 : options.rate;
}

// The request of the options: the design with its constraints.
ExcitationRequest Request(const ExciteTaskOptions& options,
                          const RobotModel& model,
                          const TaskProgress& progress) {
  ExcitationRequest request;
  ExcitationOptions& design = request.design;
  design = options.design;
  design.start = Eigen::Map<const Eigen::VectorXd>(options.start.data(),
                                                   options.start.size());
  design.harmonics = options.harmonics;
  design.criterion = options.criterion == "logdet"
                         ? ExcitationCriterion::kLogDet
                         : ExcitationCriterion::kConditionNumber;
  design.period = options.period;
  design.torque_limits = !options.ignore_torque_limits;
  // NaN is the struct's "no floor": given, it is nonsense, not "none".
  IDENT_THROW_UNLESS(!options.Given("--floor") || std::isfinite(options.floor),
                     "--floor: expected a finite height [m], got ",
                     options.floor);
  // Safe by default: a robot read from a URDF stands on its root link, so
  // nothing past the first moving link goes below that plane (the floor is
  // the clearance below it, which the design keeps). A DH table does not
  // say where its robot is mounted: no default there.
  const bool default_floor = !options.Given("--floor") && !options.no_floor &&
                             !model.root_link().empty();
  IDENT_THROW_UNLESS(!(options.no_floor && options.Given("--floor")),
                     "--no-floor: expected either it or --floor, got both");
  if (default_floor) {
    design.workspace.floor =
        model.base().translation().z() - design.workspace_clearance;
    if (!options.Given("--workspace-from-link")) {
      design.workspace.first_link = std::min(2, model.num_joints());
    }
  }
  // Options of the floor and the box have no effect without one.
  const bool workspace =
      options.Given("--floor") || options.Given("--box") || default_floor;
  for (const char* name : {"--workspace-from-link", "--clearance"}) {
    IDENT_THROW_UNLESS(workspace || !options.Given(name),
                       name,
                       ": has no effect without --floor or --box");
  }
  if (!std::isnan(options.floor)) design.workspace.floor = options.floor;
  if (default_floor) {
    request.floor_source = internal::StrCat(
        "default: the mounting plane of the URDF's root link '",
        model.root_link(), "' less the clearance (--no-floor lifts it)");
  } else if (options.Given("--floor")) {
    request.floor_source = "--floor";
  }
  const std::vector<double>& box = options.box;
  if (!box.empty()) {
    IDENT_THROW_UNLESS(box.size() == 6,
                       "--box: expected xmin,ymin,zmin,xmax,ymax,zmax (6 "
                       "numbers), got ",
                       box.size());
    for (const double v : box) {
      IDENT_THROW_UNLESS(std::isfinite(v),
                         "--box: expected finite bounds [m], got ",
                         v);
    }
    design.workspace.box =
        Eigen::AlignedBox3d(Eigen::Vector3d(box[0], box[1], box[2]),
                            Eigen::Vector3d(box[3], box[4], box[5]));
  }
  if (options.self_collision) {
    IDENT_THROW_UNLESS(
        !model.collision().empty() || !model.collision_error().empty(),
        options.model,
        ": --self-collision: expected collision capsules (joints[i]."
        "collision and base.collision in YAML, or the URDF's collision "
        "geometry), got none");
    design.workspace.self_collision =
        SelfCollisionFromModel(model, options.link_distance);
    IDENT_THROW_UNLESS(!(options.no_srdf && !options.srdf.empty()),
                       "--no-srdf: expected either it or --srdf, got both");
    // Without --srdf, the robot's own SRDF when it sits beside its URDF.
    std::string srdf = options.srdf;
    if (srdf.empty() && !options.no_srdf && !model.urdf().empty()) {
      srdf = FindSrdfBeside(model.urdf(), model.name());
      if (!srdf.empty() && progress) {
        progress("self-collision: link pairs from " + srdf +
                 " (found beside the URDF; --srdf for another, --no-srdf "
                 "for none)");
      }
    }
    const int excluded = ExcludeNamedPairs(model, options, srdf,
                                           &*design.workspace.self_collision);
    if ((excluded > 0 || !srdf.empty()) && progress) {
      progress(internal::StrCat(excluded,
                                excluded == 1 ? " link pair" : " link pairs",
                                " left out of the self-collision check "
                                "(collision_exclude, --srdf, --allow-pair)"));
    }
    for (const auto& [a, b] : design.workspace.self_collision->always_touching) {
      if (progress) {
        progress(internal::StrCat(
            "links '", model.body_name(a), "' and '", model.body_name(b), "'",
            " touch in every sampled state (their capsules are too large "
            "to separate): not checked"));
      }
    }
  } else {
    IDENT_THROW_UNLESS(!options.Given("--link-distance"),
                       "--link-distance: expected together with "
                       "--self-collision, got it alone");
    IDENT_THROW_UNLESS(options.allow_pair.empty() && options.srdf.empty() &&
                           !options.no_srdf,
                       !options.srdf.empty() ? "--srdf"
                       : options.no_srdf     ? "--no-srdf"
                                             : "--allow-pair",
                       ": has no effect without --self-collision");
  }
  design.seed = options.seed;
  request.rate = SampleRate(options);
  request.random = options.random;
  request.home = Eigen::Map<const Eigen::VectorXd>(options.home.data(),
                                                   options.home.size());
  return request;
}

// The model with its velocity and acceleration limits scaled.
RobotModel ScaledLimits(const RobotModel& model,
                        double velocity_scale,
                        double acceleration_scale) {
  // The CLI's range check lets NaN through; Python has none. Below 1e-6
  // nothing moves enough to be measured.
  for (const auto& [name, scale] : {std::pair{"--velocity-scale", velocity_scale},
                                    std::pair{"--acceleration-scale",
                                              acceleration_scale}}) {
    IDENT_THROW_UNLESS(scale >= ExciteTaskOptions::kSmallestLimitScale && scale <= 1, name,
                       ": expected a factor in [",
                       ExciteTaskOptions::kSmallestLimitScale,
                       ", 1], got ", scale);
  }
  if (velocity_scale == 1.0 && acceleration_scale == 1.0) return model;
  RobotDescription d = model.description();
  for (Joint& j : d.joints) {
    j.limits.qd_max *= velocity_scale;
    j.limits.qdd_max *= acceleration_scale;
  }
  return RobotModel(std::move(d));
}

// A design needs every joint's acceleration bounded (a URDF gives none):
// refuses, naming the joints and the way to give them.
void RequireAccelerationLimits(const RobotModel& model,
                               const std::string& path) {
  std::vector<std::string> missing;
  for (const Joint& j : model.joints()) {
    if (!std::isfinite(j.limits.qdd_max)) missing.push_back(j.name);
  }
  if (missing.empty()) return;
  std::string names, example;
  for (const std::string& name : missing) {
    names += (names.empty() ? "'" : ", '") + name + "'";
  }
  throw InputError(
      path + ": expected an acceleration limit for every joint (a URDF has "
      "none), got none for " + names + "; give them in a model YAML that "
      "names the URDF: limits: {" + missing.front() + ": {qdd: 10}, ...}");
}

// Where the JSON of a trajectory written to `output` goes: beside it.
std::string JsonPathOf(const std::string& output, const char* suffix) {
  const fs::path path(output);
  return (path.has_extension()
              ? fs::path(path).replace_extension(suffix)
              : fs::path(output + suffix))
      .string();
}

// No design met every constraint: which of them can be met on their own,
// and the closest design's JSON beside the output (as .infeasible.json),
// then the error that says both.
[[noreturn]] void ExplainInfeasible(const ExciteTaskOptions& options,
                                    const RobotModel& model,
                                    const ExcitationOptions& design,
                                    const InfeasibleExcitationRun& e,
                                    const TaskProgress& progress) {
  const std::vector<ConstraintAlone> alone = ConstraintsOnTheirOwn(
      model, design, [&](const std::string& name) {
        if (progress) {
          progress("infeasible: trying " + name +
                   " on its own (with the joint limits)");
        }
      });
  nlohmann::json json = e.json;
  std::string met, unmet;
  for (const ConstraintAlone& c : alone) {
    if (c.tried) json["infeasible"]["met_on_its_own"][c.name] = c.met;
    std::string& list = c.met ? met : unmet;
    list += (list.empty() ? "" : ", ") + c.name;
  }
  std::string text = e.what();
  if (alone.size() == 1) {
    text += "; " + alone[0].name + " is the only constraint beyond the "
            "joint limits";
  } else if (!alone.empty()) {
    if (!met.empty()) text += "; met on its own: " + met;
    if (!unmet.empty()) text += "; not met even on its own: " + unmet;
    if (unmet.empty()) text += " (not all together)";
  }
  if (!options.output.empty()) {
    const std::string path = JsonPathOf(options.output, ".infeasible.json");
    CheckNotAnInput(path, {options.model});
    AtomicFileWriter file(path);
    file.stream() << json.dump(2) << "\n";
    CommitTogether({&file});
    text += "; the closest design's margins are in " + path +
            " (nothing else written)";
  }
  throw InputError(text);
}

ExciteTaskResult Run(const ExciteTaskOptions& options,
                     const RobotModel& unscaled,
                     const TaskProgress& progress) {
  const RobotModel model = ScaledLimits(
      unscaled, options.velocity_scale, options.acceleration_scale);
  if (!options.evaluate.empty()) return Evaluate(options, model);
  RequireAccelerationLimits(model, options.model);
  UrScriptOptions servo;
  servo.lookahead_time = options.lookahead_time;
  servo.gain = options.servo_gain;
  for (const std::string& format : options.exports) {
    IDENT_THROW_UNLESS(format == "csv" || format == "ros2" ||
                           format == "urscript",
                       "--export: expected csv, ros2 or urscript, got '",
                       format, "'");
    if (format == "urscript") {
      CheckUrScriptExport(model.num_joints(), SampleRate(options), servo);
    }
  }
  const BaseParameters base = ComputeBaseParameters(model);
  const ExcitationRequest request = Request(options, model, progress);
  const std::string& output = options.output;
  const ExcitationRun run = [&] {
    try {
      return RunExcitation(
          model, base, request, options.model,
          (output.empty() ? std::string("trajectory")
                          : output + " (not written)"),
          [&](int restart, int iteration, double cost) {
            if (progress && iteration % 10 == 0) {
              char line[128];
              std::snprintf(line, sizeof line,
                            "restart %d/%d, iteration %d, cost %.4f",
                            restart + 1, request.design.restarts, iteration,
                            cost);
              progress(line);
            }
          });
    } catch (const InfeasibleExcitationRun& e) {
      ExplainInfeasible(options, model, request.design, e, progress);
    }
  }();
  if (progress && !run.period_note.empty()) progress(run.period_note);
  ExciteTaskResult result;
  result.json = run.json;
  result.samples = run.samples;
  result.margins = MarginsText(run, request.design);
  if (output.empty()) return result;
  const std::string json_path = JsonPathOf(output, ".json");
  IDENT_THROW_UNLESS(json_path != output,
                     output,
                     ": expected a CSV path (its coefficients go beside it ",
                     "as .json), got a .json path");
  const std::string html_path =
      options.html ? fs::path(json_path).replace_extension(".html").string()
                   : "";
  IDENT_THROW_UNLESS(html_path != output,
                     output,
                     ": expected a CSV path (the preview goes beside it as "
                     ".html), got a .html path");
  // Controller files beside the CSV, from the same samples.
  std::vector<std::pair<std::string, std::string>> exported;
  for (const std::string& format : options.exports) {
    if (format == "csv") continue;  // the CSV itself
    const std::string path =
        JsonPathOf(output, format == "ros2" ? ".ros2.yaml" : ".script");
    if (std::any_of(exported.begin(), exported.end(),
                    [&](const auto& e) { return e.first == path; })) {
      continue;  // named twice
    }
    std::vector<std::string> names;
    for (const Joint& j : model.joints()) names.push_back(j.name);
    exported.emplace_back(
        path, format == "ros2"
                  ? FollowJointTrajectoryGoalYaml(names, run.samples,
                                                  SampleRate(options))
                  : UrScriptProgram(run.samples, SampleRate(options), servo));
  }
  for (const std::string& out : {output, json_path, html_path}) {
    if (!out.empty()) CheckNotAnInput(out, {options.model});
  }
  for (const auto& e : exported) CheckNotAnInput(e.first, {options.model});
  AtomicFileWriter json_file(json_path);
  json_file.stream() << run.json.dump(2) << "\n";
  AtomicFileWriter csv_file(output);
  WriteLogCsv(csv_file.stream(), run.samples);
  std::vector<AtomicFileWriter*> files = {&csv_file, &json_file};
  std::optional<AtomicFileWriter> html_file;
  if (options.html) {
    html_file.emplace(html_path);
    html_file->stream() << ExcitationPreviewHtml(
        model, request.design, run.samples, run.json);
    files.push_back(&*html_file);
  }
  std::vector<std::unique_ptr<AtomicFileWriter>> export_files;
  for (const auto& [path, text] : exported) {
    export_files.push_back(std::make_unique<AtomicFileWriter>(path));
    export_files.back()->stream() << text;
    files.push_back(export_files.back().get());
  }
  CommitTogether(files);
  result.written = {output, json_path};
  if (options.html) result.written.push_back(html_path);
  for (const auto& e : exported) result.written.push_back(e.first);
  return result;
}

}  // namespace

ExciteTaskResult RunExciteTask(const ExciteTaskOptions& options,
                               const TaskProgress& progress) {
  ModelLoadOptions load = LoadOptions(options.chain);
  // The preview draws the meshes' hulls too.
  load.collision_meshes = options.self_collision || options.html;
  return Run(options, LoadRobotModel(options.model, load), progress);
}

ExciteTaskResult RunExciteTask(const ExciteTaskOptions& options,
                               const RobotModel& model,
                               const TaskProgress& progress) {
  return Run(options, model, progress);
}

}  // namespace ident
