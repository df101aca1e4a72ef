// Tiled collapses: the plan, the tiles' runs and the stitched run (docs/method.md#tiles).
#include "collapse/tiles.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <numeric>
#include <system_error>
#include <thread>
#include <type_traits>

#include "collapse/tile.h"
#include "collapse/tile_files.h"
#include "mesh/tile_plan.h"
#include "util/progress_check.h"

namespace pnsimp {

bool runs_in_tiles(const TriangleMesh& mesh, const CreaseRules& creases, const EngineConfig& config) {
    return tile_count(mesh.num_faces(), config.faces_per_tile) > 1 && creases.angle_deg <= 0 && creases.seams.empty() &&
           !config.record_log && !has_attribute_costs(config);
}

namespace {

// A tile stops at three times its share of the target (plus its band), so that the stitched run,
// which sees every tile at once, makes the last two thirds of the collapses in the whole mesh's
// cost order. At the share itself the tiles' borders decide too much: on a torus cut into 8 tiles
// of 125 target faces each, flat QEM measured 12 % more RMS than the whole run at the share, 3 %
// at twice it and 0.1 % at three times (docs/method.md#tiles).
constexpr double kTileShareMargin = 3.0;

using Clock = std::chrono::steady_clock;

// Vertices used by the faces of more than one tile: frozen in each.
std::vector<char> shared_vertices(const TriangleMesh& mesh, const TilePlan& plan) {
    std::vector<std::uint32_t> owner(mesh.positions.size(), UINT32_MAX);
    std::vector<char> shared(mesh.positions.size(), 0);
    for (std::uint32_t t = 0; t < plan.tiles(); ++t)
        for (std::uint32_t i = plan.start[t]; i < plan.start[t + 1]; ++i)
            for (auto v : mesh.triangles[plan.faces[i]]) {
                if (owner[v] == UINT32_MAX) owner[v] = t;
                else if (owner[v] != t) shared[v] = 1;
            }
    return shared;
}

Tile cut_tile(const TriangleMesh& in, const std::vector<Vec3>& normals, const TilePlan& plan, const std::vector<char>& shared, std::size_t t) {
    Tile tile;
    tile.face.assign(plan.faces.begin() + plan.start[t], plan.faces.begin() + plan.start[t + 1]);
    for (auto f : tile.face) tile.vertex.insert(tile.vertex.end(), in.triangles[f].begin(), in.triangles[f].end());
    std::sort(tile.vertex.begin(), tile.vertex.end());
    tile.vertex.erase(std::unique(tile.vertex.begin(), tile.vertex.end()), tile.vertex.end());
    const std::size_t nv = tile.vertex.size();
    tile.mesh.positions.resize(nv);
    tile.frozen.resize(nv);
    if (!normals.empty()) tile.normals.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const std::uint32_t g = tile.vertex[i];
        tile.mesh.positions[i] = in.positions[g];
        tile.frozen[i] = shared[g];
        if (!normals.empty()) tile.normals[i] = normals[g];
    }
    tile.mesh.triangles.resize(tile.face.size());
    for (std::size_t i = 0; i < tile.face.size(); ++i) {
        int frozen = 0;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t g = in.triangles[tile.face[i]][std::size_t(k)];
            const auto local = std::uint32_t(std::lower_bound(tile.vertex.begin(), tile.vertex.end(), g) - tile.vertex.begin());
            tile.mesh.triangles[i][std::size_t(k)] = local;
            frozen += tile.frozen[local] != 0;
        }
        tile.band += frozen >= 2;
    }
    return tile;
}

// The two cost models as the tiled run builds them, without feature weights (which run whole):
// from the tile, or from what the tiles carried.
struct QemModel {
    using Cost = QemCost;
    static constexpr bool kEdges = false;
    QemCostConfig config;
    QemCost make(CollapseMesh& m) const { return QemCost(m, config); }
    QemCost make(CollapseMesh& m, CarriedQuadrics c) const { return QemCost(m, config, std::move(c)); }
};
struct PnModel {
    using Cost = PnCost;
    static constexpr bool kEdges = true;
    PnCostConfig config;
    PnCost make(CollapseMesh& m) const { return PnCost(m, {}, config); }
    PnCost make(CollapseMesh& m, CarriedQuadrics c) const { return PnCost(m, {}, config, std::move(c)); }
};

// A tile's settings: the run's, with a stop at kTileShareMargin × its share of `goal` faces (0: as
// far as legal) plus its band, which it cannot remove: the stitched run takes the band down with
// the rest.
TileSettings settings_for(const Tile& tile, TileSettings s, double goal, std::size_t input_faces) {
    const double share = goal * double(tile.face.size()) / double(input_faces);
    s.face_target = goal > 0 ? tile.band + std::size_t(std::ceil(kTileShareMargin * share)) : 0;
    return s;
}

template <class Model>
TileResult run_tile_with(Tile tile, const TileSettings& s, const Model& model, const std::function<bool(double)>& progress) {
    EngineConfig ec;
    ec.face_target = s.face_target;
    ec.max_normal_change_deg = s.max_normal_change_deg;
    ec.threads = 1;
    ec.progress = progress;
    CollapseMesh cm(tile.mesh, std::move(tile.normals), CreaseRules{}, {}, ec.threads);
    tile.mesh = TriangleMesh{};
    cm.frozen = std::move(tile.frozen);
    auto cost = model.make(cm);
    CollapseEngine<typename Model::Cost> engine(cm, cost, ec);
    TileResult r;
    r.stats = engine.run();
    const auto& vq = cost.vertex_quadrics();
    for (std::uint32_t v = 0; v < cm.pos.size(); ++v) {
        if (!cm.vertex_alive[v]) continue;
        r.vertex.push_back(tile.vertex[v]);
        r.pos.push_back(cm.pos[v]);
        if (!cm.normal.empty()) r.normal.push_back(cm.normal[v]);
        r.region.push_back(cm.region_normal[v]);
        r.quadric.push_back(vq[v]);
        r.locked.push_back(cm.locked[v] && !cm.is_frozen(v));  // a frozen vertex may be a fan cut in two
        if constexpr (Model::kEdges) {
            for (const auto& n : cm.neighbors[v])
                if (v < n.v) {
                    r.edge.push_back({tile.vertex[v], tile.vertex[n.v]});
                    r.edge_quadric.push_back(cost.edge_quadrics()[n.edge]);
                }
        }
    }
    for (std::size_t f = 0; f < cm.tri.size(); ++f) {
        if (!cm.face_alive[f]) continue;
        r.face.push_back(tile.face[f]);
        r.tri.push_back({tile.vertex[cm.tri[f][0]], tile.vertex[cm.tri[f][1]], tile.vertex[cm.tri[f][2]]});
    }
    return r;
}

// f(the settings' cost model).
template <class F>
auto with_model(const TileSettings& s, F&& f) {
    if (s.pn) return f(PnModel{s.pn_cost});
    return f(QemModel{s.qem});
}

// The tiles' results as one mesh, in input order of vertices and faces, with what they carried:
// a shared vertex's quadric and region normal summed over its tiles (each summed its own faces),
// its position and normal as every tile left it (untouched).
struct Stitched {
    TriangleMesh mesh;
    std::vector<Vec3> normals;
    BigVector<Vec3> region;
    CarriedQuadrics carried;
    std::vector<std::uint32_t> compact;  // input index → stitched index (UINT32_MAX: gone)
    std::vector<char> locked;            // locked in its tile
};

Stitched stitch(const std::vector<TileResult>& tiles, std::size_t input_vertices) {
    Stitched s;
    s.compact.assign(input_vertices, UINT32_MAX);
    for (const TileResult& r : tiles)
        for (auto g : r.vertex) s.compact[g] = 0;
    std::uint32_t n = 0;
    for (auto& c : s.compact)
        if (c != UINT32_MAX) c = n++;
    const bool normals = !tiles.empty() && !tiles[0].normal.empty();
    s.mesh.positions.resize(n);
    if (normals) s.normals.resize(n);
    s.region.assign(n, Vec3{});
    s.carried.vertex.assign(n, Quadric{});
    s.carried.was_frozen.assign(n, 0);
    std::vector<char> seen(n, 0);
    s.locked.assign(n, 0);
    std::vector<std::pair<std::uint32_t, Triangle>> faces;
    for (const TileResult& r : tiles) {
        for (std::size_t i = 0; i < r.vertex.size(); ++i) {
            const std::uint32_t c = s.compact[r.vertex[i]];
            if (seen[c]) s.carried.was_frozen[c] = 1;
            seen[c] = 1;
            s.mesh.positions[c] = r.pos[i];
            if (normals) s.normals[c] = r.normal[i];
            s.region[c] += r.region[i];
            s.carried.vertex[c] += r.quadric[i];
            s.locked[c] = char(s.locked[c] | r.locked[i]);
        }
        for (std::size_t i = 0; i < r.face.size(); ++i) {
            const Triangle& t = r.tri[i];
            faces.push_back({r.face[i], {s.compact[t[0]], s.compact[t[1]], s.compact[t[2]]}});
        }
    }
    std::sort(faces.begin(), faces.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    s.mesh.triangles.reserve(faces.size());
    for (const auto& f : faces) s.mesh.triangles.push_back(f.second);
    return s;
}

// Runs job(0 … n − 1) on up to `threads` threads (≤ 0: all cores), each taking the next index
// until `stop` is set. With `watch`, the calling thread calls it every 50 ms until every job is
// done; what it throws sets `stop` (a job sees it at its next progress check), and is rethrown
// once the threads are joined. Without, the calling thread runs jobs too. A job's exception sets
// `stop` and is rethrown. std::thread rather than TBB: their start and join are hand-overs that
// ThreadSanitizer sees, so the suite checks the tiles' results for races.
void run_jobs(std::size_t n, int threads, std::atomic<bool>& stop, const std::function<void(std::size_t)>& job,
              const std::function<void()>& watch) {
    const std::size_t cores = std::size_t(threads > 0 ? threads : tbb::this_task_arena::max_concurrency());
    const std::size_t want = std::max<std::size_t>(1, std::min(n, cores));
    std::atomic<std::size_t> next{0};
    std::mutex m;
    std::condition_variable all_done;
    std::size_t finished = 0;
    std::exception_ptr error;
    const auto worker = [&] {
        for (std::size_t i; !stop.load() && (i = next.fetch_add(1)) < n;) {
            try {
                job(i);
            } catch (...) {
                const std::lock_guard<std::mutex> lock(m);
                if (!error) error = std::current_exception();
                stop = true;
            }
        }
        const std::lock_guard<std::mutex> lock(m);
        ++finished;
        all_done.notify_all();
    };
    std::vector<std::thread> pool;
    const auto join = [&] {
        for (std::thread& t : pool) t.join();
    };
    for (std::size_t k = 0; k < (watch ? want : want - 1); ++k) {
        try {
            pool.emplace_back(worker);
        } catch (const std::system_error&) {  // no more threads to be had: fewer workers
            break;
        }
    }
    if (watch && !pool.empty()) {
        try {
            std::unique_lock<std::mutex> lock(m);
            while (!all_done.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished == pool.size(); })) {
                lock.unlock();
                watch();
                lock.lock();
            }
        } catch (...) {
            stop = true;
            join();
            throw;
        }
    } else {
        worker();  // also when no thread could be started
    }
    join();
    if (error) std::rethrow_exception(error);
}

// The collapses and refusals of `run` added to `total`, and its largest cost.
void add_runs(EngineStats& total, const EngineStats& run) {
    total.collapses += run.collapses;
    total.rejected_link += run.rejected_link;
    total.rejected_flip += run.rejected_flip;
    total.rejected_boundary += run.rejected_boundary;
    total.rejected_locked += run.rejected_locked;
    total.max_cost = std::max(total.max_cost, run.max_cost);
}

// Each tile's result, from tile files written into a new subfolder of the runner's folder
// (removed again however this ends) and the results the runner had made of them.
void run_elsewhere(const TileRunner& runner, std::size_t n, const std::function<Tile(std::size_t)>& cut, const TileSettings& base,
                   double goal, std::size_t input_vertices, std::size_t input_faces, const std::function<bool(double)>& progress,
                   std::vector<TileResult>& results) {
    const TileFolder folder(runner.folder);
    std::vector<std::string> inputs(n), outputs(n);
    for (std::size_t t = 0; t < n; ++t) {
        report_progress(progress, 0, "simplification");
        const Tile tile = cut(t);
        inputs[t] = folder.path(t, ".tile");
        outputs[t] = folder.path(t, ".result");
        write_tile_file(inputs[t], tile, settings_for(tile, base, goal, input_faces), {folder.key(), std::uint32_t(t)});
    }
    runner.run(inputs, outputs, [&progress](double f) { return !progress || progress(0.9 * std::clamp(f, 0.0, 1.0)); });
    for (std::size_t t = 0; t < n; ++t) {
        report_progress(progress, 0.9, "simplification");
        results[t] = read_result_file(outputs[t], {folder.key(), std::uint32_t(t)}, input_vertices, input_faces);
    }
}

CollapseResult collapse_in_tiles(const TriangleMesh& in, std::vector<Vec3> normals, const EngineConfig& config, TileSettings base, TriangleMesh* release) {
    const auto t0 = Clock::now();
    const TilePlan plan = plan_tiles(in, tile_count(in.num_faces(), config.faces_per_tile), config.threads);
    const std::vector<char> shared = shared_vertices(in, plan);
    const std::size_t nt = plan.tiles(), input_vertices = in.positions.size(), input_faces = in.num_faces();
    const double goal = config.face_target ? double(config.face_target) : 2.0 * double(config.vertex_target);
    base.max_normal_change_deg = config.max_normal_change_deg;
    TileSettings tile_base = base;
    tile_base.qem.threads = tile_base.pn_cost.threads = 1;  // the tiles are the parallelism; the stitched run has the threads
    const auto cut = [&](std::size_t t) { return cut_tile(in, normals, plan, shared, t); };
    std::vector<TileResult> results(nt);
    if (config.tile_runner) {
        run_elsewhere(*config.tile_runner, nt, cut, tile_base, goal, input_vertices, input_faces, config.progress, results);
    } else {
        // The tiles run on worker threads and see a cancel through `stop`; the calling thread
        // alone calls the user's progress (which may be Python's), every 50 ms, with the share of
        // the input's faces the tiles have done, up to 0.9 (the stitched run does the rest).
        std::vector<std::atomic<double>> done(nt);
        std::atomic<bool> stop{false};
        const auto run_one = [&](std::size_t t) {
            Tile tile = cut(t);
            const TileSettings s = settings_for(tile, tile_base, goal, input_faces);
            results[t] = run_tile(std::move(tile), s, [&done, &stop, t](double f) {
                done[t].store(f, std::memory_order_relaxed);
                return !stop.load(std::memory_order_relaxed);
            });
            done[t].store(1.0, std::memory_order_relaxed);
        };
        const auto fraction = [&] {
            double f = 0;
            for (std::size_t t = 0; t < nt; ++t) f += done[t].load(std::memory_order_relaxed) * (plan.start[t + 1] - plan.start[t]);
            return 0.9 * f / double(input_faces);
        };
        std::function<void()> watch;
        if (config.progress) watch = [&] { report_progress(config.progress, fraction(), "simplification"); };
        run_jobs(nt, config.threads, stop, run_one, watch);
    }
    if (release) *release = TriangleMesh{};  // `in` may be it: not read from here on
    std::vector<Vec3>().swap(normals);

    Stitched s = stitch(results, input_vertices);
    EngineStats total;
    for (const TileResult& r : results) add_runs(total, r.stats);
    CollapseMesh cm(s.mesh, std::move(s.normals), CreaseRules{}, {}, config.threads);
    cm.region_normal = std::move(s.region);
    if (base.pn) {
        s.carried.edge.assign(cm.num_edges(), Quadric{});
        for (const TileResult& r : results)
            for (std::size_t i = 0; i < r.edge.size(); ++i) {
                const std::uint32_t e = cm.edge_id(s.compact[r.edge[i][0]], s.compact[r.edge[i][1]]);
                if (e != UINT32_MAX) s.carried.edge[e] += r.edge_quadric[i];
            }
    }
    results = {};
    s.compact = {};
    std::size_t locked = 0;  // in a tile or in the stitched mesh
    for (std::size_t v = 0; v < s.locked.size(); ++v) locked += s.locked[v] || cm.locked[v];
    EngineConfig fc = config;
    if (config.progress) fc.progress = [&config](double f) { return config.progress(0.9 + 0.1 * f); };
    const EngineStats last = with_model(base, [&](const auto& model) {
        auto cost = model.make(cm, std::move(s.carried));
        CollapseEngine<typename std::decay_t<decltype(model)>::Cost> engine(cm, cost, fc);
        return engine.run();
    });
    add_runs(total, last);
    total.stop = last.stop;
    total.time_queue = last.time_queue;
    total.time_collapse = std::chrono::duration<double>(Clock::now() - t0).count() - last.time_queue;
    CollapseResult out;
    out.stats = total;
    out.mesh = cm.extract();
    out.locked_vertices = locked;
    return out;
}

}  // namespace

TileResult run_tile(Tile tile, const TileSettings& settings, const std::function<bool(double)>& progress) {
    return with_model(settings, [&](const auto& model) { return run_tile_with(std::move(tile), settings, model, progress); });
}

CollapseResult collapse_qem_in_tiles(const TriangleMesh& mesh, std::vector<Vec3> normals, const EngineConfig& config,
                                     const QemCostConfig& cost, TriangleMesh* release) {
    TileSettings s;
    s.qem = cost;
    return collapse_in_tiles(mesh, std::move(normals), config, s, release);
}

CollapseResult collapse_pn_in_tiles(const TriangleMesh& mesh, std::vector<Vec3> normals, const EngineConfig& config,
                                    const PnCostConfig& cost, TriangleMesh* release) {
    TileSettings s;
    s.pn = true;
    s.pn_cost = cost;
    return collapse_in_tiles(mesh, std::move(normals), config, s, release);
}

}  // namespace pnsimp
