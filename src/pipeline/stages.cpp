// Placement, fit, flat patches, the Hausdorff pass and the measurement (docs/method.md#the-pipeline).
#include "pipeline/stages.h"

#include <utility>

#include "fit/move_to_surface.h"
#include "fit/surface_check.h"
#include "measure/measure_within.h"
#include "mesh/creases.h"
#include "pnsimp/pn_surface.h"
#include "util/progress_check.h"

namespace pnsimp {

void RunContext::record(std::string name, const std::string& candidate, double seconds, bool kept, double rms_before,
                        double rms_after) const {
    report_progress(progress, 1.0, "simplification");
    if (!stages) return;
    StageReport s;
    s.name = std::move(name);
    s.candidate = candidate;
    s.seconds = seconds;
    s.kept = kept;
    s.rms_before = rms_before * scale;
    s.rms_after = rms_after * scale;
    stages->push_back(std::move(s));
}

TriangleMesh place_base(TriangleMesh m, const std::vector<EdgePair>& creases, const RunContext& ctx,
                        const std::string& who, PlacementReport& s, bool both_orders) {
    const Config& c = ctx.config;
    const double scale = ctx.scale;
    auto t = Clock::now();
    if (c.surface) s.surface_moves_refused = move_to_surface(m, ctx.target, *ctx.index, ctx.target_normals, true, ctx.held);
    else if (c.collapse == Metric::QEM) m.normals = angle_weighted_normals(m);  // flat QEM carries no normals
    // Creases are stored in the base as split vertices (docs/method.md#creases), so that its
    // tessellation needs no angle.
    if (c.crease_angle_deg > 0) {
        s.base_crease_edges = creases.size();
        s.crease_copies = split_creases(m, creases);
    }
    ctx.record("placement", who, seconds_since(t));
    if (!c.fit) return m;
    s.fit_positions = ctx.fit.positions;
    // The other order's start: flat patches before the fit (below).
    TriangleMesh flat_first = c.flat_patches && both_orders ? m : TriangleMesh{};
    const FitReport fr = fit_pn_surface(m, ctx.target, *ctx.index, ctx.fit);
    s.fit_rms_before = fr.rms_before * scale;
    s.fit_rms_after = fr.rms_after * scale;
    s.fit_kept = fr.kept;
    s.fit_skipped = fr.skipped;
    if (!fr.skipped) s.fit_check_max = fr.max_after * scale;  // the base as restored, where not kept
    ctx.record("fit", who, fr.seconds, fr.kept, fr.rms_before, fr.rms_after);
    if (!c.flat_patches || fr.skipped) return m;
    // Then flat patches where the input is flat, and the fit once more: the curved faces beside
    // them now have straight edges.
    t = Clock::now();
    FlatPatchOptions fit_po = ctx.flat;
    fit_po.rms_before = fr.rms_after;  // the fit's check of this base, the same measurement
    const FlatPatchReport pr = flatten_patches(m, ctx.target, *ctx.index, fit_po);
    s.flat_faces = pr.faces;
    s.flat_copies = pr.copies;
    s.flat_rms_before = pr.rms_before * scale;
    s.flat_rms_after = pr.rms_after * scale;
    if (pr.kept) {
        const FitReport refit = fit_pn_surface(m, ctx.target, *ctx.index, ctx.fit);
        if (refit.kept) s.flat_rms_after = refit.rms_after * scale;
        s.fit_check_max = refit.skipped ? -1 : refit.max_after * scale;
    }
    ctx.record("flat patches", who, seconds_since(t), pr.kept, pr.rms_before, s.flat_rms_after / scale);
    // The other order: flat patches on the placed base before its fit, where a base from a
    // faceted input still has its vertices on the input's facets (the fit moves them off, and
    // then the faces no longer qualify). The lower RMS of the two is kept.
    s.flat_rms_fit_first = placed_rms(s);
    if (!both_orders) return m;
    const FlatFirst ff = flat_first_order(flat_first, s.flat_rms_fit_first, ctx, who);
    if (std::isfinite(ff.rms)) s.flat_rms_flat_first = ff.rms;
    if (ff.rms < s.flat_rms_fit_first) {
        m = std::move(flat_first);
        take_flat_first(ff, s);
        s.fit_check_max = -1;
    }
    return m;
}

FlatFirst flat_first_order(TriangleMesh& m, double gate, const RunContext& ctx, const std::string& who) {
    // Its fits (two) run only where the flattened base is within 2× of the gate: flat first never
    // won above that (smooth scans), where it doubled the time for nothing
    // (docs/method.md#flat-patches).
    FlatFirst r;
    const double scale = ctx.scale;
    const auto t = Clock::now();
    const FlatPatchReport first = flatten_patches(m, ctx.target, *ctx.index, ctx.flat);
    if (first.kept && first.rms_after * scale <= 2 * gate) {
        const FitReport ff = fit_pn_surface(m, ctx.target, *ctx.index, ctx.fit);
        FlatPatchOptions again_po = ctx.flat;
        again_po.rms_before = ff.rms_after;
        const FlatPatchReport again = flatten_patches(m, ctx.target, *ctx.index, again_po);
        double rms = ff.rms_after;  // the fit's check (its rms_before if undone)
        if (again.kept) {
            rms = again.rms_after;
            const FitReport refit = fit_pn_surface(m, ctx.target, *ctx.index, ctx.fit);
            if (refit.kept) rms = refit.rms_after;
        }
        r.rms = rms * scale;
        r.rms_unfitted = first.rms_before * scale;
        r.faces = first.faces + (again.kept ? again.faces : 0);
        r.copies = first.copies + (again.kept ? again.copies : 0);
        r.fit_rms_before = ff.rms_before * scale;
        r.fit_rms_after = ff.rms_after * scale;
        r.fit_kept = ff.kept;
    }
    ctx.record("flat patches first", who, seconds_since(t), std::isfinite(r.rms), first.rms_before,
               std::isfinite(r.rms) ? r.rms / scale : first.rms_after);
    return r;
}

void take_flat_first(const FlatFirst& ff, PlacementReport& s) {
    s.flat_first = true;
    s.flat_faces = ff.faces;
    s.flat_copies = ff.copies;
    s.flat_rms_before = ff.rms_unfitted;
    s.flat_rms_after = ff.rms;
}

DistanceReport surface_check(const TriangleMesh& base, const RunContext& ctx) {
    const FitOptions& f = ctx.fit;
    return pn_surface_error(base, ctx.target, *ctx.index, f.check_factor, f.crease_angle_deg, f.check, f.threads);
}

Pass hausdorff_pass(TriangleMesh& m, const RunContext& ctx, const std::string& who, double goal, double goal_rms,
                    std::optional<DistanceReport> start) {
    FitOptions ho = ctx.fit;
    ho.tail_weight = kHausdorffPassWeight;
    ho.tail_goal = goal;  // frame units, as the fit's
    ho.tail_goal_rms = goal_rms;
    ho.start = std::move(start);
    TriangleMesh other = m;
    Pass p{fit_pn_surface(m, ctx.target, *ctx.index, ho)};
    if (p.report.skipped) return p;
    // The second run mends normals and moves crease points: neither run is better everywhere
    // (docs/method.md#the-hausdorff-pass).
    ho.mend_normals = true;
    ho.crease_positions = true;
    ho.start = DistanceReport{};  // the same base: the first run's starting check
    ho.start->rms = p.report.rms_before;
    ho.start->max = p.report.max_before;
    const FitReport mended = fit_pn_surface(other, ctx.target, *ctx.index, ho);
    p.max_plain = p.report.max_after;
    p.max_mended = mended.max_after;
    const double seconds = p.report.seconds + mended.seconds;
    if (mended.kept && (!p.report.kept || mended.max_after < p.report.max_after)) {
        m = std::move(other);
        p.report = mended;
        p.mended = true;
    }
    p.report.seconds = seconds;
    ctx.record("hausdorff pass", who, seconds, p.report.kept, p.report.rms_before, p.report.rms_after);
    return p;
}

void record_pass(const Pass& p, double scale, SimplifyReport& s) {
    const FitReport& hr = p.report;
    s.hausdorff_ran = true;
    s.hausdorff_kept = hr.kept;
    s.hausdorff_mended = p.mended;
    s.hausdorff_max_before = hr.max_before * scale;
    s.hausdorff_max_after = hr.max_after * scale;
    s.hausdorff_max_plain = p.max_plain * scale;
    s.hausdorff_max_mended = p.max_mended * scale;
    s.hausdorff_rms_before = hr.rms_before * scale;
    s.hausdorff_rms_after = hr.rms_after * scale;
}

namespace {

// f(target, its index, the surface as used, options): the measurement's inputs as both
// measure_as_used forms give them.
template <class F>
auto measured_as_used(const TriangleMesh& placed, const RunContext& ctx, std::size_t samples, F&& f) {
    MeasureOptions mo;
    mo.samples = samples;
    mo.threads = ctx.config.threads;
    mo.progress = ctx.progress;
    if (ctx.config.output == Metric::QEM) return f(ctx.target, *ctx.index, placed, mo);
    return f(ctx.target, *ctx.index, tessellate(placed, ctx.config.error_factor, ctx.config.threads, 0.0, ctx.progress), mo);
}

}  // namespace

DistanceReport measure_as_used(const TriangleMesh& placed, const RunContext& ctx, std::size_t samples) {
    return measured_as_used(placed, ctx, samples, [](const TriangleMesh& a, const SurfaceIndex& ia, const TriangleMesh& b,
                                                     const MeasureOptions& mo) { return measure_distance(a, ia, b, mo); });
}

std::optional<DistanceReport> measure_as_used_within(const TriangleMesh& placed, const RunContext& ctx, std::size_t samples,
                                                     double bound, double* max_seen) {
    return measured_as_used(placed, ctx, samples, [bound, max_seen](const TriangleMesh& a, const SurfaceIndex& ia, const TriangleMesh& b,
                                                                    const MeasureOptions& mo) {
        return measure_distance_within(a, ia, b, mo, bound, max_seen);
    });
}

}  // namespace pnsimp
