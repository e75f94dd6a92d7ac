#include "reports/simulation_sidecar.h"

#include <filesystem>

#include "reports/robot_inspection.h"

namespace ident {

std::string SidecarPath(const std::string& log_path) {
  return std::filesystem::path(log_path).replace_extension(".json").string();
}

nlohmann::json SimulationSidecar(const std::string& log_path,
                                 const std::string& model_path,
                                 const std::string& trajectory_path,
                                 const RobotModel& model,
                                 const DynamicParameters& truth,
                                 const SimulationOptions& options,
                                 const MeasurementNoise& noise,
                                 const SimulatedLog& result) {
  nlohmann::json j;
  // No log written (the Python module's arrays): the current folder.
  const auto dir = log_path.empty()
                       ? std::filesystem::current_path()
                       : std::filesystem::absolute(log_path).parent_path();
  j["model"] =
      std::filesystem::relative(std::filesystem::absolute(model_path), dir)
          .string();
  j["model_name"] = model.name();
  j["trajectory"] =
      std::filesystem::relative(std::filesystem::absolute(trajectory_path), dir)
          .string();
  // All drive kinds, whatever the model selects: the simulation used them.
  nlohmann::json values = nlohmann::json::object();
  const std::vector<std::string>& link_names = LinkParameterNames();
  static const char* kDriveNames[] = {"Ia", "fv", "fc", "fo"};
  for (int i = 0; i < model.num_joints(); ++i) {
    const std::string k = std::to_string(i + 1);
    for (int p = 0; p < 10; ++p) values[link_names[p] + k] = truth.links(p, i);
    for (int p = 0; p < 4; ++p) values[kDriveNames[p] + k] = truth.drive(p, i);
  }
  j["true_parameters"] = values;
  j["noise"] = {{"position_sigma", ToJson(noise.position_sigma)},
                {"torque_sigma", ToJson(noise.torque_sigma)},
                {"encoder_step", ToJson(noise.encoder_step)},
                {"outlier_fraction", noise.outlier_fraction},
                {"outlier_size_in_sigma", noise.outlier_size},
                {"num_outliers", result.num_outliers}};
  j["simulation"] = {{"closed_loop", options.closed_loop},
                     {"substeps", options.substeps},
                     {"log_every", options.log_every},
                     {"kp", ToJson(options.kp)},
                     {"kd", ToJson(options.kd)},
                     {"nominal_differs", options.nominal.has_value()},
                     {"positions_only", options.positions_only},
                     {"time_jitter", options.clock.jitter},
                     {"gap_fraction", options.clock.gap_fraction},
                     {"gap_samples", {options.clock.gap_min, options.clock.gap_max}}};
  j["seed"] = options.seed;
  j["samples"] = result.log.num_samples();
  return j;
}

}  // namespace ident
