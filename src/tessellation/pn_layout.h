// The face/edge layout of a base mesh's PN surface, shared by the tessellator and the fit:
// unique edges, which of them are creases (SPEC §7) and the normal each face corner uses.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "pnsimp/triangle_mesh.h"

namespace pnsimp {

struct PNLayout {
    std::vector<std::uint32_t> faces;     ///< the non-degenerate faces of the base mesh
    std::vector<std::uint64_t> edges;     ///< their unique undirected edges, key lo << 32 | hi, sorted
    std::vector<std::uint32_t> edge_of;   ///< per corner slot 3i + k: the edge (t[k], t[k+1]) of faces[i]
    std::vector<char> crease;             ///< per edge: crease (straight boundary cubic)
    std::vector<char> on_crease;          ///< per vertex: on a crease (its corners use sector normals)
    std::vector<Vec3> corner_normal;      ///< per corner slot: the normal its patch uses

    std::array<bool, 3> straight(std::size_t i) const {
        return {bool(crease[edge_of[3 * i]]), bool(crease[edge_of[3 * i + 1]]), bool(crease[edge_of[3 * i + 2]])};
    }
};

/// Faces, edges and edge_of only (no normals needed); this order defines the tessellation's layout.
void enumerate_edges(const TriangleMesh& base, PNLayout& layout);

/// The full layout. `base` must carry normals. crease_angle_deg ≤ 0: no creases, every corner
/// uses its vertex normal. Otherwise an interior edge with exactly two faces whose normals differ
/// by more than the angle is a crease, and at a vertex on a crease each corner uses the angle-
/// weighted normal of its sector (the faces between two creases).
PNLayout pn_layout(const TriangleMesh& base, double crease_angle_deg);

/// The part of pn_layout that depends on positions and normals (creases, corner normals), on a
/// layout whose faces and edges `enumerate_edges` made for the same connectivity: what changes
/// when vertices move but the triangles stay (the fit's iterations).
void refresh_layout(const TriangleMesh& base, double crease_angle_deg, PNLayout& layout);

}  // namespace pnsimp
