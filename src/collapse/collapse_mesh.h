// The mesh the collapse engine edits (internal): positions and normals, faces around vertices,
// neighbours with their edge ids, and the flags that restrict collapses (boundary, locked,
// crease). The engine, both cost models, the placement and the vetoes read it; only collapse()
// changes it. docs/method.md#the-collapse-engine.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "pnsimp/mesh.h"
#include "util/huge_page_allocator.h"

namespace pnsimp {

/// A vertex pair (indices of one mesh).
using EdgePair = std::array<std::uint32_t, 2>;

/// What makes an input edge a crease that collapses must keep (docs/method.md#creases).
struct CreaseRules {
    double angle_deg = 0;        ///< the dihedral rule's angle; 0 = no creases
    std::size_t min_edges = 5;   ///< crease lines of fewer input edges are dropped
    double min_length = 0;       ///< ... and lines shorter than this (model units)
    double max_mean_turn_deg = 0;  ///< ... and lines turning more on average (0: any)
    /// Attribute seams (vertex pairs of the input): kept as creases are, but not creases of the
    /// surface (input_creases() and extract_creases() leave them out).
    std::vector<EdgePair> seams;
};

class CollapseMesh {
public:
    struct Neighbor {
        std::uint32_t v;     // the other end
        std::uint32_t edge;  // edge id: an index into per-edge arrays
    };

    /// `mesh` without degenerate faces; `normals` empty or #V unit normals, carried through the
    /// collapses. Non-manifold edges and vertices are locked. `progress` (at 0) is asked between
    /// the build's steps (a second each on millions of faces); false stops it with Error(Cancelled).
    /// `threads` as EngineConfig's (1 in a tile, which runs beside the others).
    CollapseMesh(const TriangleMesh& mesh, std::vector<Vec3> normals, const CreaseRules& creases,
                 const std::function<bool(double)>& progress = {}, int threads = 0);

    std::size_t num_edges() const { return num_edges_; }
    std::size_t faces() const { return faces_; }        ///< alive
    std::size_t vertices() const { return vertices_; }  ///< alive
    std::size_t locked_vertices() const;
    bool has_creases() const { return creases_on_; }

    /// The id of edge (a, b), or UINT32_MAX if they are not neighbours.
    std::uint32_t edge_id(std::uint32_t a, std::uint32_t b) const {
        for (const Neighbor& n : neighbors[a])
            if (n.v == b) return n.edge;
        return UINT32_MAX;
    }
    bool is_crease(std::uint32_t a, std::uint32_t b) const {
        // No neighbour search on the hot path when creases are off (the default).
        return creases_on_ && crease_edge[edge_id(a, b)] != 0;
    }
    /// Whether v may be merged away: a vertex inside a crease line slides along it, the loose end
    /// of a line retreats along it, corners (three or more crease edges) and locked vertices stay.
    bool removable(std::uint32_t v, bool along_crease) const {
        if (locked[v]) return false;
        const unsigned d = crease_degree[v];
        return d == 0 || ((d == 1 || d == 2) && along_crease);
    }
    /// Whether v's position may not change (a collapse onto it keeps it where it is).
    bool pinned(std::uint32_t v, bool pin_boundary) const {
        return locked[v] || crease_degree[v] > 0 || (pin_boundary && boundary[v]);
    }
    /// docs/method.md#the-merged-normal: normalize(n_a + n_b); where that sum nearly vanishes, the
    /// area-weighted normal of the faces around the edge (plain_merge tells which).
    Vec3 merged_normal(std::uint32_t a, std::uint32_t b) const;
    static bool plain_merge(const Vec3& sum) { return squared_norm(sum) > 1e-8; }

    /// A fresh round of `mark`: a vertex v is marked in it when mark[v] == the returned value.
    std::uint32_t next_mark() { return ++mark_round_; }

    /// An edge (gone, p) that a collapse merged into the existing (keep, p).
    struct MergedEdge {
        std::uint32_t into, from;
    };
    /// Merges `gone` into `keep` at `position` with `normal`: the faces on the edge disappear,
    /// gone's other faces and edges pass to keep. Returns the edges merged into keep's, in gone's
    /// neighbour order (valid until the next call); their ids are no longer in use.
    const std::vector<MergedEdge>& collapse(std::uint32_t keep, std::uint32_t gone, const Vec3& position,
                                            const Vec3& normal);

    /// The current mesh, compacted (vertices and faces in their original order), with the
    /// carried normals (none if given none).
    TriangleMesh extract() const;
    /// The input's crease edges after pruning (input indices), and the current ones in the
    /// indices of extract() (seams not among them).
    const std::vector<EdgePair>& input_creases() const { return input_creases_; }
    std::vector<EdgePair> extract_creases() const;

    // The state, read by the engine, the cost models, the placement and the vetoes.
    BigVector<Vec3> pos, normal;
    BigVector<Vec3> region_normal;  ///< Σ 2·area·n of the input faces merged into each vertex
    BigVector<Triangle> tri;
    BigVector<char> face_alive, vertex_alive, locked, boundary;
    static constexpr char kCrease = 1, kSeam = 2;
    BigVector<char> crease_edge;            ///< per edge id: kCrease | kSeam, 0 for neither
    BigVector<std::uint8_t> crease_degree;  ///< crease edges at each vertex (capped at 255)
    std::vector<std::vector<std::uint32_t>> vertex_faces;
    std::vector<std::vector<Neighbor>> neighbors;
    BigVector<std::uint32_t> mark;  ///< scratch marks per vertex (next_mark)
    /// Empty, or per vertex: 1 where no collapse may touch the vertex, neither removing nor
    /// keeping it (set before the cost model is built). A tile's vertices shared with other tiles
    /// are frozen, so that its run changes nothing another tile sees (docs/method.md#tiles).
    BigVector<char> frozen;
    bool is_frozen(std::uint32_t v) const { return !frozen.empty() && frozen[v]; }

private:
    void update_crease_degree(std::uint32_t v);

    std::size_t num_edges_ = 0, faces_ = 0, vertices_ = 0;
    bool creases_on_ = false;
    std::vector<EdgePair> input_creases_;
    std::vector<std::uint32_t> dying_;  // scratch of collapse(): the faces on the collapsed edge
    std::vector<MergedEdge> merged_;    // its result
    std::uint32_t mark_round_ = 0;
};

}  // namespace pnsimp
