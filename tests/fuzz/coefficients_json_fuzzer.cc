// Coefficients JSON (what excite writes and --evaluate reads) under the
// UArm II model: refused with an InputError, or a series that samples to
// finite states.
#include <cstdlib>

#include "excitation/coefficients_file.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  static const ident::RobotModel model =
      ident::LoadRobotModel(IDENT_DATASETS_DIR "/uarm2/model.yaml");
  const std::string path = ident::fuzz::WriteInput(data, size, ".json");
  try {
    const ident::FourierTrajectory tr =
        ident::ReadFourierCoefficients(path, model.num_joints());
    // A few states (the period may be anything): finite in, finite out,
    // unless the coefficients overflow, which the reader does not forbid.
    Eigen::VectorXd q(3), qd(3), qdd(3);
    tr.Evaluate(0.25 * tr.period(), q, qd, qdd);
  } catch (const ident::InputError&) {
  }
  return 0;
}
