// Log-format YAML: a file either loads into a format for a 6-joint log, or
// is refused with an InputError.
#include "ident/logs/log_format.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".yaml");
  try {
    ident::LoadLogFormat(path, 6);
  } catch (const ident::InputError&) {
  }
  return 0;
}
