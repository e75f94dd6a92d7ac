#pragma once

#include <vector>

#include "ident/model/capsule.h"
#include "ident/model/convex_hull.h"

namespace ident {

/// Volume of a capsule: its cylinder and its two half spheres.
double CapsuleVolume(const Capsule& c);

/// Tight capsules around a convex hull, in the hull's frame (body 0): one
/// of small volume (axis searched from the principal axes, radius traded
/// against length), or up to `max_pieces` along a long shape, each around
/// the hull cut by planes across that axis, when they save a fifth of the
/// volume. Every point of the hull lies in one of them.
std::vector<Capsule> FitCapsules(const ConvexHull& hull, int max_pieces = 3);

}  // namespace ident
