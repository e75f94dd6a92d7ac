// The cells of a log line: trimmed, parsed as numbers, named for messages.
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ident/logs/internal/log_file.h"

namespace ident {
namespace internal {
namespace {

std::string_view TrimView(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
    text.remove_prefix(1);
  }
  while (!text.empty() &&
         (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

}  // namespace

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) {
    --e;
  }
  return std::string(s.substr(b, e - b));
}

bool ParseDouble(std::string_view text, double* value) {
  text = TrimView(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), *value);
  if (error == std::errc::result_out_of_range &&
      end == text.data() + text.size()) {
    // Below a double's range (1e-400): its nearest double, 0 or subnormal;
    // above it (1e400): refused.
    const std::string copy(text);
    errno = 0;
    const double rounded = std::strtod(copy.c_str(), nullptr);
    if (std::abs(rounded) < 1.0) {
      *value = rounded;
      return true;
    }
    return false;
  }
  return error == std::errc() && end == text.data() + text.size();
}

bool ParseInteger(std::string_view text, long long* value) {
  text = TrimView(text);
  if (text.empty()) return false;
  const auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

const char* RoleName(Role role) {
  switch (role) {
    case Role::kTime:
      return "time";
    case Role::kPosition:
      return "position";
    case Role::kVelocity:
      return "velocity";
    case Role::kAcceleration:
      return "acceleration";
    case Role::kTorque:
      return "torque";
    case Role::kCurrent:
      return "current";
    case Role::kJointName:
      return "joint name";
    case Role::kSkip:
      break;
  }
  return "unused";
}

std::string Unquote(const std::string& name) {
  if (name.size() < 2 || name.front() != '"' || name.back() != '"') {
    return name;
  }
  std::string out;
  for (size_t i = 1; i + 1 < name.size(); ++i) {
    out.push_back(name[i]);
    if (name[i] == '"' && name[i + 1] == '"') ++i;
  }
  return out;
}

}  // namespace internal
}  // namespace ident
