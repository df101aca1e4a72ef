// The collapse stage, Quality::Best's candidates and the choice (docs/method.md#candidates-and-the-choice).
#include "pipeline/candidates.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "collapse/pn_cost.h"
#include "collapse/qem_cost.h"
#include "fit/flat_patches.h"
#include "fit/move_to_surface.h"
#include "fit/surface_check.h"
#include "mesh/creases.h"

namespace pnsimp {

CollapseResult collapse_stage(const std::string& name, const TriangleMesh& work, std::vector<Vec3> normals, std::vector<double> weights,
                              Metric metric, double crease_angle_deg, const Targets& targets, std::size_t input_faces,
                              bool record_log, const RunContext& ctx, TriangleMesh* release) {
    const Config& c = ctx.config;
    const auto t = Clock::now();
    EngineConfig ec;
    ec.face_target = targets.faces;
    ec.vertex_target = targets.vertices;
    ec.max_normal_change_deg = c.max_normal_change_deg;
    if (!c.tiles) ec.faces_per_tile = 0;
    if (c.tile_runner) ec.tile_runner = &*c.tile_runner;
    ec.threads = c.threads;
    ec.record_log = record_log;
    ec.progress = ctx.progress;
    ec.attributes = ctx.attributes;
    ec.attribute_weight = c.attribute_weight;
    CreaseRules cr;
    cr.angle_deg = crease_angle_deg;
    cr.min_edges = c.crease_min_edges;
    cr.max_mean_turn_deg = c.crease_max_turn_deg;
    if (ctx.seams) cr.seams = *ctx.seams;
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
    ctx.record("collapse", name, seconds_since(t));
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

Candidate flat_collapses(const TriangleMesh& work, const Targets& targets, std::size_t input_faces, const RunContext& ctx) {
    return from_engine("qem-flat",
                       collapse_stage("qem-flat", work, ctx.target_normals, {}, Metric::QEM, 0.0, targets, input_faces, false, ctx));
}

FlatReference flat_reference(Candidate own, const RunContext& ctx, bool measure) {
    FlatReference f;
    f.own = std::move(own);
    if (measure) {
        const auto t = Clock::now();
        MeasureOptions fm = FitOptions{}.check;
        fm.threads = ctx.config.threads;
        fm.progress = ctx.progress;
        fm.samples = check_samples(ctx.target.num_faces(), 16 * f.own.mesh.num_faces());  // as for its PN4 tessellation
        const DistanceReport d = measure_distance(ctx.target, *ctx.index, f.own.mesh, fm);
        f.rms = d.rms * ctx.scale;
        f.max = d.max * ctx.scale;
        ctx.record("flat reference", "qem-flat", seconds_since(t), true, 0, d.rms);
    }
    return f;
}

Candidate choose_candidate(std::vector<Candidate> bases, FlatReference flat, const TriangleMesh& work,
                           const Targets& targets, std::size_t input_faces, const RunContext& ctx,
                           SimplifyReport& report) {
    const Config& c = ctx.config;
    const double scale = ctx.scale;
    // Flat QEM's collapses, with the same target, boundaries and creases (without creases, the
    // flat reference's own collapses).
    Candidate qem;
    std::vector<EdgePair> qem_creases;
    if (c.crease_angle_deg > 0) {
        CollapseResult qr = collapse_stage("qem", work, ctx.target_normals, {}, Metric::QEM, c.crease_angle_deg, targets,
                                           input_faces, false, ctx);
        qem_creases = std::move(qr.creases);
        qem = from_engine("qem", std::move(qr));
    } else {
        qem = flat.own;
        qem.name = "qem";
    }
    // With the Hausdorff pass, flat QEM's own output as it is (flat, unplaced) is the maximum to
    // stay within (below).
    const bool try_own = c.flat_patches;
    const double flat_max = c.hausdorff_pass && try_own && flat.max > 0 ? flat.max : std::numeric_limits<double>::infinity();
    qem.mesh = place_base(std::move(qem.mesh), qem_creases, ctx, "qem", qem.placement);
    const std::size_t qem_crease_edges = qem.crease_edges;
    std::vector<Candidate> all = std::move(bases);
    all.push_back(std::move(qem));
    std::vector<double> rms;
    for (const Candidate& k : all) rms.push_back(placed_rms(k.placement));
    // Flat QEM's own base (its collapses without creases, its vertices where its quadrics put
    // them) with flat patches first: on a CAD part most of its faces lie on the input's facets,
    // where the creases' constraint and the move onto the surface cost a flat base accuracy.
    // Only with flat patches, and with their gate: the lowest RMS so far.
    if (try_own) {
        Candidate own = std::move(flat.own);
        own.name = "qem-flat";
        own.crease_edges = qem_crease_edges;  // found on the input, not kept by this base
        FlatFirst of;
        const double gate = *std::min_element(rms.begin(), rms.end());
        if (std::isfinite(gate)) {
            move_to_surface(own.mesh, ctx.target, *ctx.index, ctx.target_normals, /*move=*/false);
            of = flat_first_order(own.mesh, gate, ctx, "qem-flat");
        }
        PlacementReport& p = own.placement;
        p = PlacementReport{};
        p.fit_positions = ctx.fit.positions;
        p.fit_rms_before = of.fit_rms_before;
        p.fit_rms_after = of.fit_rms_after;
        p.fit_kept = of.fit_kept;
        take_flat_first(of, p);
        p.flat_rms_flat_first = of.rms;
        all.push_back(std::move(own));
        rms.push_back(of.rms);
    }
    // The lowest RMS is kept, but a near tie goes to the lower maximum of the same check: on
    // smooth scans flat QEM's base often won by 0.5–2 % of RMS with a much larger Hausdorff
    // distance. The check measures each placed base as it measured it last, so its RMS is the one
    // compared. With the Hausdorff pass the kept base then gets the pass, and if its maximum is
    // still above flat QEM's own output's, the candidate with the lowest RMS among those within
    // that maximum and kHausdorffSwitchMargin of the lowest RMS is kept instead and gets the pass.
    // Ties of RMS or maximum go to the earlier candidate.
    const auto choice_start = Clock::now();
    const std::size_t n = all.size();
    std::vector<double> maxima(n, 0.0);  // model units; 0 where not measured
    auto max_of = [&](std::size_t k) {
        if (maxima[k] == 0)
            maxima[k] = surface_check(all[k].mesh, ctx).max * scale;
        return maxima[k];
    };
    const double lowest = *std::min_element(rms.begin(), rms.end());
    std::size_t pick = std::size_t(std::min_element(rms.begin(), rms.end()) - rms.begin());
    std::vector<char> near(n);
    std::size_t near_count = 0;
    for (std::size_t k = 0; k < n; ++k) near_count += near[k] = std::isfinite(rms[k]) && rms[k] <= kTrialTieMargin * lowest;
    const bool tie = near_count > 1;
    if (tie) {
        pick = SIZE_MAX;
        for (std::size_t k = 0; k < n; ++k)
            if (near[k] && (pick == SIZE_MAX || max_of(k) < max_of(pick))) pick = k;
    }
    ctx.record("choice", all[pick].name, seconds_since(choice_start), true, 0, rms[pick] / scale);
    std::optional<Pass> pass;
    std::string switched_from;
    if (c.hausdorff_pass) {
        // Within flat QEM's maximum, the pass may cost RMS up to the switch margin of the lowest,
        // as a switch may.
        const double goal = std::isfinite(flat_max) ? flat_max / scale : 0, goal_rms = kHausdorffSwitchMargin * lowest / scale;
        pass = hausdorff_pass(all[pick].mesh, ctx, all[pick].name, goal, goal_rms);
        if (std::isfinite(flat_max) && pass->report.max_after * scale > flat_max) {
            std::size_t within = SIZE_MAX;
            for (std::size_t k = 0; k < n; ++k)
                if (k != pick && rms[k] <= kHausdorffSwitchMargin * lowest && max_of(k) <= flat_max &&
                    (within == SIZE_MAX || rms[k] < rms[within]))
                    within = k;
            if (within != SIZE_MAX) {
                switched_from = all[pick].name;
                pick = within;
                pass = hausdorff_pass(all[pick].mesh, ctx, all[pick].name, goal, goal_rms);
            }
        }
    }
    report.candidates.clear();
    for (std::size_t k = 0; k < n; ++k)
        report.candidates.push_back({all[k].name, std::isfinite(rms[k]) ? rms[k] : 0, maxima[k]});
    if (pass && !pass->report.skipped) record_pass(*pass, scale, report);
    report.trial_tie = tie;
    report.hausdorff_flat_max = std::isfinite(flat_max) ? flat_max : 0;
    report.hausdorff_switched_from = switched_from;
    report.trial_kept = all[pick].name;
    return std::move(all[pick]);
}

Candidate adaptive_trials(Candidate first, Candidate flat_own, const TriangleMesh& work, const Targets& targets,
                          std::size_t input_faces, const RunContext& ctx, SimplifyReport& report) {
    const Config& c = ctx.config;
    const double scale = ctx.scale;
    FlatReference flat = flat_reference(std::move(flat_own), ctx, /*measure=*/true);
    report.flat_reference_rms = flat.rms;
    report.flat_reference_max = flat.max;
    const double flat_max = flat.max;
    double lowest = placed_rms(first.placement);
    Candidate kept = std::move(first);
    if (!(lowest <= kCandidateGate * flat.rms)) {
        // The PN surface is not clearly closer than flat QEM's own output (a faceted input, a
        // coarse target): the candidates, with creases and flat patches.
        Candidate drawn_flat = flat.own;  // before the choice takes it
        // (A memory budget may leave the candidates out: their engines run over the whole input.)
        if (c.adaptive_candidates) {
            report.candidates_tried = true;
            Config cc = c;
            cc.crease_angle_deg = c.candidate_crease_angle_deg;
            cc.crease_max_turn_deg = c.candidate_crease_max_turn_deg;
            cc.flat_patches = c.candidate_flat_patches;
            cc.hausdorff_pass = false;
            const RunContext cctx = ctx.with_config(cc);
            // The PN metric's base with creases is not among them: it cost a collapse, a fit and both
            // orders of flat patches, and lost to flat QEM's bases wherever the gate let it run
            // (docs/method.md#the-adaptive-default).
            std::vector<Candidate> bases;
            bases.push_back(std::move(kept));
            kept = choose_candidate(std::move(bases), std::move(flat), work, targets, input_faces, cctx, report);
            if (kept.name != "pn") {  // the candidates' creases
                report.crease_angle_deg = cc.crease_angle_deg;
                report.crease_max_turn_deg = cc.crease_max_turn_deg;
            }
            for (const auto& k : report.candidates)
                if (k.rms > 0) lowest = std::min(lowest, k.rms);
        }
        // Where every candidate measured above flat QEM's own output (a part of flat facets at a
        // coarse target, where no curved patch and no placement does better), that output is
        // the base, drawn flat: every face made flat, its edges split where its neighbours'
        // planes differ, so that its PN surface is flat QEM's mesh and no worse than it.
        if (lowest > flat.rms) {
            const auto t = Clock::now();
            FlatPatchOptions every = ctx.flat;
            every.ratio = std::numeric_limits<double>::infinity();
            const FlatPatchReport fr = flatten_patches(drawn_flat.mesh, ctx.target, *ctx.index, every);
            ctx.record("drawn flat", "flat", seconds_since(t), fr.kept, fr.rms_before, fr.rms_after);
            report.candidates.push_back({"flat", fr.rms_after * scale, 0});
            if (fr.kept && fr.rms_after * scale < lowest) {
                drawn_flat.name = "flat";
                drawn_flat.placement = PlacementReport{};
                drawn_flat.placement.flat_faces = fr.faces;
                drawn_flat.placement.flat_copies = fr.copies;
                drawn_flat.placement.flat_rms_before = fr.rms_before * scale;
                drawn_flat.placement.flat_rms_after = fr.rms_after * scale;
                kept = std::move(drawn_flat);
                lowest = fr.rms_after * scale;
                report.trial_kept = kept.name;
                report.crease_angle_deg = 0;  // its edges are split where its planes meet, not by angle
                report.crease_max_turn_deg = 0;
            }
        }
    }
    // The pass where the kept base's maximum is above flat QEM's: within flat QEM's maximum it may
    // cost RMS up to the switch margin of the lowest.
    if (kept.name == "flat") return kept;  // flat QEM's own maximum already
    // The check is the one the pass starts from: it is not measured twice.
    const auto t = Clock::now();
    const DistanceReport check = surface_check(kept.mesh, ctx);
    ctx.record("maximum check", kept.name, seconds_since(t));
    if (c.hausdorff_pass || check.max * scale > flat_max) {
        const Pass hp = hausdorff_pass(kept.mesh, ctx, kept.name, flat_max / scale, kHausdorffSwitchMargin * lowest / scale,
                                       check);
        if (!hp.report.skipped) record_pass(hp, scale, report);
        report.hausdorff_flat_max = flat_max;
    }
    return kept;
}

}  // namespace pnsimp
