// Payload YAML: a file either loads into the ten inertial parameters of a
// body, or is refused with an InputError.
#include "ident/model/model_file.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".yaml");
  try {
    ident::LoadPayloadFile(path);
  } catch (const ident::InputError&) {
  }
  return 0;
}
