// The edge-collapse engine (internal; docs/method.md#the-collapse-engine), shared by both
// metrics: a cost model (QemCost or PnCost) · the placement · veto-only legality filters · a
// stop condition · an observer (progress and the collapse log). One queue entry per edge,
// updated in place when its cost changes; ties broken on the vertex indices, so the same input
// always gives the same output.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "collapse/collapse_log.h"
#include "collapse/attribute_quadrics.h"
#include "collapse/collapse_mesh.h"
#include "collapse/indexed_heap.h"
#include "collapse/vetoes.h"
#include "pnsimp/tile_runner.h"

namespace pnsimp {

/// About this many input faces per tile of a tiled run (docs/method.md#tiles): a tile's engine
/// state (some 150 B per face for the PN metric) then stays within a few tens of MiB.
inline constexpr std::size_t kFacesPerTile = std::size_t(1) << 17;

struct EngineConfig {
    /// Stop condition: when #F ≤ face_target or #V ≤ vertex_target (0: as far as legal).
    std::size_t face_target = 0, vertex_target = 0;
    double max_normal_change_deg = 60;  ///< a collapse may turn a surviving face by at most this
    int threads = 0;                    ///< the initial costs; the result does not depend on it
    bool record_log = false;            ///< keep every collapse (CollapseLog) for replays
    /// Called about every 1 % of the collapses with the fraction done; false cancels (Error(Cancelled)).
    std::function<bool(double)> progress;
    /// The input's attributes per face corner (empty width: none) and the weight of their error
    /// in the cost (docs/method.md#attribute-quadrics).
    const CornerAttributes* attributes = nullptr;
    double attribute_weight = 1;
    /// Inputs of two tiles' worth or more run in tiles of about this many faces where they can
    /// (collapse/tiles.h, docs/method.md#tiles); 0: one run over the whole mesh.
    std::size_t faces_per_tile = kFacesPerTile;
    /// Where those tiles run (pnsimp/tile_runner.h); null: on `threads` threads of this process.
    const TileRunner* tile_runner = nullptr;
};

/// Whether `config` adds the attributes' error to the collapse cost (AttributeQuadrics).
inline bool has_attribute_costs(const EngineConfig& config) {
    return config.attributes && config.attributes->width > 0 && config.attribute_weight > 0;
}

enum class EngineStop { Target, NoLegalCollapse };

struct EngineStats {
    std::size_t collapses = 0;
    // Candidates popped from the queue and refused, by reason.
    std::size_t rejected_link = 0, rejected_flip = 0, rejected_boundary = 0, rejected_locked = 0;
    double max_cost = 0;  ///< largest (weighted) cost accepted, in the engine's units²
    double time_queue = 0, time_collapse = 0;  ///< s
    EngineStop stop = EngineStop::Target;
};

template <class Cost>
class CollapseEngine {
public:
    CollapseEngine(CollapseMesh& mesh, Cost& cost, const EngineConfig& config);
    /// Collapses until the stop condition holds or no legal collapse is left.
    EngineStats run();
    /// Every collapse run, in order, with EngineConfig::record_log.
    const CollapseLog& log() const { return log_; }
    CollapseLog take_log() { return std::move(log_); }

private:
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
        bool keep_a = true;
    };
    Candidate evaluate(std::uint32_t a, std::uint32_t b, std::uint32_t edge) const;
    void push_edges_of(const std::vector<std::uint32_t>& vertices);

    CollapseMesh& m_;
    Cost& cost_;
    const EngineConfig& config_;
    const VetoRules rules_;
    IndexedHeap<Entry, EntryAfter> heap_;  // one entry per edge id that may collapse
    std::vector<typename IndexedHeap<Entry, EntryAfter>::Node> pushes_;  // scratch of push_edges_of()
    CollapseLog log_;
    std::optional<AttributeQuadrics> attributes_;  // with EngineConfig::attributes
};

class QemCost;
class PnCost;
extern template class CollapseEngine<QemCost>;
extern template class CollapseEngine<PnCost>;

}  // namespace pnsimp

namespace pnsimp {

struct QemCostConfig;
struct PnCostConfig;

/// One engine run, and what the pipeline keeps of it once the engine is gone.
struct CollapseResult {
    TriangleMesh mesh;               ///< CollapseMesh::extract()
    std::vector<EdgePair> creases;   ///< its crease edges, in its indices
    std::vector<EdgePair> input_creases;  ///< the input's, after pruning (input indices)
    CollapseLog log;                 ///< with EngineConfig::record_log
    EngineStats stats;
    std::size_t locked_vertices = 0;
};

/// Runs the engine on `mesh` (normalised, no degenerate faces) with flat QEM's cost model.
/// `release`, if given, is cleared once the engine holds its own copy (one copy less at the peak).
CollapseResult collapse_qem(const TriangleMesh& mesh, std::vector<Vec3> normals, const CreaseRules& creases,
                            const EngineConfig& config, const QemCostConfig& cost, TriangleMesh* release = nullptr);
/// The same with the paper's PN metric (`normals`: #V unit normals; `weights`: empty or #V).
CollapseResult collapse_pn(const TriangleMesh& mesh, std::vector<Vec3> normals, std::vector<double> weights,
                           const CreaseRules& creases, const EngineConfig& config, const PnCostConfig& cost,
                           TriangleMesh* release = nullptr);

}  // namespace pnsimp
