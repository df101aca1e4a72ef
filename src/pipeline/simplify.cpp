// simplify(): the pipeline from top to bottom (docs/method.md#the-pipeline) — repair, the
// unit-diagonal frame, normals and feature weights, the collapses, the placement with its fit and
// flat patches, Quality::Best's candidates and the choice or the error-bounded search, the
// Hausdorff pass, the measurement, and the output in the input's coordinates.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <optional>
#include <system_error>

#include <tbb/task_arena.h>

#include "attributes/attribute_transfer.h"
#include "collapse/engine.h"
#include "mesh/triangle_geometry.h"
#include "pipeline/candidates.h"
#include "pipeline/config.h"
#include "pipeline/error_bound.h"
#include "pipeline/memory_budget.h"
#include "pipeline/run.h"
#include "pipeline/stages.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/simplify.h"
#include "util/progress_check.h"

namespace pnsimp {
namespace {

// The input in a frame centred on its bounding box with unit diagonal: every tolerance of the
// stages is then relative to the model's size, and scaling the input does not change the result.
struct Prepared {
    TriangleMesh work;                  ///< the input in the frame, degenerate faces dropped
    std::vector<Vec3> normals;          ///< its vertex normals (none if unused)
    std::vector<double> weights;        ///< feature weights (none without features)
    TriangleMesh reference_work;        ///< Config::reference in the frame
    std::vector<Vec3> target_normals;   ///< normals of the surface approximated
    Vec3 centre;
    double scale = 1;
};

void repair_stage(TriangleMesh& input, const Config& c, SimplifyReport& report) {
    if (!c.repair) return;
    const auto t = Clock::now();
    RepairOptions o = *c.repair;
    o.progress = progress_held_at(c.progress, 0.0);  // before the collapses: 0
    report.repair = repair(input, o);
    report.repaired = true;
    StageReport s;
    s.name = "repair";
    s.kept = report.repair.changed();
    s.seconds = seconds_since(t);
    report.stages.push_back(s);
}

Prepared prepare(TriangleMesh&& input, const Config& c, SimplifyReport& report) {
    auto t = Clock::now();
    Prepared p;
    const BoundingBox box = bounding_box(input.positions);
    p.centre = 0.5 * (box.min + box.max);
    p.scale = box.diagonal() > 0 ? box.diagonal() : 1.0;
    // The input becomes the working copy, in place.
    const bool file_normals = input.has_normals();
    p.work = std::move(input);
    std::vector<Vec3> input_file_normals = std::move(p.work.normals);
    p.work.normals.clear();
    for (Vec3& q : p.work.positions) q = (q - p.centre) / p.scale;
    const auto kept = std::remove_if(p.work.triangles.begin(), p.work.triangles.end(), [](const Triangle& f) { return is_degenerate(f); });
    report.degenerate_input_faces = std::size_t(p.work.triangles.end() - kept);
    p.work.triangles.erase(kept, p.work.triangles.end());
    if (p.work.triangles.empty()) throw Error(ErrorKind::InvalidMesh, "simplify: the mesh has no non-degenerate face");
    if (c.normals_unused()) {
        report.normals_source = "unused";
    } else if (c.use_file_normals && file_normals) {
        p.normals = std::move(input_file_normals);
        report.normals_source = "file";
    } else {
        p.normals = angle_weighted_normals(p.work);
        report.normals_source = "angle-weighted";
    }
    StageReport setup{"setup", "", 0, 0, true, seconds_since(t)};
    report.stages.push_back(setup);
    if (c.features) {
        t = Clock::now();
        FeatureOptions fo = c.feature;
        fo.threads = c.threads;
        p.weights = compute_features(p.work, p.normals, fo).weight;
        report.stages.push_back({"features", "", 0, 0, true, seconds_since(t)});
    }
    // The surface to approximate: the input, or a reference given with it (a level of detail
    // simplified from a finer level), in the same frame.
    if (c.reference) {
        validate(*c.reference, "simplify reference");
        for (const Vec3& q : c.reference->positions) p.reference_work.positions.push_back((q - p.centre) / p.scale);
        for (const Triangle& f : c.reference->triangles)
            if (!is_degenerate(f)) p.reference_work.triangles.push_back(f);
        if (p.reference_work.triangles.empty())
            throw Error(ErrorKind::InvalidMesh, "simplify: the reference has no non-degenerate face");
        p.target_normals = angle_weighted_normals(p.reference_work);
    } else {
        p.target_normals = p.normals;
    }
    return p;
}

// The input's attributes through a run (docs/method.md#attributes): kept aside as the source of
// the output's while the geometry is simplified on its own, its seams kept as constraints.
struct AttributeRun {
    std::optional<AttributeSource> source;
    std::vector<EdgePair> seams;   ///< in the engine's input
    CornerAttributes corners;      ///< per face corner of the engine's input (attribute quadrics)
    HeldPoints held;               ///< the seams' points in the run's frame

    /// Before repair: the source, and the input left with its geometry only.
    void take(TriangleMesh& input, SimplifyReport& rep) {
        if (!input.has_attributes()) return;
        const auto t = Clock::now();
        rep.attributes = describe_attributes(input);
        source.emplace(input);
        TriangleMesh geometry;
        geometry.positions = std::move(input.positions);
        geometry.triangles = std::move(input.triangles);
        geometry.normals = std::move(input.normals);
        input = std::move(geometry);
        rep.stages.push_back({"attribute source", "", 0, 0, true, seconds_since(t)});
    }
    /// After repair: the seams and corner values on the mesh the engine will have.
    void constrain(TriangleMesh& input, const Config& c, SimplifyReport& rep) {
        if (!source) return;
        // The engine needs the sides of a seam joined: without repair, equal positions are still welded.
        if (!c.repair) {
            RepairOptions weld_only;
            weld_only.remove_degenerate_faces = weld_only.remove_duplicate_faces = weld_only.split_non_manifold_vertices =
                weld_only.orient = weld_only.remove_unreferenced_vertices = false;
            repair(input, weld_only);
        }
        seams = source->seams_of(input);
        rep.attribute_seam_edges = seams.size();
        if (c.attribute_weight > 0) {
            corners.width = source->width();
            corners.values = source->corner_values(input);
        }
    }
    /// In the run's frame: every stage keeps the seams and their points.
    void hold(const TriangleMesh& work, RunContext& ctx) {
        ctx.seams = seams.empty() ? nullptr : &seams;
        ctx.attributes = corners.width ? &corners : nullptr;
        if (seams.empty()) return;
        std::vector<Vec3> points;
        for (const EdgePair& e : seams) points.push_back(work.positions[e[0]]), points.push_back(work.positions[e[1]]);
        held = HeldPoints(points);
        ctx.held = &held;
        ctx.fit.held = &held;
    }
    /// The output base (model units) gets the input's attributes.
    void give(TriangleMesh& base, int threads, SimplifyReport& rep) const {
        if (!source) return;
        const auto t = Clock::now();
        rep.attribute_copies = source->transfer_to(base, threads);
        rep.stages.push_back({"attributes", "", 0, 0, true, seconds_since(t)});
    }
};

void record_measurement(const DistanceReport& d, double scale, SimplifyReport& r) {
    r.measured = true;
    r.measured_max = d.max * scale;
    r.measured_mean = d.mean * scale;
    r.measured_rms = d.rms * scale;
    r.measured_diagonal = d.diagonal * scale;
    r.error_samples = d.a_to_b.area_samples;
}

// The kept candidate's figures in the report.
void describe(const Candidate& k, SimplifyReport& r) {
    r.collapses = k.engine.collapses;
    r.rejected_link = k.engine.rejected_link;
    r.rejected_flip = k.engine.rejected_flip;
    r.rejected_boundary = k.engine.rejected_boundary;
    r.rejected_locked = k.engine.rejected_locked;
    r.max_cost = k.engine.max_cost;
    r.locked_vertices = k.locked_vertices;
    r.crease_edges = k.crease_edges;
    const PlacementReport& p = k.placement;
    r.surface_moves_refused = p.surface_moves_refused;
    r.base_crease_edges = p.base_crease_edges;
    r.crease_copies = p.crease_copies;
    r.fit_rms_before = p.fit_rms_before;
    r.fit_rms_after = p.fit_rms_after;
    r.fit_kept = p.fit_kept;
    r.fit_skipped = p.fit_skipped;
    r.fit_positions = p.fit_positions;
    r.flat_faces = p.flat_faces;
    r.flat_copies = p.flat_copies;
    r.flat_rms_before = p.flat_rms_before;
    r.flat_rms_after = p.flat_rms_after;
    r.flat_rms_fit_first = p.flat_rms_fit_first;
    r.flat_rms_flat_first = p.flat_rms_flat_first;
    r.flat_first = p.flat_first;
}

void describe_method(const Config& c, SimplifyReport& r) {
    r.metric = c.output == Metric::PN ? "pn" : "qem";
    r.collapse_metric = c.collapse == Metric::PN ? "pn" : "qem";
    r.quality = c.quality;
    r.lambda = c.lambda;
    r.lambda_normalized = c.lambda_normalized && c.collapse == Metric::PN;
    r.features = c.features;
    r.feature_rule = c.feature.rule == WeightRule::Step ? "step" : "ramp";
    r.feature_inheritance = c.inheritance == WeightInheritance::Max ? "max" : "sum";
    r.crease_angle_deg = c.crease_angle_deg;
    r.crease_max_turn_deg = c.crease_max_turn_deg;
    r.crease_min_edges = c.crease_min_edges;
    r.crease_min_base_edges = c.crease_min_base_edges;
    r.error_factor = c.error_factor;
    r.max_error = c.max_error;
}

// The first collapses (the run's metric, to the targets), and flat QEM's own output where the
// adaptive default will want it (its base is fitted). An input too small for tiles collapses on
// one thread, so flat QEM's collapses run beside it, on a thread of their own: they read the
// input as the first collapses do, and see only the stop of a cancel (their progress does not
// call the caller's, which may be Python's and is called from this thread alone). Their stage is
// reported after the first collapses', as when they ran after them. On return ctx.progress is
// held at 1: every later stage reports 1 (and sees a cancel).
struct FirstCollapses {
    CollapseResult run;
    bool adaptive = false;  ///< the adaptive default, whose base is fitted
    Candidate flat_own;     ///< flat QEM's own output where adaptive, else empty
};

FirstCollapses first_collapses(Prepared& p, const Config& c, const Targets& targets, bool bounded, bool release, RunContext& ctx,
                               SimplifyReport& rep) {
    std::atomic<bool> stop_beside{false};
    std::vector<StageReport> beside_stages;
    RunContext beside = ctx.with_config(c);
    beside.stages = &beside_stages;
    beside.progress = [&stop_beside](double) { return !stop_beside.load(std::memory_order_relaxed); };
    std::future<Candidate> flat_beside;
    const std::size_t expected_faces = targets.faces ? targets.faces : 2 * targets.vertices;
    const int cores = c.threads > 0 ? c.threads : tbb::this_task_arena::max_concurrency();
    // Only where the budget counts the candidates' engine (which the second engine stays within).
    if (c.adaptive && c.adaptive_candidates && !release && !bounded && cores > 1 && rep.input_faces < 2 * kFacesPerTile &&
        ctx.fit.fits(expected_faces)) {
        try {
            flat_beside = std::async(std::launch::async, [&] { return flat_collapses(p.work, targets, rep.input_faces, beside); });
        } catch (const std::system_error&) {  // no thread to be had: it runs after the first collapses
        }
    }
    const auto stop_and_wait = [&] {
        stop_beside = true;
        if (flat_beside.valid()) flat_beside.wait();
    };
    FirstCollapses r;
    try {
        r.run = collapse_stage(c.collapse == Metric::PN ? "pn" : "qem", p.work, std::move(p.normals), std::move(p.weights), c.collapse,
                               c.crease_angle_deg, targets, rep.input_faces, bounded, ctx, release ? &p.work : nullptr);
    } catch (...) {
        stop_and_wait();
        throw;
    }
    rep.stop = r.run.stats.stop == EngineStop::Target ? StopReason::Target : StopReason::NoLegalCollapse;
    if (c.progress) {  // the collapses are done: every later stage reports 1 (and sees a cancel)
        ctx.progress = progress_held_at(c.progress, 1.0);
        ctx.fit.check.progress = ctx.flat.check.progress = ctx.progress;
    }
    // Flat QEM's output is collapsed before the input's index is built (by the caller): its engine
    // beside the index was the default's peak on large inputs.
    r.adaptive = c.adaptive && ctx.fit.fits(r.run.mesh.num_faces());  // as place_base's fit will decide
    if (flat_beside.valid()) {
        try {
            while (flat_beside.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready)
                report_progress(ctx.progress, 1.0, "simplification");
        } catch (...) {
            stop_and_wait();
            throw;
        }
        Candidate flat = flat_beside.get();
        if (r.adaptive) {
            r.flat_own = std::move(flat);
            rep.stages.insert(rep.stages.end(), beside_stages.begin(), beside_stages.end());
        }
    } else if (r.adaptive) {
        r.flat_own = flat_collapses(p.work, targets, rep.input_faces, ctx);
    }
    return r;
}

}  // namespace

SimplifyResult run_pipeline(TriangleMesh&& input, Config c) {
    const auto t_all = Clock::now();
    validate(input, "simplify input");
    // Before the collapses: 0 between the set-up's steps (each up to a second on a large mesh),
    // so that a cancel is seen there too.
    const auto setup_step = [&c] { report_progress(c.progress, 0.0, "simplification"); };
    SimplifyResult result;
    SimplifyReport& rep = result.report;
    // The budget is checked before any work, on the input's faces as given.
    const MemoryPlan memory = plan_within_budget(input, c, rep);
    c.adaptive_candidates = memory.candidates;
    setup_step();
    describe_method(c, rep);
    AttributeRun attributes;
    attributes.take(input, rep);
    setup_step();
    repair_stage(input, c, rep);
    // Faces that are all points or lines (repair keeps a face whose corners are distinct but on
    // one line) leave no surface to simplify, place on or measure.
    if (std::none_of(input.triangles.begin(), input.triangles.end(), [&](const Triangle& t) { return has_area(input, t); }))
        throw Error(ErrorKind::InvalidMesh, "simplify input: every face has zero area (its corners on one line): there is no surface to simplify");
    setup_step();
    attributes.constrain(input, c, rep);
    if (c.max_error_relative) {
        c.max_error *= bounding_box(input.positions).diagonal();
        c.max_error_relative = false;
        rep.max_error = c.max_error;
    }
    rep.input_vertices = input.num_vertices();
    rep.input_faces = input.num_faces();
    check_targets(c, rep.input_faces, rep.input_vertices);
    Prepared p = prepare(std::move(input), c, rep);
    setup_step();
    const TriangleMesh& target = c.reference ? p.reference_work : p.work;
    RunContext ctx{c, target, p.target_normals};
    ctx.scale = p.scale;
    ctx.fit.positions = c.fit_positions;
    ctx.fit.crease_angle_deg = 0;  // creases are split in the base
    ctx.fit.threads = c.threads;
    ctx.flat.threads = c.threads;
    ctx.stages = &rep.stages;
    ctx.progress = c.progress;
    attributes.hold(p.work, ctx);

    // The input's normals outlive the move into the engine only where the error-bounded replay
    // starts from them again (without a reference they are the target's).
    const bool bounded = c.max_error > 0;
    std::vector<Vec3> reference_replay_normals;
    if (bounded && c.reference) reference_replay_normals = p.normals;
    // Nothing reads the input's copy again without placement on the surface, a measurement or a
    // replay: it goes once the engine has its own (a third of flat QEM's peak memory is copies).
    const bool release = !c.reference && !c.surface && !bounded && !c.measure;
    const Targets targets = resolved_targets(c, rep.input_faces);
    FirstCollapses first = first_collapses(p, c, targets, bounded, release, ctx, rep);
    CollapseResult& run = first.run;
    Candidate& flat_own = first.flat_own;
    const bool adaptive = first.adaptive;
    // The engine is gone: its mesh goes before the spatial index is built (the two would
    // otherwise share the peak).
    std::optional<SurfaceIndex> index;
    if (c.surface || bounded || c.measure) index = SurfaceIndex::borrowing(target, ctx.progress, memory.tree);  // `target` outlives it, unchanged
    ctx.index = index ? &*index : nullptr;

    Candidate kept;
    std::optional<DistanceReport> error;
    if (bounded) {
        TriangleMesh start = p.work;
        start.normals = c.reference ? std::move(reference_replay_normals) : p.target_normals;
        error.emplace();
        kept = error_bounded_search(start, run, ctx, rep, *error);
    } else {
        kept.name = c.collapse == Metric::PN ? "pn" : "qem";
        kept.engine = run.stats;
        kept.locked_vertices = run.locked_vertices;
        kept.crease_edges = run.input_creases.size();
        kept.mesh = place_base(std::move(run.mesh), run.creases, ctx, kept.name, kept.placement);
        if (c.qem_trial) {
            // Flat QEM's own base: a candidate with flat patches, the same collapses as the flat
            // candidate without creases, and the pass's goal with the pass.
            FlatReference flat;
            if (c.flat_patches || c.crease_angle_deg == 0)
                flat = flat_reference(flat_collapses(p.work, targets, rep.input_faces, ctx), ctx, c.hausdorff_pass && c.flat_patches);
            std::vector<Candidate> bases;
            bases.push_back(std::move(kept));
            kept = choose_candidate(std::move(bases), std::move(flat), p.work, targets, rep.input_faces, ctx, rep);
            rep.candidates_tried = true;
            rep.stop = kept.engine.stop == EngineStop::Target ? StopReason::Target : StopReason::NoLegalCollapse;
        } else if (adaptive && !kept.placement.fit_skipped) {
            kept = adaptive_trials(std::move(kept), std::move(flat_own), p.work, targets, rep.input_faces, ctx, rep);
            rep.stop = kept.engine.stop == EngineStop::Target ? StopReason::Target : StopReason::NoLegalCollapse;
        } else if (c.hausdorff_pass && !kept.placement.fit_skipped) {
            const Pass hp = hausdorff_pass(kept.mesh, ctx, kept.name);
            if (!hp.report.skipped) record_pass(hp, p.scale, rep);
        }
        // The stages of the candidates not chosen made nothing of the output.
        for (StageReport& s : rep.stages)
            if (!s.candidate.empty() && s.candidate != kept.name) s.kept = false;
        if (c.measure) {
            const auto t = Clock::now();
            error = measure_as_used(kept.mesh, ctx, c.error_samples ? c.error_samples : kOutputSamples);
            ctx.record("measure", "", seconds_since(t), true, 0, error->rms);
        }
    }
    describe(kept, rep);
    if (error) record_measurement(*error, p.scale, rep);
    result.mesh = std::move(kept.mesh);
    for (Vec3& q : result.mesh.positions) q = q * p.scale + p.centre;
    attributes.give(result.mesh, c.threads, rep);
    rep.base_normals = c.fit && !rep.fit_skipped ? "fit" : c.surface ? "surface" : "carried";
    rep.output_vertices = result.mesh.num_vertices();
    rep.output_faces = result.mesh.num_faces();
    rep.max_cost *= p.scale * p.scale;
    rep.seconds = seconds_since(t_all);
    return result;
}

namespace {

TriangleMesh copy_for(const TriangleMesh& input, const Config& c) {
    // The copy takes the file's normals only where they can be read.
    TriangleMesh m = input;
    if (!c.use_file_normals) m.normals.clear();
    return m;
}

}  // namespace

SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options) {
    const Config c = resolve_config(options, nullptr);
    return run_pipeline(copy_for(input, c), c);
}

SimplifyResult simplify(TriangleMesh&& input, const SimplifyOptions& options) {
    return run_pipeline(std::move(input), resolve_config(options, nullptr));
}

SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options, const ExpertOptions& expert) {
    const Config c = resolve_config(options, &expert);
    return run_pipeline(copy_for(input, c), c);
}

SimplifyResult simplify(TriangleMesh&& input, const SimplifyOptions& options, const ExpertOptions& expert) {
    return run_pipeline(std::move(input), resolve_config(options, &expert));
}

}  // namespace pnsimp
