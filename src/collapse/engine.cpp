// The edge-collapse loop (docs/method.md#the-collapse-engine).
#include "collapse/engine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "collapse/placement.h"
#include "collapse/pn_cost.h"
#include "collapse/qem_cost.h"
#include "collapse/tiles.h"
#include "pnsimp/errors.h"
#include "util/parallel_ranges.h"
#include "util/progress_check.h"

namespace pnsimp {

template <class Cost>
CollapseEngine<Cost>::CollapseEngine(CollapseMesh& mesh, Cost& cost, const EngineConfig& config)
    : m_(mesh),
      cost_(cost),
      config_(config),
      rules_{std::cos(config.max_normal_change_deg * std::numbers::pi / 180.0), Cost::kRegionCos, Cost::kNormalSide},
      heap_(mesh.num_edges()) {
    if (has_attribute_costs(config))
        attributes_.emplace(mesh, *config.attributes, config.attribute_weight);
}

template <class Cost>
typename CollapseEngine<Cost>::Candidate CollapseEngine<Cost>::evaluate(std::uint32_t a, std::uint32_t b,
                                                                       std::uint32_t edge) const {
    Candidate c;
    c.normal = cost_.collapse_normal(a, b);
    const Quadric q = cost_.quadric(a, b, c.normal, edge);
    const Placement p = place(m_, q, a, b, Cost::kPinsBoundary);
    c.position = p.position;
    c.keep_a = p.keep_a;
    c.cost = cost_.scale(a, b, std::max(0.0, q.evaluate(c.position)));
    if (attributes_) c.cost += attributes_->cost(a, b, c.position);
    return c;
}

template <class Cost>
void CollapseEngine<Cost>::push_edges_of(const std::vector<std::uint32_t>& vs) {
    const std::uint32_t round = m_.next_mark();
    for (auto v : vs) m_.mark[v] = round;
    // The costs first, then the queue updates in the same order: a queue entry is a cache miss
    // on a large mesh, so each is fetched while the costs after it are computed.
    pushes_.clear();
    for (auto v : vs)
        for (const auto& n : m_.neighbors[v]) {
            if (m_.mark[n.v] == round && n.v < v) continue;  // pushed from the other end
            if (m_.is_frozen(v) || m_.is_frozen(n.v)) continue;  // never collapses: not queued
            heap_.prefetch_position(n.edge);
            pushes_.push_back({{0.0, std::min(v, n.v), std::max(v, n.v)}, n.edge});
        }
    for (std::size_t i = 0; i < pushes_.size(); ++i) {
        if (i + 1 < pushes_.size()) heap_.prefetch_entry(pushes_[i + 1].key);
        Entry& e = pushes_[i].e;
        e.cost = evaluate(e.a, e.b, pushes_[i].key).cost;
    }
    for (const auto& p : pushes_) heap_.set(p.key, p.e);
}

template <class Cost>
EngineStats CollapseEngine<Cost>::run() {
    using Clock = std::chrono::steady_clock;
    EngineStats st;
    auto t0 = Clock::now();
    cost_.start(config_.progress);
    // The set-up of a large mesh takes seconds: a cancel is seen between its steps.
    report_progress(config_.progress, 0.0, "simplification");
    // Initial costs, in parallel (each edge independent), then one heap.
    std::vector<typename IndexedHeap<Entry, EntryAfter>::Node> items;
    items.reserve(heap_.keys());
    for (std::uint32_t a = 0; a < m_.neighbors.size(); ++a)
        for (const auto& n : m_.neighbors[a])
            if (a < n.v && !m_.is_frozen(a) && !m_.is_frozen(n.v)) items.push_back({{0.0, a, n.v}, n.edge});
    parallel_ranges_in_slabs(
        items.size(), config_.threads, 1024, std::size_t(1) << 16, [&] { report_progress(config_.progress, 0.0, "simplification"); },
        [&](std::size_t lo, std::size_t hi) {
            for (std::size_t i = lo; i < hi; ++i) items[i].e.cost = evaluate(items[i].e.a, items[i].e.b, items[i].key).cost;
        });
    heap_.assign(std::move(items));
    st.time_queue = std::chrono::duration<double>(Clock::now() - t0).count();

    t0 = Clock::now();
    const std::size_t start_faces = m_.faces();
    const std::size_t total = start_faces > config_.face_target ? start_faces - config_.face_target : 1;
    std::size_t next_report = 0;
    auto last_report = Clock::now();
    std::vector<std::uint32_t> touched;
    st.stop = EngineStop::NoLegalCollapse;
    while (true) {
        if (m_.faces() <= config_.face_target || m_.vertices() <= config_.vertex_target) {
            st.stop = EngineStop::Target;
            break;
        }
        if (heap_.empty()) break;
        // The cheapest edge leaves the queue; if vetoed, it returns only when a collapse next
        // to it changes its cost.
        const auto [edge, e] = heap_.pop();
        const Candidate c = evaluate(e.a, e.b, edge);
        switch (veto(m_, e.a, e.b, c.position, c.normal, rules_)) {
            case Veto::None: break;
            case Veto::Link: ++st.rejected_link; continue;
            case Veto::Boundary: ++st.rejected_boundary; continue;
            case Veto::Flip: ++st.rejected_flip; continue;
            case Veto::Locked: ++st.rejected_locked; continue;
        }
        std::uint32_t keep = e.a, gone = e.b;
        if (!c.keep_a) std::swap(keep, gone);
        cost_.before_collapse(keep, gone);
        for (const CollapseMesh::MergedEdge& me : m_.collapse(keep, gone, c.position, c.normal)) {
            heap_.erase(me.from);
            cost_.merge_edge(me.into, me.from);
        }
        cost_.after_collapse(keep, gone);
        if (attributes_) attributes_->merge(keep, gone);
        if (config_.record_log) log_.push_back({keep, gone, c.position, c.normal});
        ++st.collapses;
        st.max_cost = std::max(st.max_cost, c.cost);
        touched.assign(1, keep);
        if constexpr (Cost::kTwoRing)
            for (const auto& n : m_.neighbors[keep]) touched.push_back(n.v);
        push_edges_of(touched);
        if (config_.progress) {
            // Every 1 % of the collapses, and at least every quarter second (a collapse near the
            // end of a large run can take milliseconds): a cancel is seen within that.
            const std::size_t done = start_faces - m_.faces();
            const bool due = done >= next_report ||
                             (st.collapses % 256 == 0 && Clock::now() - last_report > std::chrono::milliseconds(250));
            if (due) {
                next_report = done + std::max<std::size_t>(1, total / 100);
                last_report = Clock::now();
                if (!config_.progress(std::min(1.0, double(done) / double(total))))
                    throw Error(ErrorKind::Cancelled, "simplification cancelled");
            }
        }
    }
    st.time_collapse = std::chrono::duration<double>(Clock::now() - t0).count();
    return st;
}

template class CollapseEngine<QemCost>;
template class CollapseEngine<PnCost>;

}  // namespace pnsimp

namespace pnsimp {
namespace {

template <class Cost>
CollapseResult finish(CollapseMesh& mesh, Cost& cost, const EngineConfig& config) {
    CollapseResult r;
    r.locked_vertices = mesh.locked_vertices();
    CollapseEngine<Cost> engine(mesh, cost, config);
    r.stats = engine.run();
    r.mesh = mesh.extract();
    r.creases = mesh.extract_creases();
    r.input_creases = mesh.input_creases();
    r.log = engine.take_log();
    return r;
}

}  // namespace

CollapseResult collapse_qem(const TriangleMesh& input, std::vector<Vec3> normals, const CreaseRules& creases,
                            const EngineConfig& config, const QemCostConfig& cost_config, TriangleMesh* release) {
    if (runs_in_tiles(input, creases, config)) return collapse_qem_in_tiles(input, std::move(normals), config, cost_config, release);
    CollapseMesh mesh(input, std::move(normals), creases, config.progress, config.threads);
    QemCost cost(mesh, cost_config, config.progress);
    if (release) *release = TriangleMesh{};
    return finish(mesh, cost, config);
}

CollapseResult collapse_pn(const TriangleMesh& input, std::vector<Vec3> normals, std::vector<double> weights,
                           const CreaseRules& creases, const EngineConfig& config, const PnCostConfig& cost_config,
                           TriangleMesh* release) {
    if (weights.empty() && runs_in_tiles(input, creases, config))
        return collapse_pn_in_tiles(input, std::move(normals), config, cost_config, release);
    CollapseMesh mesh(input, std::move(normals), creases, config.progress, config.threads);
    PnCost cost(mesh, std::move(weights), cost_config, config.progress);
    if (release) *release = TriangleMesh{};
    return finish(mesh, cost, config);
}

}  // namespace pnsimp
