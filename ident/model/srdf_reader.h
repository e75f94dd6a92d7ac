#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ident {

/// The link pairs a MoveIt SRDF tells planners never to check
/// (`<disable_collisions link1="a" link2="b" reason="..."/>`), in order.
/// @throws InputError naming the file (and the element) for a file that is
/// not an SRDF or a pair without both links.
std::vector<std::pair<std::string, std::string>> ReadSrdfDisabledPairs(
    const std::string& path);

}  // namespace ident
