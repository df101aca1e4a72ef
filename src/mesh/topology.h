// The one mesh topology every module uses (internal): the unique undirected edges with the faces
// on them, the faces around each vertex, and the vertices whose faces do not form one fan.
#pragma once
#include <cstdint>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// Whether corner slot s of `faces` (3i + k: corner k to k + 1 of faces[i]) runs from the lower
/// vertex index to the higher: its face's orientation along the edge.
inline bool slot_runs_forward(const std::vector<Triangle>& triangles, const std::vector<std::uint32_t>& faces, std::uint32_t s) {
    const Triangle& t = triangles[faces[s / 3]];
    return t[s % 3] < t[(s % 3 + 1) % 3];
}

/// The unique edges of a mesh's non-degenerate faces. A face's corner slot 3i + k names the edge
/// from corner k to corner k + 1 of faces[i]. Edges are numbered in (lo, hi) order, so an edge id
/// depends on the triangles alone.
struct MeshEdges {
    std::vector<std::uint32_t> faces;      ///< the non-degenerate faces, in mesh order
    std::vector<std::uint64_t> edges;      ///< key lo << 32 | hi per edge, sorted
    std::vector<std::uint32_t> edge_of;    ///< per corner slot: its edge
    std::vector<std::uint32_t> edge_uses;  ///< per edge: how many slots name it (faces on it)
    /// Per edge: the first and the last slot naming it (UINT32_MAX if none; an edge of one face
    /// has it in edge_slot_a only): an interior edge's two faces are slot_a / 3 and slot_b / 3.
    std::vector<std::uint32_t> edge_slot_a, edge_slot_b;

    std::size_t num_edges() const { return edges.size(); }
    static std::uint32_t lo(std::uint64_t key) { return std::uint32_t(key >> 32); }
    static std::uint32_t hi(std::uint64_t key) { return std::uint32_t(key); }
    static std::uint64_t key(std::uint32_t a, std::uint32_t b) {
        return a < b ? std::uint64_t(a) << 32 | b : std::uint64_t(b) << 32 | a;
    }
    /// The id of edge (a, b), or UINT32_MAX if no face has it (binary search).
    std::uint32_t find(std::uint32_t a, std::uint32_t b) const;
    /// Whether slot s runs its edge from lo to hi (its face's orientation along the edge).
    bool slot_forward(const std::vector<Triangle>& triangles, std::uint32_t s) const {
        return slot_runs_forward(triangles, faces, s);
    }
};

/// Fills `out` from the triangles alone (positions are not needed): linear in their number, by
/// a counting sort of the slots on their lower end.
void enumerate_edges(const std::vector<Triangle>& triangles, MeshEdges& out);
inline MeshEdges mesh_edges(const std::vector<Triangle>& triangles) {
    MeshEdges e;
    enumerate_edges(triangles, e);
    return e;
}

/// What orienting needs of MeshEdges, in less than half its memory: per corner slot of the
/// non-degenerate faces (numbered as in MeshEdges), the slot of the other face on its edge where
/// exactly two faces have it, and UINT32_MAX where one or more than two do.
struct SlotPartners {
    std::vector<std::uint32_t> faces;    ///< the non-degenerate faces, in mesh order
    std::vector<std::uint32_t> partner;  ///< per slot 3i + k
};
SlotPartners slot_partners(const std::vector<Triangle>& triangles);

/// The faces around each vertex, as compressed rows: faces of v are faces[start[v] .. start[v+1]),
/// in face order.
struct VertexFaces {
    std::vector<std::uint32_t> start, faces;
    std::uint32_t begin(std::size_t v) const { return start[v]; }
    std::uint32_t end(std::size_t v) const { return start[v + 1]; }
    std::uint32_t count(std::size_t v) const { return start[v + 1] - start[v]; }
};
/// `num_vertices` rows; a face with a repeated corner is listed once per corner unless
/// `skip_degenerate`.
VertexFaces vertex_faces(const std::vector<Triangle>& triangles, std::size_t num_vertices, bool skip_degenerate);

/// 1 for a vertex whose non-degenerate incident triangles do not form one edge-connected fan.
/// On `threads` threads (0: all cores; 1 where the caller is one of several running at once, as
/// a tile is); the flags do not depend on it.
std::vector<char> non_manifold_vertex_flags(const TriangleMesh& mesh, int threads = 0);

}  // namespace pnsimp
