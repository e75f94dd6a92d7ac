// Log CSV under the UArm II model: read whole, with the formats identify
// offers (the first byte picks degrees, motor side, a sample period), then
// filtered and differentiated as identify does. Refusals are InputErrors;
// what is read is finite.
#include <cstdlib>

#include "ident/logs/log_preparation.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  static const ident::RobotModel model =
      ident::LoadRobotModel(IDENT_DATASETS_DIR "/uarm2/model.yaml");
  if (size == 0) return 0;
  const std::uint8_t flags = data[0];
  const std::string path = ident::fuzz::WriteInput(data + 1, size - 1, ".csv");
  ident::LogFormat format;
  format.degrees = flags & 1;
  format.motor_side = flags & 2;
  if (flags & 4) format.sample_period = 0.01;
  try {
    const ident::JointLog log = ident::ReadJointLog(path, model, format);
    if (!log.q.allFinite() || !log.tau.allFinite()) std::abort();
    if (flags & 8) {
      ident::PreparationOptions options;
      options.cutoff_hz = 5.0;
      ident::PrepareLog(log, options);
    }
  } catch (const ident::InputError&) {
  }
  return 0;
}
