#include "tasks/internal/identify_setup.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ident/model/model_file.h"
#include "ident/support/internal/atomic_file.h"
#include "ident/support/internal/input_file.h"

namespace fs = std::filesystem;

namespace ident {
namespace internal {
namespace {

// --savitzky-golay WINDOW,DEGREE: derivatives by that filter.
void ApplySavitzkyGolay(IdentifyTaskOptions* options) {
  if (options->savitzky_golay.empty()) return;
  PreparationOptions& preparation = options->estimation.preparation;
  preparation.method = DerivativeMethod::kSavitzkyGolay;
  // Both whole numbers, read in full (sscanf's %d would take "1e300" as 1
  // and overflow on 2^63).
  const std::string& text = options->savitzky_golay;
  const size_t comma = text.find(',');
  int window = 0, degree = 0;
  auto whole = [&](size_t from, size_t to, int* value) {
    const auto [end, error] =
        std::from_chars(text.data() + from, text.data() + to, *value);
    return error == std::errc() && end == text.data() + to && from < to;
  };
  IDENT_THROW_UNLESS(comma != std::string::npos &&
                         whole(0, comma, &window) &&
                         whole(comma + 1, text.size(), &degree),
                     "--savitzky-golay: expected WINDOW,DEGREE (two whole "
                     "numbers), got '", text, "'");
  // q'' is the second derivative of the fitted polynomial.
  IDENT_THROW_UNLESS(degree >= 2 && window % 2 == 1 && window > degree,
                     "--savitzky-golay: expected a degree >= 2 and an odd "
                     "window larger than it, got ", window, ",", degree);
  preparation.savitzky_golay_window = window;
  preparation.savitzky_golay_degree = degree;
  preparation.derive_rates = true;
}

// The preset or format file first, then what the options given say.
void ResolveFormat(const RobotModel& model, IdentifyTaskOptions* options) {
  if (options->log_format.empty()) return;
  const LogFormat given = options->format;
  LogFormat& format = options->format;
  format = LoadLogFormat(options->log_format, model.num_joints(), format);
  if (options->Given("--sample-period")) {
    format.sample_period = given.sample_period;
  }
  if (options->Given("--time-column")) format.time_column = given.time_column;
  if (options->Given("--position-columns")) {
    format.position_pattern = given.position_pattern;
  }
  if (options->Given("--torque-columns")) {
    format.torque_pattern = given.torque_pattern;
  }
  if (options->Given("--current-columns")) {
    format.current_pattern = given.current_pattern;
  }
  if (options->Given("--torque-constants")) {
    format.torque_constants = given.torque_constants;
  }
}

}  // namespace

std::string FindModel(const std::string& given, const std::string& log_path) {
  if (!given.empty()) return given;
  // A bag folder's model may sit in it.
  std::error_code error;
  if (fs::is_directory(log_path, error) &&
      fs::exists(fs::path(log_path) / "model.yaml")) {
    return (fs::path(log_path) / "model.yaml").string();
  }
  const fs::path dir = fs::path(log_path).parent_path();
  if (fs::exists(dir / "model.yaml")) return (dir / "model.yaml").string();
  const fs::path sidecar = fs::path(log_path).replace_extension(".json");
  if (fs::exists(sidecar)) {
    // Read as every input is (a cut-short commit of the log and its
    // sidecar is put back whole first).
    const nlohmann::json j =
        nlohmann::json::parse(ReadSmallFile(sidecar.string()), nullptr, false);
    if (j.is_object() && j.contains("model") && j["model"].is_string()) {
      const fs::path model(j["model"].get<std::string>());
      return (model.is_absolute() ? model : dir / model).string();
    }
  }
  throw InputError(log_path +
                   ": expected a model (--model, model.yaml beside the log, "
                   "or a sidecar naming one), found none");
}

IdentifySetup SetUpIdentify(IdentifyTaskOptions* options,
                            const RobotModel* loaded) {
  ApplySavitzkyGolay(options);
  IdentifySetup setup =
      loaded ? IdentifySetup{options->model.empty() ? loaded->source()
                                                    : options->model,
                             *loaded}
             : [&] {
                 const std::string path =
                     FindModel(options->model, options->logs.front());
                 ModelLoadOptions load = LoadOptions(options->chain);
                 return IdentifySetup{path, LoadRobotModel(path, load)};
               }();
  ResolveFormat(setup.model, options);
  return setup;
}

void CommitReport(const std::string& output_folder,
                  const nlohmann::json& report,
                  const std::string& html,
                  const std::vector<AtomicFileWriter*>& files) {
  if (output_folder.empty()) {
    if (!files.empty()) CommitTogether(files);
    return;
  }
  OutputFolder folder(output_folder);
  folder.Write("report.json", report.dump(2) + "\n");
  folder.Write("report.html", html);
  CommitTogether(files, &folder);
}

void CheckOutputs(const std::string& output_folder,
                  const std::vector<std::string>& exports,
                  const std::vector<std::string>& inputs) {
  std::vector<std::string> outputs;
  if (!output_folder.empty()) {
    outputs = {output_folder + "/report.json", output_folder + "/report.html"};
  }
  outputs.insert(outputs.end(), exports.begin(), exports.end());
  for (const std::string& out : outputs) {
    if (out.empty()) continue;
    CheckNotAnInput(out, inputs);
    // A folder (or device, FIFO) by an output's name is the user's: the
    // commit would replace it with everything in it.
    CheckOutputPath(out);
  }
  IDENT_THROW_UNLESS(
      output_folder.empty() || !fs::exists(output_folder) ||
          fs::is_directory(output_folder),
      output_folder,
      ": expected an output folder or a new path, got a file that is not a "
      "folder");
}

}  // namespace internal
}  // namespace ident
