// The collapse stage, Quality::Best's candidates and the choice (docs/method.md#candidates-and-the-choice).
#include "pipeline/candidates.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "collapse/pn_cost.h"
#include "collapse/qem_cost.h"
#include "fit/move_to_surface.h"
#include "fit/surface_check.h"
#include "mesh/creases.h"

namespace pnsimp {

CollapseResult collapse_stage(const TriangleMesh& work, std::vector<Vec3> normals, std::vector<double> weights,
                              Metric metric, double crease_angle_deg, const Targets& targets, std::size_t input_faces,
                              bool record_log, const RunContext& ctx, TriangleMesh* release) {
    const Config& c = ctx.config;
    const auto t = Clock::now();
    EngineConfig ec;
    ec.face_target = targets.faces;
    ec.vertex_target = targets.vertices;
    ec.max_normal_change_deg = c.max_normal_change_deg;
    ec.threads = c.threads;
    ec.record_log = record_log;
    ec.progress = c.progress;
    CreaseRules cr;
    cr.angle_deg = crease_angle_deg;
    cr.min_edges = c.crease_min_edges;
    if (crease_angle_deg > 0) {
        // Lines shorter than crease_min_base_edges edges of the base at its target: a feature the
        // base cannot draw with two edges only holds collapses back (docs/method.md#creases). The
        // target as resolved for the input's face count (degenerate faces included); a vertex
        // target stands for twice as many faces.
        const Targets goal = resolved_targets(c, input_faces);
        const double target = goal.faces ? double(goal.faces) : 2.0 * double(goal.vertices);
        if (target > 0 && c.crease_min_base_edges > 0)
            cr.min_length = c.crease_min_base_edges * equilateral_edge_length(work.positions, work.triangles, target);
    }
    CollapseResult r;
    if (metric == Metric::PN) {
        PnCostConfig pc;
        pc.lambda = c.lambda;
        pc.normalized = c.lambda_normalized;
        pc.boundary_weight = c.boundary_weight_for(Metric::PN);
        pc.inherit_sum = c.inheritance == WeightInheritance::Sum;
        pc.threads = c.threads;
        r = collapse_pn(work, std::move(normals), std::move(weights), cr, ec, pc, release);
    } else {
        QemCostConfig qc;
        qc.boundary_weight = c.boundary_weight_for(Metric::QEM);
        qc.threads = c.threads;
        r = collapse_qem(work, std::move(normals), cr, ec, qc, release);
    }
    ctx.record("collapse", metric == Metric::PN ? "pn" : "qem", seconds_since(t));
    return r;
}

namespace {

Candidate from_engine(std::string name, CollapseResult&& r) {
    Candidate c;
    c.name = std::move(name);
    c.mesh = std::move(r.mesh);
    c.engine = r.stats;
    c.locked_vertices = r.locked_vertices;
    c.crease_edges = r.input_creases.size();
    return c;
}

}  // namespace

Candidate choose_candidate(Candidate pn, const TriangleMesh& work, const Targets& targets, std::size_t input_faces,
                           const RunContext& ctx, SimplifyReport& report) {
    const Config& c = ctx.config;
    const double scale = ctx.scale;
    // Flat QEM's collapses, with the same target, boundaries and creases.
    CollapseResult qr = collapse_stage(work, ctx.target_normals, {}, Metric::QEM, c.crease_angle_deg, targets, input_faces,
                                       false, ctx);
    const std::vector<EdgePair> qem_creases = std::move(qr.creases);
    Candidate qem = from_engine("qem", std::move(qr));
    // Flat QEM's own base (its collapses without creases, its vertices where its quadrics put
    // them) with flat patches first: on a CAD part most of its faces lie on the input's facets,
    // where the creases' constraint and the move onto the surface cost a flat base accuracy.
    // Only with flat patches, and with their gate.
    const bool try_own = c.flat_patches;
    Candidate own;
    own.name = "qem-flat";
    if (try_own && c.crease_angle_deg > 0) {
        own = from_engine("qem-flat", collapse_stage(work, ctx.target_normals, {}, Metric::QEM, 0.0, targets, input_faces,
                                                     false, ctx));
    } else if (try_own) {
        own.mesh = qem.mesh;  // no creases: the same collapses
        own.engine = qem.engine;
        own.locked_vertices = qem.locked_vertices;
        own.crease_edges = qem.crease_edges;
    }
    // With the Hausdorff pass, flat QEM's own output as it is (flat, unplaced) is the maximum to
    // stay within (below).
    double flat_max = std::numeric_limits<double>::infinity();
    if (c.hausdorff_pass && try_own) {
        MeasureOptions fm = FitOptions{}.check;
        fm.threads = c.threads;
        fm.samples = check_samples(ctx.target.num_faces(), 16 * own.mesh.num_faces());  // as for its PN4 tessellation
        flat_max = measure_distance(ctx.target, *ctx.index, own.mesh, fm).max * scale;
    }
    qem.mesh = place_base(std::move(qem.mesh), qem_creases, ctx, "qem", qem.placement);
    const double rms_pn = placed_rms(pn.placement), rms_qem = placed_rms(qem.placement);
    FlatFirst of;
    if (try_own && std::isfinite(std::min(rms_pn, rms_qem))) {
        move_to_surface(own.mesh, ctx.target, *ctx.index, ctx.target_normals, /*move=*/false);
        of = flat_first_order(own.mesh, std::min(rms_pn, rms_qem), ctx, "qem-flat");
    }
    // The lowest RMS is kept, but a near tie goes to the lower maximum of the same check: on
    // smooth scans flat QEM's base often won by 0.5–2 % of RMS with a much larger Hausdorff
    // distance. The check measures each placed base as it measured it last, so its RMS is the one
    // compared. With the Hausdorff pass the kept base then gets the pass, and if its maximum is
    // still above flat QEM's own output's, the candidate with the lowest RMS among those within
    // that maximum and kHausdorffSwitchMargin of the lowest RMS is kept instead and gets the pass.
    const auto choice_start = Clock::now();
    const char* const names[] = {"pn", "qem", "qem-flat"};
    const double rms[] = {rms_pn, rms_qem, of.rms};
    TriangleMesh* const meshes[] = {&pn.mesh, &qem.mesh, &own.mesh};
    double maxima[3] = {0, 0, 0};  // model units; 0 where not measured
    auto max_of = [&](int k) {
        if (maxima[k] == 0)
            maxima[k] = pn_surface_error(*meshes[k], ctx.target, *ctx.index, 4, 0.0, FitOptions{}.check, c.threads).max * scale;
        return maxima[k];
    };
    const double lowest = std::min({rms_pn, rms_qem, of.rms});
    int pick = of.rms < std::min(rms_pn, rms_qem) ? 2 : rms_qem < rms_pn ? 1 : 0;
    bool near[3];
    for (int k = 0; k < 3; ++k) near[k] = std::isfinite(rms[k]) && rms[k] <= kTrialTieMargin * lowest;
    const bool tie = near[0] + near[1] + near[2] > 1;
    if (tie) {
        pick = -1;
        for (int k = 0; k < 3; ++k)
            if (near[k] && (pick < 0 || max_of(k) < max_of(pick))) pick = k;
    }
    ctx.record("choice", names[pick], seconds_since(choice_start), true, 0, rms[pick] / scale);
    std::optional<Pass> pass;
    std::string switched_from;
    if (c.hausdorff_pass) {
        // Within flat QEM's maximum, the pass may cost RMS up to the switch margin of the lowest,
        // as a switch may.
        const double goal = std::isfinite(flat_max) ? flat_max / scale : 0, goal_rms = kHausdorffSwitchMargin * lowest / scale;
        pass = hausdorff_pass(*meshes[pick], ctx, names[pick], goal, goal_rms);
        if (std::isfinite(flat_max) && pass->report.max_after * scale > flat_max) {
            int within = -1;
            for (int k = 0; k < 3; ++k)
                if (k != pick && rms[k] <= kHausdorffSwitchMargin * lowest && max_of(k) <= flat_max &&
                    (within < 0 || rms[k] < rms[within]))
                    within = k;
            if (within >= 0) {
                switched_from = names[pick];
                pick = within;
                pass = hausdorff_pass(*meshes[pick], ctx, names[pick], goal, goal_rms);
            }
        }
    }
    Candidate chosen;
    if (pick == 1) {
        chosen = std::move(qem);
    } else if (pick == 2) {
        chosen = std::move(own);
        chosen.crease_edges = qem.crease_edges;  // found on the input, not kept by this base
        PlacementReport& p = chosen.placement;
        p = PlacementReport{};
        p.fit_positions = ctx.fit.positions;
        p.fit_rms_before = of.fit_rms_before;
        p.fit_rms_after = of.fit_rms_after;
        p.fit_kept = of.fit_kept;
        take_flat_first(of, p);
        p.flat_rms_flat_first = of.rms;
    } else {
        chosen = std::move(pn);
    }
    report.trial_rms_pn = rms_pn;
    report.trial_rms_qem = rms_qem;
    report.trial_rms_qem_flat = std::isfinite(of.rms) ? of.rms : 0;
    if (pass && !pass->report.skipped) record_pass(*pass, scale, report);
    report.trial_tie = tie;
    report.hausdorff_flat_max = std::isfinite(flat_max) ? flat_max : 0;
    report.hausdorff_switched_from = switched_from;
    report.trial_max_pn = maxima[0];
    report.trial_max_qem = maxima[1];
    report.trial_max_qem_flat = maxima[2];
    report.trial_kept = names[pick];
    return chosen;
}

}  // namespace pnsimp
