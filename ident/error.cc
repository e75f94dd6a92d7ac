#include "ident/error.h"

#include <cstdio>
#include <cstdlib>

namespace ident {
namespace internal {

void ThrowInputError(const std::string& message) { throw InputError(message); }

void AbortOnBrokenInvariant(const char* condition, const char* file, int line) {
  std::fprintf(
      stderr, "%s:%d: internal error: '%s' failed\n", file, line, condition);
  std::abort();
}

}  // namespace internal
}  // namespace ident
