// The error-bounded search over an engine run's collapses (see error_bound.h).
#include "pipeline/error_bound.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace pnsimp {
namespace {

// The search's answer is within the bound, and an output with at most this fraction fewer faces
// (from the same run) is not: the measured maximum is not monotone in the collapses (a step of a
// few collapses can move it either way by several percent), so closing the bracket to one collapse
// costs probes for a difference no user can act on. On a coarse output (below 50 faces, or 100 on
// a closed surface, where a collapse takes two) it is one collapse.
constexpr double kFaceTolerance = 0.02;
// Every probe is first measured in full at this many samples per direction (a few milliseconds),
// unless its fit's check measured it already: most probes are beyond the bound and are known so
// from it, with how far beyond, which the extrapolation toward the input needs and an
// early-stopped measurement does not give.
constexpr std::size_t kEstimateSamples = 20000;
// A base whose unfitted surface measures beyond this many times the bound is taken as beyond it
// without its fit (the probe's first look, below).
constexpr double kUnfittedOver = 4;

struct Probe {
    std::size_t k = 0, faces = 0;
    TriangleMesh mesh;
    PlacementReport placement;
    // Measured in full when within the bound; empty beyond it, measured only until that was
    // known (the search needs only that answer of most probes), and empty while `provisional`.
    std::optional<DistanceReport> error;
    // Within the bound at kEstimateSamples, not yet measured at the full count (confirm()).
    bool provisional = false;
    // The maximum the search extrapolates from: the full one within the bound, the estimate
    // while provisional, else the largest distance measured (beyond the bound).
    double max = 0;
    bool within() const { return provisional || error; }
};

// The face count at which the maximum reaches `bound`, on the power law max ∝ faces^-β through
// (f_near, m_near) and (f_far, m_far). β outside [0.5, 4] (two points too close, or noise), or
// one point, takes `beta0`: the order of the surface's approximation, h² for flat triangles and
// h³ for curved patches with good normals, over faces ∝ h⁻², so 1 flat and 1.5 curved.
double power_law_faces(double f_near, double m_near, double f_far, double m_far, double bound, double beta0) {
    double beta = beta0;
    if (f_near != f_far && m_near > 0 && m_far > 0) {
        const double b = std::log(m_far / m_near) / std::log(f_near / f_far);
        if (b >= 0.5 && b <= 4) beta = b;
    }
    return m_near > 0 ? f_near * std::pow(m_near / bound, 1 / beta) : f_far;
}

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
    // Unfitted bases, for the first look at a probe (below).
    Config unfitted_config = c;
    unfitted_config.fit = false;
    RunContext unfitted = ctx.with_config(unfitted_config);
    unfitted.stages = nullptr;
    // `look_first`: where the base without its fit measures beyond kUnfittedOver times the bound
    // (at kEstimateSamples), the probe is taken as beyond it without fitting: the fit lowered
    // the maximum by at most 2x in the searches measured (docs/method.md#the-error-bound), and
    // far beyond the bound the fit is the probe's cost (a coarse surface culls the input's tree
    // poorly). Were the fit ever to bring such a base within, the answer would keep more faces
    // than it needs, never break the bound: the answer is always measured fitted.
    auto probe = [&](std::size_t k, bool look_first) {
        Probe p;
        p.k = k;
        ++report.error_probes;
        std::vector<EdgePair> creases;
        TriangleMesh m = replay(start, log, k, &run.input_creases, &creases);
        p.faces = m.num_faces();
        if (look_first && c.fit) {
            PlacementReport unused;
            TriangleMesh u = place_base(m, creases, unfitted, "", unused, false);
            const double estimate = measure_as_used(u, quiet, kEstimateSamples).max;
            if (estimate > kUnfittedOver * bound) {
                p.max = estimate;
                p.mesh = std::move(u);
                return p;
            }
        }
        p.mesh = place_base(std::move(m), creases, quiet, "", p.placement, false);
        // The estimate first: a distance beyond the bound among its samples is one of the
        // surface's, so the probe is beyond it. Where the estimate holds the bound, the probe is
        // within provisionally: the full count decides (more samples can find more), measured
        // only for the probe the search would end on, since most probes within are passed by.
        // The fit's own check measured this surface already (as the output is measured, at
        // more samples than the estimate's) wherever it tessellates at the error factor.
        const bool checked = c.output == Metric::PN && ctx.fit.check_factor == c.error_factor && p.placement.fit_check_max >= 0;
        p.max = checked ? p.placement.fit_check_max / scale : measure_as_used(p.mesh, quiet, kEstimateSamples).max;
        p.provisional = p.max <= bound;
        return p;
    };
    // The full measurement of a provisional probe: within, or beyond after all.
    auto confirm = [&](Probe& p) {
        if (!p.provisional) return;
        p.provisional = false;
        double seen = 0;
        p.error = measure_as_used_within(p.mesh, quiet, c.error_samples, bound, &seen);
        if (!p.error) p.max = std::max(seen, bound);
    };
    const std::size_t input_faces = start.num_faces();
    const double beta0 = c.output == Metric::QEM ? 1.0 : 1.5;
    Probe best = probe(log.size(), true);
    confirm(best);
    if (best.error) {
        report.error_bound_stop = "the face target or the last legal collapse came first";
    } else {
        // over: the probe with the most faces known to break the bound; within: the one with the
        // fewest known to hold it (none yet). The next probe's face count:
        // - with no probe within yet, the power law through the two over-bound probes with the
        //   most faces (or β0 through the one), between 1.25 and 4 times the nearer's faces (an
        //   estimate too low cannot creep toward the input a collapse at a time, nor one from a
        //   coarse probe, before the error follows its power law, overshoot far);
        // - then bisection of the bracket's log faces. Interpolating instead (regula falsi with
        //   the Illinois rule) took as long over the benchmark's searches: the error steps, and
        //   plateaus defeat a line through the bracket's ends (docs/method.md#the-error-bound).
        // Each face count maps to a collapse count linearly between the bracket's. A provisional
        // probe that the full count puts beyond the bound becomes `over`, and the probe within
        // before it (`passed`, with more faces) comes back as `within`.
        Probe over = std::move(best);
        std::optional<Probe> within;
        std::vector<Probe> passed;         // the probes within that `within` replaced, in order
        std::optional<Probe> over_before;  // the over-bound probe before `over`, without `within`
        for (;;) {
            const std::size_t lo = within ? within->k : 0, hi = over.k;
            const double f_lo = within ? double(within->faces) : double(input_faces), f_hi = double(over.faces);
            if (within && (hi - lo <= 1 || f_lo - f_hi <= kFaceTolerance * f_lo)) {
                confirm(*within);
                if (within->error) break;
                over = std::move(*within);
                within.reset();
                if (!passed.empty()) within = std::move(passed.back()), passed.pop_back();
                continue;
            }
            if (hi <= lo + 1) {  // nothing between the input and an over-bound probe
                Probe in = probe(0, false);
                confirm(in);
                if (in.error) within = std::move(in);
                else over = std::move(in);
                break;
            }
            double f;
            if (within) {
                f = std::sqrt(f_lo * f_hi);
            } else {
                f = over_before ? power_law_faces(f_hi, over.max, double(over_before->faces), over_before->max, bound, beta0)
                                : power_law_faces(f_hi, over.max, f_hi, over.max, bound, beta0);
                f = std::clamp(f, 1.25 * f_hi, 4 * f_hi);
            }
            const double at = (f_lo - std::clamp(f, f_hi, f_lo)) / (f_lo - f_hi);
            const auto k = std::clamp(lo + std::size_t(std::llround(at * double(hi - lo))), lo + 1, hi - 1);
            Probe p = probe(k, !within);
            if (p.within()) {
                if (within) passed.push_back(std::move(*within));
                within = std::move(p);
            } else {
                if (!within) over_before = std::move(over);
                over = std::move(p);
            }
        }
        if (within) {
            best = std::move(*within);
            report.error_bound_stop = over.k - best.k == 1 ? "one more collapse breaks the bound"
                                                           : "an output at most 2 % smaller breaks the bound";
            report.over_faces = over.faces;
            report.over_error = over.max * scale;
        } else {
            best = std::move(over);
            best.error = measure_as_used(best.mesh, quiet, c.error_samples);
            report.error_bound_stop = "the input itself, as used, is not within the bound";
        }
        report.stop = StopReason::ErrorBound;
    }
    const std::size_t lo = best.k;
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
