#pragma once

// The joints a --joints pattern picks from a tree (URDF or MJCF): what the
// two readers share.
#include <string>
#include <vector>

namespace ident {
namespace internal {

/// The names of `moving` that `pattern` picks, in the order of `moving`:
/// comma-separated names or shell patterns (`left_*`); all of them when the
/// pattern is empty.
/// @throws InputError "path: --joints 'ITEM': expected a name or pattern
/// matching moving joints of the FORMAT, matched none; nearest: ..." for an
/// item that picks none.
std::vector<std::string> SelectJoints(const std::vector<std::string>& moving,
                                      const std::string& pattern,
                                      const std::string& path,
                                      const std::string& format);

}  // namespace internal
}  // namespace ident
