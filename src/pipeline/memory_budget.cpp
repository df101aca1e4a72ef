// The run's memory budget (docs/performance.md#memory-on-large-inputs).
#include "pipeline/memory_budget.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <tbb/task_arena.h>

#include "collapse/engine.h"
#include "collapse/tiles.h"
#include "pnsimp/errors.h"
#include "util/machine_memory.h"

namespace pnsimp {
namespace {

constexpr double kMiB = 1 << 20;

// Whether the run builds the input's closest-point index at all (flat QEM unmeasured does not).
bool builds_index(const Config& c) { return c.surface || c.measure || c.max_error > 0; }

// Peaks (MiB, whole process, /usr/bin/time) measured on tori of 100k, 1M, 4M and 16M faces to
// 0.1 % and the dragon (871,414 faces) to 1 % (docs/performance.md#memory-on-large-inputs), by
// input faces. Per face they fall as the input grows (a fixed part, tiles of a fixed size), so
// the estimate interpolates between them rather than fitting one line.
constexpr std::array<double, 5> kAnchorFaces = {1e5, 871414, 1e6, 4e6, 16e6};
struct Peaks {
    std::array<double, 5> mib;
};
constexpr Peaks kPnFast{{111.0, 241.2, 240.5, 553.9, 2005.8}}, kPnSmall{{110.9, 224.5, 240.5, 406.7, 1224.6}},
    kQemFast{{82.8, 171.6, 189.7, 495.1, 1711.5}}, kQemSmall{{82.8, 141.3, 145.1, 317.7, 1095.9}},
    kQemNoIndex{{82.3, 141.4, 144.9, 317.7, 1095.8}};

// Linear between the anchors; the first below them, the last slope beyond them.
double interpolated(const Peaks& p, double faces) {
    if (faces <= kAnchorFaces[0]) return p.mib[0];
    std::size_t k = 1;
    while (k + 1 < kAnchorFaces.size() && faces > kAnchorFaces[k]) ++k;
    const double t = (faces - kAnchorFaces[k - 1]) / (kAnchorFaces[k] - kAnchorFaces[k - 1]);
    return p.mib[k - 1] + t * (p.mib[k] - p.mib[k - 1]);
}

}  // namespace

RunShape run_shape(const TriangleMesh& input, const Config& c) {
    RunShape r;
    r.whole = c.crease_angle_deg > 0 || !c.tiles || c.max_error > 0 || c.features || input.has_attributes();
    r.candidates = c.qem_trial || c.adaptive;
    return r;
}

double memory_need_mib(std::size_t faces, const Config& c, SurfaceIndex::Tree tree, RunShape shape) {
    const bool qem = c.output == Metric::QEM;
    const bool small = tree == SurfaceIndex::Tree::Small;
    const Peaks& p = qem ? (!builds_index(c) ? kQemNoIndex : small ? kQemSmall : kQemFast) : small ? kPnSmall : kPnFast;
    const double n = double(faces);
    // 5 % above the measured peaks, then what the output adds (measured at 5 % to 30 % of 100k
    // and 1M faces): flat, its index and samples, about 1 KB a face; a PN base, its tessellation
    // at N = 4 measured, 2 KB, and where it is fitted (up to the fit's 60,000 faces) 10 KB more.
    double mib = 1.05 * interpolated(p, n);
    const Targets t = resolved_targets(c, faces);
    // (An error bound alone: its search's own term below.)
    const double out = t.faces ? double(t.faces) : 2.0 * double(t.vertices);
    if (qem) mib += out * 1024 / kMiB;
    else mib += (out * 2048 + (c.fit && out <= 60000 ? out * 10240 : 0)) / kMiB;
    // An engine over the whole input instead of its tiles, and a candidate's whole engine beside
    // the index: per input face, from the peaks measured with and without them (docs, as above).
    if (shape.whole) mib += n * (qem ? 150 : 320) / kMiB;
    if (shape.candidates) mib += n * 320 / kMiB;
    // The peaks were measured on 2 threads. Each further thread holds one more tile at once (a
    // tile's share of the peak, measured on 1 and 2 threads, with room to spare).
    const std::size_t tiles = shape.whole ? 1 : tile_count(faces, kFacesPerTile);  // (whole covers tiles off)
    const int threads = c.threads > 0 ? c.threads : tbb::this_task_arena::max_concurrency();
    if (tiles > 1) mib += 48.0 * double(std::max<std::ptrdiff_t>(0, std::min<std::ptrdiff_t>(threads, std::ptrdiff_t(tiles)) - 2));
    // The error-bounded search also keeps the collapse log and the replay's copy of the engine.
    if (c.max_error > 0) mib += qem ? n * 240 / kMiB : n * 500 / kMiB + 160;
    return mib;
}

double machine_memory_mib() { return machine_memory_bytes() / kMiB; }

MemoryPlan plan_within_budget(const TriangleMesh& input, const Config& c, SimplifyReport& report, double machine_mib) {
    MemoryPlan plan;
    // Without a budget the machine's memory is one: a run above it would not fail cleanly but be
    // killed as its pages fill, after minutes of work. Only where the fastest way is above it
    // does the run take a leaner way (and the report say so), or refuse.
    const bool given = c.max_memory_mib > 0;
    const double budget = given ? c.max_memory_mib : machine_mib;
    if (!(budget > 0)) return plan;
    const std::size_t faces = input.num_faces();
    RunShape shape = run_shape(input, c);
    const auto fits = [&] {
        report.memory_estimate_mib = memory_need_mib(faces, c, plan.tree, shape);
        report.small_tree = plan.tree == SurfaceIndex::Tree::Small;
        report.memory_without_candidates = !plan.candidates;
        return report.memory_estimate_mib <= budget;
    };
    // Where the machine's memory holds the fastest way, the run is as without a budget: nothing
    // to report.
    if (!given && memory_need_mib(faces, c, plan.tree, shape) <= budget) return plan;
    report.memory_budget_mib = budget;
    if (fits()) return plan;
    plan.tree = SurfaceIndex::Tree::Small;
    if (fits()) return plan;
    if (c.adaptive) {
        plan.candidates = shape.candidates = false;
        if (fits()) return plan;
    }
    const auto mib = [](double x) { return std::to_string(std::llround(x)); };
    throw Error(ErrorKind::InvalidArgument,
                "simplifying " + std::to_string(faces) + " faces" + (c.output == Metric::QEM ? " to flat QEM" : "") +
                    " needs about " + mib(report.memory_estimate_mib) + " MiB even with the small closest-point tree, above " +
                    (given ? "the memory budget of " + mib(budget) + " MiB" : "this machine's memory of " + mib(budget) + " MiB"));
}

}  // namespace pnsimp
