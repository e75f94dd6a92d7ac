#include "ident/error.h"

#include <cstdio>
#include <cstdlib>

namespace ident {
namespace internal {
namespace {

// Longest message kept whole; a longer one (a huge header or cell echoed
// back) keeps its start and end around a note of what was cut.
constexpr size_t kMaxMessageBytes = 1000;

// One printable line: control bytes (NUL, CR, escape sequences, newlines)
// are written as \xNN, so they cannot cut the message or drive a terminal.
std::string PrintableLine(const std::string& message) {
  std::string out;
  out.reserve(message.size());
  for (const char ch : message) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char escaped[5];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      out += escaped;
    } else {
      out.push_back(ch);
    }
  }
  if (out.size() > kMaxMessageBytes) {
    const size_t keep = kMaxMessageBytes / 2;
    out = out.substr(0, keep) + "[... " +
          std::to_string(out.size() - 2 * keep) + " bytes cut ...]" +
          out.substr(out.size() - keep);
  }
  return out;
}

}  // namespace

void ThrowInputError(const std::string& message) {
  throw InputError(PrintableLine(message));
}

void AbortOnBrokenInvariant(const char* condition, const char* file, int line) {
  std::fprintf(
      stderr, "%s:%d: internal error: '%s' failed\n", file, line, condition);
  std::abort();
}

}  // namespace internal
}  // namespace ident
