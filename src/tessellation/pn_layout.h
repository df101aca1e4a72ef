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
    std::vector<std::uint32_t> edge_uses; ///< per edge: how many corner slots name it (faces on it)
    /// Per edge: the first and the last slot naming it (UINT32_MAX if none; the same slot for an
    /// edge of one face is in slot_a only): an interior edge's two faces are slot_a / 3, slot_b / 3.
    std::vector<std::uint32_t> edge_slot_a, edge_slot_b;
    std::vector<char> crease;             ///< per edge: crease (straight boundary cubic)
    std::vector<char> on_crease;          ///< per vertex: on an angle-rule crease (its corners use sector normals)
    /// Per edge: the edge on the other side of a split crease (UINT32_MAX if none). A split
    /// crease is two edges of one face each whose ends are distinct vertices at the same two
    /// positions with different normals at one end at least: a crease stored as split vertices
    /// (split_creases, or a hard edge of an asset). Both are creases; the tessellator evaluates
    /// them from the same end so their points coincide bit for bit.
    std::vector<std::uint32_t> twin;
    std::vector<Vec3> corner_normal;      ///< per corner slot: the normal its patch uses

    std::array<bool, 3> straight(std::size_t i) const {
        return {bool(crease[edge_of[3 * i]]), bool(crease[edge_of[3 * i + 1]]), bool(crease[edge_of[3 * i + 2]])};
    }
};

/// x, then y, then z: the order in which a split crease is evaluated from its lesser end.
inline bool position_less(const Vec3& a, const Vec3& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
}

/// Faces, edges, edge_of and the edges' slots only, from the triangles alone (no positions or
/// normals needed); this order defines the tessellation's layout.
void enumerate_edges(const TriangleMesh& base, PNLayout& layout);

/// SPEC §7 sectors: the corner slots 3i + k of `layout`'s faces joined across interior edges (two
/// faces) whose `crease` flag (per layout edge) is 0, at both of the edge's ends. Returns per slot
/// the angle-weighted sum of the unit face normals of its sector (summed in slot order); `root`,
/// if given, gets per slot one slot of its sector, the same for all of them.
std::vector<Vec3> sector_normal_sums(const TriangleMesh& base, const PNLayout& layout, const std::vector<char>& crease,
                                     std::vector<std::uint32_t>* root = nullptr);

/// The full layout. `base` must carry normals. Split creases (see `twin`) are creases at any
/// angle. crease_angle_deg ≤ 0: no other creases, every corner uses its vertex normal. Otherwise
/// an interior edge with exactly two faces whose normals differ
/// by more than the angle is a crease, and at a vertex on a crease each corner uses the angle-
/// weighted normal of its sector (the faces between two creases).
PNLayout pn_layout(const TriangleMesh& base, double crease_angle_deg);

/// The part of pn_layout that depends on positions and normals (creases, corner normals), on a
/// layout whose faces and edges `enumerate_edges` made for the same connectivity: what changes
/// when vertices move but the triangles stay (the fit's iterations).
void refresh_layout(const TriangleMesh& base, double crease_angle_deg, PNLayout& layout);

}  // namespace pnsimp
