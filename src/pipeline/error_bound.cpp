// The error-bounded search over an engine run's collapses (see error_bound.h).
#include "pipeline/error_bound.h"

#include <optional>

namespace pnsimp {
namespace {

struct Probe {
    TriangleMesh mesh;
    PlacementReport placement;
    DistanceReport error;
};

}  // namespace

Candidate error_bounded_search(const TriangleMesh& start, CollapseResult& run, const RunContext& ctx,
                               SimplifyReport& report, DistanceReport& error) {
    const Config& c = ctx.config;
    const double scale = ctx.scale;
    const double bound = c.max_error / scale;
    const CollapseLog& log = run.log;
    const auto t0 = Clock::now();
    // The probes' stages are not listed one by one: the search is one stage.
    RunContext quiet = ctx;
    quiet.stages = nullptr;
    auto probe = [&](std::size_t k, bool both_orders = false) {
        Probe p;
        std::vector<EdgePair> creases;
        TriangleMesh m = replay(start, log, k, &run.input_creases, &creases);
        p.mesh = place_base(std::move(m), creases, quiet, "", p.placement, both_orders);
        p.error = measure_as_used(p.mesh, quiet, c.error_samples);
        ++report.error_probes;
        return p;
    };
    std::size_t lo = 0, hi = log.size();
    Probe best = probe(hi);
    if (best.error.max <= bound) {
        lo = hi;
        report.error_bound_stop = "the face target or the last legal collapse came first";
    } else {
        std::optional<Probe> within;
        report.next_collapse_error = best.error.max * scale;
        for (std::size_t step = 1;; step *= 2) {
            const std::size_t k = hi > step ? hi - step : 0;
            if (k == 0) break;
            Probe p = probe(k);
            if (p.error.max <= bound) {
                lo = k;
                within = std::move(p);
                break;
            }
            hi = k;
            report.next_collapse_error = p.error.max * scale;
        }
        if (!within) {
            Probe unsimplified = probe(0);
            if (unsimplified.error.max <= bound) within = std::move(unsimplified);
            else best = std::move(unsimplified);
        }
        if (within) {
            while (hi - lo > 1) {
                const std::size_t mid = lo + (hi - lo) / 2;
                Probe p = probe(mid);
                if (p.error.max <= bound) {
                    lo = mid;
                    within = std::move(p);
                } else {
                    hi = mid;
                    report.next_collapse_error = p.error.max * scale;
                }
            }
            best = std::move(*within);
            report.error_bound_stop = "one more collapse breaks the bound";
        } else {
            report.error_bound_stop = "the input itself, as used, is not within the bound";
        }
        report.stop = StopReason::ErrorBound;
    }
    if (c.fit && c.flat_patches && best.error.max <= bound) {
        // Flat patches before the fit, on the chosen prefix only (each probe above placed fit
        // first): taken when the fit's check prefers it and it still holds the bound.
        Probe both;
        std::vector<EdgePair> creases;
        TriangleMesh m = replay(start, log, lo, &run.input_creases, &creases);
        both.mesh = place_base(std::move(m), creases, quiet, "", both.placement, /*both_orders=*/true);
        bool take = false;
        if (both.placement.flat_first) {
            both.error = measure_as_used(both.mesh, quiet, c.error_samples);
            ++report.error_probes;
            take = both.error.max <= bound;
        }
        if (take) best = std::move(both);
        else best.placement.flat_rms_flat_first = both.placement.flat_rms_flat_first;
    }
    ctx.record("error-bounded search", c.collapse == Metric::PN ? "pn" : "qem", seconds_since(t0), true, 0, best.error.rms);
    Candidate out;
    out.name = c.collapse == Metric::PN ? "pn" : "qem";
    out.mesh = std::move(best.mesh);
    out.placement = best.placement;
    out.engine = run.stats;
    out.engine.collapses = lo;
    out.locked_vertices = run.locked_vertices;
    out.crease_edges = run.input_creases.size();
    report.max_error_met = best.error.max <= bound;
    error = best.error;
    return out;
}

}  // namespace pnsimp
