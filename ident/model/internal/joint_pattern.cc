#include "ident/model/internal/joint_pattern.h"

#include <fnmatch.h>

#include <algorithm>

#include "ident/support/error.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace internal {

std::vector<std::string> SelectJoints(const std::vector<std::string>& moving,
                                      const std::string& pattern,
                                      const std::string& path,
                                      const std::string& format) {
  if (pattern.empty()) return moving;
  std::vector<std::string> items;
  for (size_t at = 0; at <= pattern.size();) {
    const size_t end = std::min(pattern.find(',', at), pattern.size());
    items.push_back(pattern.substr(at, end - at));
    at = end + 1;
  }
  std::vector<std::string> picked;
  for (const std::string& item : items) {
    bool matched = false;
    for (const std::string& name : moving) {
      if (fnmatch(item.c_str(), name.c_str(), 0) != 0) continue;
      matched = true;
      if (std::find(picked.begin(), picked.end(), name) == picked.end()) {
        picked.push_back(name);
      }
    }
    IDENT_THROW_UNLESS(matched, path, ": --joints '", item, "': expected a "
                       "name or pattern matching moving joints of the ", format,
                       ", matched none", NearestNames(item, moving));
  }
  // In the order of `moving`, whatever order the pattern named them in.
  std::vector<std::string> ordered;
  for (const std::string& name : moving) {
    if (std::find(picked.begin(), picked.end(), name) != picked.end()) {
      ordered.push_back(name);
    }
  }
  return ordered;
}

}  // namespace internal
}  // namespace ident
