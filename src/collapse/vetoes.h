// The legality filters of a collapse (internal; docs/method.md#vetoes): they only refuse.
#pragma once
#include <cstdint>

#include "collapse/collapse_mesh.h"

namespace pnsimp {

enum class Veto { None, Link, Boundary, Flip, Locked };

struct VetoRules {
    double cos_max_change = 0.5;  ///< a surviving face may turn by at most this angle's cosine
    double cos_max_region = 0;    ///< ... and stay within this cone of the input region it stands for
    bool normal_side = false;     ///< the new vertex's normal must stay on the outer side of its faces (PN)
};

/// Why collapsing (a, b) to `position` (with `normal`, for normal_side) is refused, or None:
/// both ends must stay (Locked; an edge with a frozen end is never queued); a non-manifold edge, or the link condition (the common
/// neighbours of a and b are exactly the edge's opposite vertices, and the result keeps enough
/// neighbours) fails (Link); two boundaries would be joined through the interior (Boundary); a
/// surviving face would lose its area, turn too far, leave its input region's cone or, with
/// normal_side, face away from the normal (Flip).
Veto veto(const CollapseMesh& m, std::uint32_t a, std::uint32_t b, const Vec3& position, const Vec3& normal,
          const VetoRules& rules);

}  // namespace pnsimp
