// Placement of a collapse's new vertex (internal; docs/method.md#placement): the quadric's
// minimiser, or a half-edge collapse onto the end that may not move.
#pragma once
#include <cstdint>

#include "collapse/collapse_mesh.h"
#include "quadric/quadric.h"

namespace pnsimp {

struct Placement {
    Vec3 position;
    bool keep_a = true;  ///< which end stays (the other is removed)
};

/// Where collapsing (a, b) under quadric q puts the new vertex. Both ends free: the minimiser of
/// q nearest the edge's midpoint. One end pinned (locked, on a crease or corner, or on a boundary
/// with `pin_boundary`) or not removable: onto that end; both free to stay: the cheaper end.
/// Neither removable (the vetoes refuse it): a's position, so that the queue still has a cost.
inline Placement place(const CollapseMesh& m, const Quadric& q, std::uint32_t a, std::uint32_t b, bool pin_boundary) {
    const bool crease = m.is_crease(a, b);
    const bool ra = m.removable(a, crease), rb = m.removable(b, crease);
    Placement p;
    if (!ra && !rb) {
        p.position = m.pos[a];
    } else if (ra && rb && !m.pinned(a, pin_boundary) && !m.pinned(b, pin_boundary)) {
        p.position = minimize_quadric(q, 0.5 * (m.pos[a] + m.pos[b]));
    } else {
        const bool a_ok = rb && (m.pinned(a, pin_boundary) || !ra);  // a may stay
        const bool b_ok = ra && (m.pinned(b, pin_boundary) || !rb);
        p.keep_a = a_ok && (!b_ok || q.evaluate(m.pos[a]) <= q.evaluate(m.pos[b]));
        p.position = p.keep_a ? m.pos[a] : m.pos[b];
    }
    return p;
}

}  // namespace pnsimp
