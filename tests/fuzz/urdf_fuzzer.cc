// URDF: a file either loads into a chain or is refused with an InputError.
#include <cstdlib>

#include "ident/dynamics/kinematics.h"
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".urdf");
  try {
    const ident::RobotModel model = ident::LoadRobotModel(path);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_joints());
    ident::ForwardKinematics(model, zero);
  } catch (const ident::InputError&) {
  }
  return 0;
}
