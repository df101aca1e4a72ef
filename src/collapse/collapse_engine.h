// The edge-collapse engine shared by both metrics (internal). SPEC §5.
// Cost model (QEM or PN) · placement (quadric minimiser, or a locked end) · veto-only legality
// (link condition, boundary, normal change) · stop condition · progress callback.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "collapse/indexed_heap.h"
#include "math/quadric.h"
#include "util/huge_page_allocator.h"
#include "pnsimp/simplify.h"

namespace pnsimp {

class CollapseEngine {
public:
    /// `mesh` in normalised coordinates (centred, unit bounding-box diagonal), no degenerate
    /// faces; `normals` #V unit normals (PN metric; QEM: carried to the output if given, or
    /// empty); `weights` #V feature weights or empty.
    CollapseEngine(const TriangleMesh& mesh, std::vector<Vec3> normals, std::vector<double> weights,
                   const SimplifyOptions& options, SimplifyStats& stats);

    /// Runs collapses until `face_target` / `vertex_target` is reached or nothing legal is left.
    void run(std::size_t face_target, std::size_t vertex_target);

    /// Unweighted cost v̂ᵀ Q v̂ of collapsing edge (a, b) to `position` under the current state
    /// (for tests that check the metric against an independent evaluation).
    double cost_at(std::uint32_t a, std::uint32_t b, const Vec3& position) const;

    /// The current mesh, compacted (vertices and faces in their original order), with the
    /// engine's normals (none if it was given none).
    TriangleMesh extract() const;

    /// A vertex pair (indices of one mesh).
    using EdgePair = std::array<std::uint32_t, 2>;
    /// The input's crease edges (SPEC §7; none with the crease angle off), in input indices.
    const std::vector<EdgePair>& input_creases() const { return input_creases_; }
    /// The crease edges of the current mesh, in the indices of extract().
    std::vector<EdgePair> extract_creases() const;

    /// One collapse as run: `gone` merged into `keep`, which moved to position with normal.
    struct Record {
        std::uint32_t keep, gone;
        Vec3 position, normal;
    };
    /// PN: keep each edge's midpoint sum Q_w between evaluations and update it, after a
    /// collapse, by the terms of the two vertices that changed (on by default; set before run()).
    /// Off, every evaluation sums all its terms again; tests compare the two.
    void cache_midpoint_terms(bool on) { cache_midpoint_terms_ = on; }
    /// PN, for tests: the number of edges whose Q_w is cached, and the largest difference of a
    /// cached Q_w's coefficients from its sum computed again, relative to that sum's trace.
    struct CacheCheck {
        std::size_t cached = 0;
        double max_relative_error = 0;
    };
    CacheCheck check_midpoint_cache() const;

    /// Record every collapse of run() in log() (off by default: a record per collapse is ~56
    /// bytes, a fifth of the engine's memory on a large mesh, and only replays need it).
    void record_log(bool on) { record_log_ = on; }
    /// Every collapse run so far, in order, if record_log(true) was set before run().
    const std::vector<Record>& log() const { return log_; }
    /// The mesh after the first k collapses of `log` applied to `start` (the engine's input,
    /// with its normals): the same mesh extract() gave at that point, without re-running costs.
    /// With `creases`: also maps those edges of `start` (input_creases()) to the result's
    /// indices, into `creases_out` (an edge whose ends merged is gone), as extract_creases() does.
    static TriangleMesh replay(const TriangleMesh& start, const std::vector<Record>& log, std::size_t k,
                               const std::vector<EdgePair>* creases = nullptr, std::vector<EdgePair>* creases_out = nullptr);

private:
    struct Neighbor {
        std::uint32_t v;     // the other end
        std::uint32_t edge;  // index into edge_quadric_
    };
    struct Entry {
        double cost;
        std::uint32_t a, b;  // a < b
    };
    struct EntryAfter {  // min-heap on cost, then the vertex indices: a total order
        bool operator()(const Entry& x, const Entry& y) const {
            if (x.cost != y.cost) return x.cost > y.cost;
            if (x.a != y.a) return x.a > y.a;
            return x.b > y.b;
        }
    };
    struct Candidate {
        double cost = 0;
        Vec3 position, normal;
        bool keep_a = true;  // which end stays (the other is removed)
    };
    enum class Veto { None, Link, Boundary, Flip, Locked };

    void build_adjacency(const TriangleMesh& mesh);
    void build_quadrics();
    std::uint32_t edge_id(std::uint32_t a, std::uint32_t b) const;
    // `edge`: the id of (a, b), to use and fill its cached Q_w (UINT32_MAX: sum it, cache nothing).
    Candidate evaluate(std::uint32_t a, std::uint32_t b, std::uint32_t edge = UINT32_MAX) const;
    Quadric collapse_quadric(std::uint32_t a, std::uint32_t b, const Vec3& normal,
                             std::uint32_t edge = UINT32_MAX) const;
    Quadric midpoint_terms(std::uint32_t a, std::uint32_t b, const Vec3& normal) const;
    void uncache_terms_of(std::uint32_t keep, std::uint32_t gone);
    void cache_terms_of(std::uint32_t keep);
    Veto check(std::uint32_t a, std::uint32_t b, const Candidate& c) const;
    void collapse(std::uint32_t keep, std::uint32_t gone, const Candidate& c);
    void push_edges_of(const std::vector<std::uint32_t>& vertices);
    Vec3 merged_normal(std::uint32_t a, std::uint32_t b) const;
    // Whether n1 + n2 = s is long enough for merged_normal to normalize it (else its fallback).
    static bool plain_merge(const Vec3& s) { return squared_norm(s) > 1e-8; }
    bool is_crease(std::uint32_t a, std::uint32_t b) const;
    bool removable(std::uint32_t v, bool along_crease) const;
    bool pinned(std::uint32_t v) const;  // its position may not change
    void update_crease_degree(std::uint32_t v);
    void prune_short_creases();

    const SimplifyOptions& opt_;
    const ResolvedLambda mix_;  // PN: λ and whether its terms are normalized
    SimplifyStats& stats_;
    BigVector<Vec3> pos_, normal_;
    BigVector<Vec3> region_normal_;  // Σ area·n of the input faces merged into each vertex
    BigVector<double> weight_;
    BigVector<Quadric> vertex_quadric_, edge_quadric_;
    // PN: per edge id, its Q_w as last summed and updated since (c = NaN: not cached). Written
    // by evaluate(), which the initial costs run in parallel, each on its own edges.
    mutable BigVector<Quadric> midpoint_cache_;
    bool cache_midpoint_terms_ = true;
    std::vector<std::uint32_t> ring_;  // scratch of the cache update: the collapsed edge's ring
    BigVector<Triangle> tri_;
    BigVector<char> face_alive_, vertex_alive_, locked_, boundary_;
    BigVector<char> crease_edge_;             // per edge id
    BigVector<std::uint8_t> crease_degree_;   // crease edges at each vertex (capped at 255)
    std::vector<EdgePair> input_creases_;
    std::vector<std::vector<std::uint32_t>> vertex_faces_;
    std::vector<std::vector<Neighbor>> neighbors_;
    BigVector<std::uint32_t> mark_;
    std::vector<std::uint32_t> dying_;  // scratch of collapse(): the faces on the collapsed edge
    std::vector<IndexedHeap<Entry, EntryAfter>::Node> pushes_;  // scratch of push_edges_of()
    std::uint32_t mark_round_ = 0;
    IndexedHeap<Entry, EntryAfter> heap_;  // one entry per edge id that may collapse
    std::vector<Record> log_;
    bool record_log_ = false;
    std::size_t faces_ = 0, vertices_ = 0;
    double cos_max_change_;
    double cos_max_region_;  // a face's turn from its vertices' input region: 90° (QEM), 75° (PN)
};

}  // namespace pnsimp
