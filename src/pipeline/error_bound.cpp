// The error-bounded search over an engine run's collapses (see error_bound.h).
#include "pipeline/error_bound.h"

#include <optional>

namespace pnsimp {
namespace {

struct Probe {
    TriangleMesh mesh;
    PlacementReport placement;
    // Measured in full when within the bound; empty when the measurement stopped at the first
    // samples beyond it (the search needs only that answer of most probes).
    std::optional<DistanceReport> error;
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
        p.error = measure_as_used_within(p.mesh, quiet, c.error_samples, bound);
        ++report.error_probes;
        return p;
    };
    // A probe beyond the bound whose figures are reported: measured in full, once.
    auto in_full = [&](Probe& p) -> const DistanceReport& {
        if (!p.error) p.error = measure_as_used(p.mesh, quiet, c.error_samples);
        return *p.error;
    };
    std::size_t lo = 0, hi = log.size();
    Probe best = probe(hi);
    if (best.error) {
        lo = hi;
        report.error_bound_stop = "the face target or the last legal collapse came first";
    } else {
        std::optional<Probe> within;
        Probe over = std::move(best);  // the probe at hi: the fewest collapses known to break the bound
        for (std::size_t step = 1;; step *= 2) {
            const std::size_t k = hi > step ? hi - step : 0;
            if (k == 0) break;
            Probe p = probe(k);
            if (p.error) {
                lo = k;
                within = std::move(p);
                break;
            }
            hi = k;
            over = std::move(p);
        }
        if (!within) {
            Probe unsimplified = probe(0);
            if (unsimplified.error) within = std::move(unsimplified);
            else best = std::move(unsimplified);
        }
        if (within) {
            while (hi - lo > 1) {
                const std::size_t mid = lo + (hi - lo) / 2;
                Probe p = probe(mid);
                if (p.error) {
                    lo = mid;
                    within = std::move(p);
                } else {
                    hi = mid;
                    over = std::move(p);
                }
            }
            best = std::move(*within);
            report.error_bound_stop = "one more collapse breaks the bound";
        } else {
            in_full(best);
            report.error_bound_stop = "the input itself, as used, is not within the bound";
        }
        report.next_collapse_error = in_full(over).max * scale;
        report.stop = StopReason::ErrorBound;
    }
    if (c.fit && c.flat_patches && best.error->max <= bound) {
        // Flat patches before the fit, on the chosen prefix only (each probe above placed fit
        // first): taken when the fit's check prefers it and it still holds the bound.
        Probe both;
        std::vector<EdgePair> creases;
        TriangleMesh m = replay(start, log, lo, &run.input_creases, &creases);
        both.mesh = place_base(std::move(m), creases, quiet, "", both.placement, /*both_orders=*/true);
        if (both.placement.flat_first) {
            both.error = measure_as_used_within(both.mesh, quiet, c.error_samples, bound);
            ++report.error_probes;
        }
        if (both.error) best = std::move(both);
        else best.placement.flat_rms_flat_first = both.placement.flat_rms_flat_first;
    }
    ctx.record("error-bounded search", c.collapse == Metric::PN ? "pn" : "qem", seconds_since(t0), true, 0, best.error->rms);
    Candidate out;
    out.name = c.collapse == Metric::PN ? "pn" : "qem";
    out.mesh = std::move(best.mesh);
    out.placement = best.placement;
    out.engine = run.stats;
    out.engine.collapses = lo;
    out.locked_vertices = run.locked_vertices;
    out.crease_edges = run.input_creases.size();
    report.max_error_met = best.error->max <= bound;
    error = *best.error;
    return out;
}

}  // namespace pnsimp
