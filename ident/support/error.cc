#include "ident/support/error.h"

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
  for (size_t i = 0; i < message.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(message[i]);
    // A valid multi-byte UTF-8 sequence passes whole; a stray byte does not.
    const size_t extra = (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xe ? 2
                         : (c >> 3) == 0x1e                ? 3
                                                           : 0;
    bool sequence = extra > 0 && i + extra < message.size() + 1;
    for (size_t k = 1; sequence && k <= extra; ++k) {
      sequence = i + k < message.size() &&
                 (static_cast<unsigned char>(message[i + k]) >> 6) == 0x2;
    }
    if (sequence) {
      out.append(message, i, extra + 1);
      i += extra;
    } else if (c < 0x20 || c >= 0x7f) {
      char escaped[5];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      out += escaped;
    } else {
      out.push_back(static_cast<char>(c));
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
