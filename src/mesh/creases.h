// Creases (internal; docs/method.md#creases): where they are found on a mesh, the sectors of faces
// between them, and how a base mesh stores them as split vertices, as real-time assets store hard
// edges. The one place that decides what a crease is.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/topology.h"

namespace pnsimp {

/// Per edge of `edges`: 1 for an interior edge (exactly two faces) whose two faces' unit normals
/// differ by more than `angle_deg` (the dihedral rule), 0 otherwise. angle_deg ≤ 0: none.
std::vector<char> dihedral_creases(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                   const MeshEdges& edges, double angle_deg);

/// Crease lines (chains of crease edges through vertices with exactly two, between loose ends
/// and corners) of fewer than `min_edges` edges, shorter than `min_length`, or, with
/// `max_mean_turn_deg` > 0, turning by more than that on average where two of its edges meet,
/// are unflagged in `crease` (per edge of `edges`), repeatedly, as dropping a line can join the
/// ones it met into one. A scan's sharp folds, its noise and a fillet's badly shaped triangles
/// make short or zigzag lines; features make long ones that run straight or bend smoothly
/// (docs/method.md#creases). Nothing is pruned with min_edges < 2, min_length 0 and no turn rule.
struct CreaseLineRule {
    std::size_t min_edges = 0;
    double min_length = 0;
    double max_mean_turn_deg = 0;  ///< 0: any
};
void prune_crease_lines(const std::vector<Vec3>& positions, const MeshEdges& edges, std::vector<char>& crease,
                        const CreaseLineRule& rule);

/// The side of an equilateral triangle whose area is the mesh's total area over `faces`: the
/// edge length of a base of that many faces (crease lines shorter than a few of them are
/// features the base cannot draw). 0 for faces = 0.
double equilateral_edge_length(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                               double faces);

/// Sectors: the corner slots 3i + k of `edges`' faces joined across interior edges (two faces)
/// whose `crease` flag (per edge) is 0, at both of the edge's ends. Returns per slot the angle-
/// weighted sum of the unit face normals of its sector (summed in slot order); `root`, if given,
/// gets per slot one slot of its sector, the same for all of them.
std::vector<Vec3> sector_normal_sums(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                     const MeshEdges& edges, const std::vector<char>& crease,
                                     std::vector<std::uint32_t>* root = nullptr);

/// x, then y, then z: the order in which the two sides of a split crease are evaluated, from
/// their lesser end, so that their points coincide bit for bit.
inline bool position_less(const Vec3& a, const Vec3& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
}

/// Split creases: per edge, the edge on the other side of a crease stored as split vertices
/// (UINT32_MAX if none). Such a pair is two edges of one face each whose ends are distinct
/// vertices at the same two positions, with different normals at one end at least; three or
/// more edges at the same positions (a non-manifold seam) are left open. `normals`: one per vertex.
std::vector<std::uint32_t> split_crease_twins(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                              const MeshEdges& edges);

/// Splits every vertex of `mesh` that lies on one of the `creases` (vertex pairs, each an
/// interior edge of two faces) into one copy per sector (the faces around it between crease
/// edges), at bit-identical positions. Every copy gets its sector's angle-weighted face normal;
/// the first sector keeps the vertex's index, the others are appended. A vertex with a single
/// sector (the loose end of a crease) is left as it is. `mesh` must carry normals. Returns the
/// number of vertices added.
std::size_t split_creases(TriangleMesh& mesh, const std::vector<std::array<std::uint32_t, 2>>& creases);

}  // namespace pnsimp
