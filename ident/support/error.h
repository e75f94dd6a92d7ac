#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace ident {

/// Bad user input: a file, a field or an option that cannot be used. The
/// message names where (file, line, field), what was expected and what was
/// found, on one line.
class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& message)
      : std::invalid_argument(message) {}
};

namespace internal {

[[noreturn]] void ThrowInputError(const std::string& message);
[[noreturn]] void AbortOnBrokenInvariant(const char* condition,
                                         const char* file,
                                         int line);

// Concatenates any streamable values into one string.
template <typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}

}  // namespace internal
}  // namespace ident

/// Always-on check of user input (never compiled out, unlike assert): throws
/// ident::InputError with the streamed message parts when cond is false.
#define IDENT_THROW_UNLESS(cond, ...)              \
  do {                                             \
    if (!(cond)) {                                 \
      ::ident::internal::ThrowInputError(          \
          ::ident::internal::StrCat(__VA_ARGS__)); \
    }                                              \
  } while (false)

/// Always-on check of a programming invariant: aborts with the location.
#define IDENT_DEMAND(cond)                                                  \
  do {                                                                      \
    if (!(cond)) {                                                          \
      ::ident::internal::AbortOnBrokenInvariant(#cond, __FILE__, __LINE__); \
    }                                                                       \
  } while (false)
