// The face/edge layout of a base mesh's PN surface, shared by the tessellator, the fit, flat
// patches and the PN export: the mesh's edges (mesh/topology.h), which of them are creases
// (docs/method.md#creases) and the normal each face corner uses.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/topology.h"

namespace pnsimp {

struct PNLayout : MeshEdges {
    std::vector<char> crease;             ///< per edge: crease (straight boundary cubic)
    std::vector<char> on_crease;          ///< per vertex: on an angle-rule crease (its corners use sector normals)
    /// Per edge: the edge on the other side of a split crease (UINT32_MAX if none;
    /// split_crease_twins). Both are creases; the tessellator evaluates them from the same end
    /// (position_less) so their points coincide bit for bit.
    std::vector<std::uint32_t> twin;
    std::vector<Vec3> corner_normal;      ///< per corner slot: the normal its patch uses

    std::array<bool, 3> straight(std::size_t i) const {
        return {bool(crease[edge_of[3 * i]]), bool(crease[edge_of[3 * i + 1]]), bool(crease[edge_of[3 * i + 2]])};
    }
};

/// The full layout. `base` must carry normals. Split creases (see `twin`) are creases at any
/// angle. crease_angle_deg ≤ 0: no other creases, every corner uses its vertex normal. Otherwise
/// the dihedral rule at that angle (dihedral_creases) adds creases, and at a vertex on one each
/// corner uses the angle-weighted normal of its sector (the faces between two creases).
PNLayout pn_layout(const TriangleMesh& base, double crease_angle_deg);

/// The part of pn_layout that depends on positions and normals (creases, corner normals), on a
/// layout whose edges enumerate_edges made for the same triangles: what changes when vertices
/// move but the triangles stay (the fit's iterations).
void refresh_layout(const TriangleMesh& base, double crease_angle_deg, PNLayout& layout);

}  // namespace pnsimp
