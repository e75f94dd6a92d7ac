// Model YAML: a file either loads into a model whose dynamics evaluate
// (under the sanitizers: without undefined behaviour), or is refused with an
// InputError.
#include "ident/dynamics/dynamics.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".yaml");
  try {
    const ident::RobotModel model = ident::LoadRobotModel(path);
    const int n = model.num_joints();
    if (model.parameters() && n <= 32) {
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
      ident::InverseDynamics(model, *model.parameters(), zero, zero, zero);
    }
  } catch (const ident::InputError&) {
  }
  return 0;
}
