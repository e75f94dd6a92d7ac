// Trajectory CSV as simulate reads it (t, q, qd, qdd under the PUMA 560),
// then simulated in open loop: refused with an InputError, or finite
// torques (the cells are finite, the states of a real trajectory bounded).
#include <cstdlib>

#include "ident/logs/log_reader.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  static const ident::RobotModel model =
      ident::LoadRobotModel(IDENT_DATASETS_DIR "/puma560/model.yaml");
  const std::string path = ident::fuzz::WriteInput(data, size, ".csv");
  try {
    const ident::JointLog trajectory = ident::ReadJointLog(path, model);
    const ident::SimulatedLog result = ident::SimulateMeasurements(
        model, *model.parameters(), trajectory, {}, {});
    if (!result.log.tau.allFinite()) std::abort();
  } catch (const ident::InputError&) {
  }
  return 0;
}
