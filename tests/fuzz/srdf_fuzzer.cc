// MoveIt SRDF: a file either gives its disabled link pairs, or is refused
// with an InputError.
#include "ident/model/srdf_reader.h"
#include "ident/support/error.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string path = ident::fuzz::WriteInput(data, size, ".srdf");
  try {
    ident::ReadSrdfDisabledPairs(path);
  } catch (const ident::InputError&) {
  }
  return 0;
}
