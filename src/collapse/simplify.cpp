// simplify(): options, normalisation to a unit-diagonal frame, normals, feature weights, the
// engine, and the output in the input's coordinates (SPEC §5).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "collapse/collapse_engine.h"
#include "fit/flat_patches.h"
#include "fit/surface_check.h"
#include "mesh/creases.h"
#include "pnsimp/errors.h"
#include "fit/fit_pn_surface.h"
#include "pnsimp/measure.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

namespace pnsimp {
namespace {

// The trial's tie and the pass's margin are public (simplify.h): the CLI's help quotes them.
constexpr double tie_margin = kTrialTieMargin;
constexpr double switch_margin = kHausdorffSwitchMargin;

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_options(const SimplifyOptions& o, std::size_t faces, std::size_t vertices) {
    auto bad = [](const std::string& m) { throw Error(ErrorKind::InvalidArgument, m); };
    if (o.target_faces == 0 && o.target_vertices == 0 && o.target_ratio == 0 && o.max_error == 0)
        bad("no target: give a face count, a vertex count, a ratio or a maximum error");
    if (!(o.max_error >= 0) || !std::isfinite(o.max_error)) bad("maximum error must be a finite number ≥ 0");
    if (o.error_factor < 1 || o.error_factor > 64) bad("error tessellation factor must be in [1, 64]");
    if (o.target_faces > faces)
        bad("target of " + std::to_string(o.target_faces) + " faces is above the input's " + std::to_string(faces));
    if (o.target_faces == 0 && o.target_vertices > vertices)
        bad("target of " + std::to_string(o.target_vertices) + " vertices is above the input's " + std::to_string(vertices));
    if (o.target_ratio != 0 && !(o.target_ratio > 0 && o.target_ratio <= 1))
        bad("ratio must be in (0, 1], got " + std::to_string(o.target_ratio));
    const auto L = resolved_lambda(o).lambda;  // an all-zero λ resolves to the mix's own
    if (!(L[0] >= 0 && L[1] >= 0 && L[2] >= 0) || std::abs(L[0] + L[1] + L[2] - 1.0) > 1e-9)
        bad("lambda must be three non-negative numbers summing to 1 (or all zero for the mix's own)");
    if (!(o.max_normal_change_deg > 0 && o.max_normal_change_deg <= 180))
        bad("max normal change must be in (0, 180] degrees");
    if (!(o.crease_min_base_edges >= 0) || !std::isfinite(o.crease_min_base_edges))
        bad("crease minimum in base edges must be a finite number ≥ 0");
    if (const double w = resolved_boundary_weight(o); !(w >= 0) || !std::isfinite(w))
        bad("boundary weight must be a finite number ≥ 0");
    if (o.qem_trial && (o.metric != Metric::PN || o.base_normals == BaseNormals::Carried ||
                        o.base_normals == BaseNormals::Surface || o.max_error > 0 || o.reference))
        bad("the QEM trial needs the PN metric with a fit (normals auto or fit), no maximum error and no reference");
    if (o.hausdorff_pass && (o.metric != Metric::PN || o.base_normals == BaseNormals::Carried ||
                             o.base_normals == BaseNormals::Surface || o.max_error > 0))
        bad("the Hausdorff pass needs the PN metric with a fit (normals auto or fit) and no maximum error");
}

// The RMS of a placed base's PN surface as place() measured it last: the fit's check, or flat
// patches' if they were kept (infinite if the fit was skipped: nothing was measured).
double placed_rms(const SimplifyStats& s) {
    if (s.fit_skipped) return std::numeric_limits<double>::infinity();
    if (s.flat_faces > 0) return s.flat_rms_after;
    return s.fit_kept ? s.fit_rms_after : s.fit_rms_before;
}

// SPEC §7: each base vertex goes to its closest point on the input and takes the input's
// smoothed normal there. A move that would turn a face around the vertex by 90° or more, or
// leave it without area, is not made (the vertex keeps its place and gets the normal of its
// closest point). Returns how many moves were refused. With `move` false only the normals are
// set (flat QEM's own base in the QEM trial keeps its vertices where its quadrics put them).
std::size_t move_to_surface(TriangleMesh& base, const TriangleMesh& input, const SurfaceIndex& index,
                            const std::vector<Vec3>& input_normals, bool move = true) {
    const std::size_t nv = base.num_vertices();
    std::vector<Vec3> target(nv), normal(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const SurfaceIndex::Hit h = index.closest(base.positions[i]);
        const Triangle& t = input.triangles[h.face];
        const Vec3 &a = input.positions[t[0]], &b = input.positions[t[1]], &c = input.positions[t[2]];
        const Vec3 n = cross(b - a, c - a);
        const double nn = squared_norm(n);
        // Barycentric coordinates of the closest point (inside or on its triangle).
        const double wa = nn > 0 ? std::max(0.0, dot(cross(b - h.point, c - h.point), n) / nn) : 1.0 / 3;
        const double wb = nn > 0 ? std::max(0.0, dot(cross(c - h.point, a - h.point), n) / nn) : 1.0 / 3;
        const double wc = std::max(0.0, 1.0 - wa - wb);
        Vec3 s = normalized(wa * input_normals[t[0]] + wb * input_normals[t[1]] + wc * input_normals[t[2]]);
        if (squared_norm(s) == 0) s = normalized(n);
        target[i] = h.point;
        normal[i] = s;
    }
    if (!move) {
        for (std::size_t i = 0; i < nv; ++i) base.normals[i] = normal[i];
        return 0;
    }
    std::vector<std::vector<std::uint32_t>> faces_of(nv);
    for (std::size_t f = 0; f < base.num_faces(); ++f)
        for (auto v : base.triangles[f]) faces_of[v].push_back(std::uint32_t(f));
    std::size_t refused = 0;
    for (std::size_t i = 0; i < nv; ++i) {  // in index order: deterministic
        const Vec3 old = base.positions[i];
        bool ok = true;
        for (auto f : faces_of[i]) {
            const Triangle& t = base.triangles[f];
            auto at = [&](std::uint32_t v) { return v == i ? target[i] : base.positions[v]; };
            const Vec3 before = cross(base.positions[t[1]] - base.positions[t[0]], base.positions[t[2]] - base.positions[t[0]]);
            const Vec3 after = cross(at(t[1]) - at(t[0]), at(t[2]) - at(t[0]));
            if (!(dot(before, after) > 0)) ok = false;
        }
        if (ok) base.positions[i] = target[i];
        else {
            base.positions[i] = old;
            ++refused;
        }
        base.normals[i] = normal[i];
    }
    return refused;
}

void copy_placement_stats(const SimplifyStats& from, SimplifyStats& to) {
    to.surface_moves_refused = from.surface_moves_refused;
    to.base_crease_edges = from.base_crease_edges;
    to.crease_copies = from.crease_copies;
    to.fit_rms_before = from.fit_rms_before;
    to.fit_rms_after = from.fit_rms_after;
    to.fit_kept = from.fit_kept;
    to.fit_skipped = from.fit_skipped;
    to.fit_positions = from.fit_positions;
    to.time_fit = from.time_fit;
    to.flat_faces = from.flat_faces;
    to.flat_copies = from.flat_copies;
    to.flat_rms_before = from.flat_rms_before;
    to.flat_rms_after = from.flat_rms_after;
    to.flat_rms_fit_first = from.flat_rms_fit_first;
    to.flat_rms_flat_first = from.flat_rms_flat_first;
    to.flat_first = from.flat_first;
}

void record_measurement(const DistanceReport& d, double scale, SimplifyStats& st) {
    st.measured = true;
    st.measured_max = d.max * scale;
    st.measured_mean = d.mean * scale;
    st.measured_rms = d.rms * scale;
    st.measured_diagonal = d.diagonal * scale;
}

}  // namespace

SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options) {
    // The copy takes the file's normals only where they can be read.
    return simplify(TriangleMesh{input.positions, input.triangles, options.use_file_normals ? input.normals : std::vector<Vec3>{}},
                    options);
}

SimplifyResult simplify(TriangleMesh&& input, const SimplifyOptions& options) {
    validate(input, "simplify input");
    auto t0 = Clock::now();
    SimplifyResult result;
    SimplifyStats& st = result.stats;
    st.input_vertices = input.num_vertices();
    st.input_faces = input.num_faces();
    check_options(options, input.num_faces(), input.num_vertices());

    // Work in a frame centred on the bounding box with unit diagonal: every tolerance below is
    // then relative to the model's size, and scaling the input does not change the result.
    const BoundingBox box = bounding_box(input.positions);
    const Vec3 centre = 0.5 * (box.min + box.max);
    const double scale = box.diagonal() > 0 ? box.diagonal() : 1.0;
    // The input becomes the working copy, in place.
    const bool file_normals = input.has_normals();
    TriangleMesh work = std::move(input);
    std::vector<Vec3> input_file_normals = std::move(work.normals);
    work.normals.clear();
    for (Vec3& p : work.positions) p = (p - centre) / scale;
    const auto kept = std::remove_if(work.triangles.begin(), work.triangles.end(), [](const Triangle& t) { return is_degenerate(t); });
    st.degenerate_input_faces = std::size_t(work.triangles.end() - kept);
    work.triangles.erase(kept, work.triangles.end());
    if (work.triangles.empty()) throw Error(ErrorKind::InvalidMesh, "simplify: the mesh has no non-degenerate face");

    std::vector<Vec3> normals;
    // Flat QEM with carried normals never reads the input's vertex normals (its output's are
    // recomputed from the base mesh), so they are neither computed nor stored.
    const bool normals_unused = options.metric == Metric::QEM && !options.reference &&
                                (options.base_normals == BaseNormals::Auto || options.base_normals == BaseNormals::Carried);
    if (normals_unused) {
        st.normals_source = "unused";
    } else if (options.use_file_normals && file_normals) {
        normals = std::move(input_file_normals);
        st.normals_source = "file";
    } else {
        normals = angle_weighted_normals(work);
        st.normals_source = "angle-weighted";
    }
    st.time_setup = since(t0);

    t0 = Clock::now();
    std::vector<double> weights;
    if (options.features && options.metric == Metric::PN) {
        FeatureOptions fo = options.feature;
        fo.threads = options.threads;
        weights = compute_features(work, normals, fo).weight;
    }
    st.time_curvature = since(t0);

    // The surface to approximate: the input, or a reference given with it (a level of detail
    // simplified from a finer level), in the same frame.
    TriangleMesh reference_work;
    if (options.reference) {
        validate(*options.reference, "simplify reference");
        for (const Vec3& p : options.reference->positions) reference_work.positions.push_back((p - centre) / scale);
        for (const Triangle& t : options.reference->triangles)
            if (!is_degenerate(t)) reference_work.triangles.push_back(t);
        if (reference_work.triangles.empty()) throw Error(ErrorKind::InvalidMesh, "simplify: the reference has no non-degenerate face");
    }
    const TriangleMesh& target = options.reference ? reference_work : work;
    const std::vector<Vec3> target_normals = options.reference ? angle_weighted_normals(reference_work) : normals;

    t0 = Clock::now();
    // The input's normals outlive the move into the engine only where they are needed again: as
    // the target's normals (placement) and as the start of the error-bounded replay.
    std::vector<Vec3> kept_input_normals;
    if (options.reference && options.max_error > 0) kept_input_normals = normals;
    const std::vector<Vec3>& input_normals = options.reference ? kept_input_normals : target_normals;
    // Optional only so that it can go before the index is built (below).
    std::optional<CollapseEngine> engine;
    const SimplifyStats before_engine = st;  // the QEM trial's engine starts from here
    engine.emplace(work, std::move(normals), std::move(weights), options, st);
    engine->record_log(options.max_error > 0);  // the error-bounded search replays it
    const bool pn_auto = options.base_normals == BaseNormals::Auto && options.metric == Metric::PN;
    const bool fit = options.base_normals == BaseNormals::Fit || pn_auto;
    const bool surface = fit || options.base_normals == BaseNormals::Surface;
    // Nothing reads the input's copy again without placement on the surface, a measurement or a
    // replay: it goes before the engine runs (a third of the peak memory of flat QEM is copies).
    if (!options.reference && !surface && !(options.max_error > 0) && !options.measure_output) work = TriangleMesh{};
    st.time_setup += since(t0);

    const auto [face_target, vertex_target] = resolved_targets(options, st.input_faces);
    engine->run(face_target, vertex_target);

    t0 = Clock::now();
    // Without the error-bounded search nothing reads the engine again: its mesh is taken and the
    // engine goes before the spatial index is built (the two would otherwise share the peak).
    TriangleMesh simplified;
    std::vector<CollapseEngine::EdgePair> simplified_creases;
    if (!(options.max_error > 0)) {
        simplified = engine->extract();
        simplified_creases = engine->extract_creases();
        engine.reset();
    }
    std::optional<SurfaceIndex> index;
    if (surface || options.max_error > 0 || options.measure_output) index.emplace(target);
    // The base as it is output (in the work frame): the engine's mesh, then the placement.
    // A PN base keeps its creases as split vertices (SPEC §7): its layout then needs no angle,
    // which on a coarse base would also take smooth but strongly curved edges for creases.
    const bool split = options.metric == Metric::PN && options.crease_angle_deg > 0;
    const double layout_angle = split ? 0.0 : options.crease_angle_deg;
    const bool flat = fit && resolved_flat_patches(options);
    FitOptions fo;
    fo.positions = options.fit_positions || pn_auto;
    fo.crease_angle_deg = layout_angle;
    fo.threads = options.threads;
    FlatPatchOptions po;
    po.threads = options.threads;
    // The flat-first order on a placed base not yet fitted: flat patches, then the fit, flat
    // patches and the fit again. Its fits (two) run only where the flattened base is within 2×
    // of `gate` (model units; the RMS to beat): in 40 runs (20 cells, pn and QEM trial) flat
    // first won only below 1.8× (CAD parts 0.02–1.3×), never above 2× (smooth scans 2–3×),
    // where it doubled the time of `--crease-angle` runs for nothing (the demo's dome, 2.4×,
    // kept it by a margin its 1 M-sample measure does not see). `m` is left as it ends; the
    // result's rms is infinite where the order did not run to the end.
    struct FlatFirst {
        double rms = std::numeric_limits<double>::infinity();  // model units
        double rms_unfitted = 0;                               // before anything (model units)
        std::size_t faces = 0, copies = 0;
        double fit_rms_before = 0, fit_rms_after = 0;
        bool fit_kept = false;
    };
    auto flat_first_order = [&](TriangleMesh& m, double gate, SimplifyStats& s) {
        FlatFirst r;
        const auto t = Clock::now();
        const FlatPatchReport first = flatten_patches(m, target, *index, po);
        if (first.kept && first.rms_after * scale <= 2 * gate) {
            const FitReport ff = fit_pn_surface(m, target, *index, fo);
            FlatPatchOptions again_po = po;
            again_po.rms_before = ff.rms_after;
            const FlatPatchReport again = flatten_patches(m, target, *index, again_po);
            double rms = ff.rms_after;  // the fit's check (its rms_before if undone)
            if (again.kept) {
                rms = again.rms_after;
                const FitReport refit = fit_pn_surface(m, target, *index, fo);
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
        s.time_fit += since(t);
        return r;
    };
    // A flat-first result taken: the flat-patch stats describe it.
    auto take_flat_first = [](const FlatFirst& ff, SimplifyStats& s) {
        s.flat_first = true;
        s.flat_faces = ff.faces;
        s.flat_copies = ff.copies;
        s.flat_rms_before = ff.rms_unfitted;
        s.flat_rms_after = ff.rms;
    };
    // both_orders: with flat patches, also try them before the fit (flat_first_order); the
    // error-bounded search places each probe fit first only and tries the other order on its result.
    auto place = [&](TriangleMesh m, const std::vector<CollapseEngine::EdgePair>& creases, SimplifyStats& s,
                     bool both_orders = true) {
        if (surface) s.surface_moves_refused = move_to_surface(m, target, *index, target_normals);
        if (split) {
            s.base_crease_edges = creases.size();
            s.crease_copies = split_creases(m, creases);
        }
        if (surface) {
            if (fit) {
                s.fit_positions = fo.positions;
                // The other order's start: flat patches before the fit (below).
                TriangleMesh flat_first = flat && both_orders ? m : TriangleMesh{};
                const FitReport fr = fit_pn_surface(m, target, *index, fo);
                s.fit_rms_before = fr.rms_before * scale;
                s.fit_rms_after = fr.rms_after * scale;
                s.fit_kept = fr.kept;
                s.fit_skipped = fr.skipped;
                s.time_fit += fr.seconds;
                if (flat && !fr.skipped) {
                    // Then flat patches where the input is flat, and the fit once more: the
                    // curved faces beside them now have straight edges (mean error −5…−23 % on
                    // the CAD and dirty meshes of docs/results.md against no second fit).
                    const auto t = Clock::now();
                    FlatPatchOptions fit_po = po;
                    fit_po.rms_before = fr.rms_after;  // the fit's check of this base, the same measurement
                    const FlatPatchReport pr = flatten_patches(m, target, *index, fit_po);
                    s.flat_faces = pr.faces;
                    s.flat_copies = pr.copies;
                    s.flat_rms_before = pr.rms_before * scale;
                    s.flat_rms_after = pr.rms_after * scale;
                    if (pr.kept) {
                        const FitReport refit = fit_pn_surface(m, target, *index, fo);
                        if (refit.kept) s.flat_rms_after = refit.rms_after * scale;
                    }
                    s.time_fit += since(t);
                    // The other order: flat patches on the placed base before its fit, where a
                    // base from a faceted input still has its vertices on the input's facets
                    // (the fit moves them off, and then the faces no longer qualify). The lower
                    // RMS of the two is kept.
                    s.flat_rms_fit_first = placed_rms(s);
                    if (!both_orders) return m;
                    const FlatFirst ff = flat_first_order(flat_first, s.flat_rms_fit_first, s);
                    if (std::isfinite(ff.rms)) s.flat_rms_flat_first = ff.rms;
                    if (ff.rms < s.flat_rms_fit_first) {
                        m = std::move(flat_first);
                        take_flat_first(ff, s);
                    }
                }
            }
        } else if (options.metric == Metric::QEM) {
            m.normals = angle_weighted_normals(m);
        }
        return m;
    };
    // The error of a placed base as it will be used (SPEC §6): flat for QEM, the PN surface at
    // the error factor for PN; measured as `pnsimp measure` does by default.
    auto measured = [&](const TriangleMesh& placed) {
        MeasureOptions mo;
        mo.samples = options.error_samples;
        mo.threads = options.threads;
        if (options.metric == Metric::QEM) return measure_distance(target, *index, placed, mo);
        return measure_distance(target, *index, tessellate(placed, options.error_factor, options.threads, layout_angle), mo);
    };
    // The Hausdorff pass (SimplifyOptions::hausdorff_pass): a last fit weighing the points
    // furthest from the other surface, kept only if the check's maximum falls. It runs twice,
    // with and without mending normals that end up against a face (FitOptions::mend_normals),
    // and the lower maximum is kept: neither is better everywhere (measured, check maxima plain /
    // mended: kitten 5000 faces 1.87e-3 (undone) / 1.43e-3, kitten 1000 2.15e-3 / 2.56e-3).
    struct Pass {
        FitReport report;
        double max_plain = 0, max_mended = 0;  // each run's maximum after (before, if undone)
        bool mended = false;                   // the mended run was kept
    };
    auto hausdorff = [&](TriangleMesh& m, double goal = 0, double goal_rms = 0) {
        FitOptions ho = fo;
        ho.tail_weight = kHausdorffPassWeight;
        ho.tail_goal = goal;  // model units, as the fit's
        ho.tail_goal_rms = goal_rms;
        TriangleMesh other = m;
        Pass p{fit_pn_surface(m, target, *index, ho)};
        if (p.report.skipped) return p;
        ho.mend_normals = true;
        ho.crease_positions = true;  // beetle 2000 / 3000: the worst point on a crease held by its ends
        ho.start = DistanceReport{};  // the same base: the first run's starting check
        ho.start->rms = p.report.rms_before;
        ho.start->max = p.report.max_before;
        const FitReport mended = fit_pn_surface(other, target, *index, ho);
        p.max_plain = p.report.max_after;
        p.max_mended = mended.max_after;
        const double seconds = p.report.seconds + mended.seconds;
        if (mended.kept && (!p.report.kept || mended.max_after < p.report.max_after)) {
            m = std::move(other);
            p.report = mended;
            p.mended = true;
        }
        p.report.seconds = seconds;
        return p;
    };
    auto record_pass = [&](const Pass& p, SimplifyStats& s) {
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
    };
    if (options.max_error > 0) {
        // Error-bounded: the largest number of the engine's collapses whose output, measured,
        // is within the bound. A search over the collapse log, keeping ok(lo) and
        // !ok(hi): the result is one collapse short of breaking the bound, unless the target
        // stopped the engine first.
        const double bound = options.max_error / scale;
        const auto& log = engine->log();
        TriangleMesh start = work;
        start.normals = input_normals;
        struct Probe {
            TriangleMesh mesh;
            SimplifyStats placement;  // what place() reports
            DistanceReport error;
        };
        auto probe = [&](std::size_t k) {
            Probe p{{}, st, {}};
            std::vector<CollapseEngine::EdgePair> creases;
            TriangleMesh m = CollapseEngine::replay(start, log, k, &engine->input_creases(), &creases);
            p.mesh = place(std::move(m), creases, p.placement, /*both_orders=*/false);
            p.error = measured(p.mesh);
            ++st.error_probes;
            return p;
        };
        std::size_t lo = 0, hi = log.size();
        Probe best = probe(hi);
        if (best.error.max <= bound) {
            lo = hi;
            st.error_bound_stop = "the face target or the last legal collapse came first";
        } else {
            // Gallop down from the fully simplified end by 1, 2, 4, ... collapses (small bases
            // are cheap to place and measure, and a loose bound ends there), then bisect.
            std::optional<Probe> within;
            st.next_collapse_error = best.error.max * scale;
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
                st.next_collapse_error = p.error.max * scale;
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
                        st.next_collapse_error = p.error.max * scale;
                    }
                }
                best = std::move(*within);
                st.error_bound_stop = "one more collapse breaks the bound";
            } else {
                st.error_bound_stop = "the input itself, as used, is not within the bound";
            }
            st.stop = StopReason::ErrorBound;
        }
        if (fit && resolved_flat_patches(options) && best.error.max <= bound) {
            // Flat patches before the fit, on the chosen base only (each probe above placed
            // fit first): taken when the fit's check prefers it and it still holds the bound.
            Probe both{{}, st, {}};
            std::vector<CollapseEngine::EdgePair> creases;
            TriangleMesh m = CollapseEngine::replay(start, log, lo, &engine->input_creases(), &creases);
            both.mesh = place(std::move(m), creases, both.placement);
            bool take = false;
            if (both.placement.flat_first) {
                both.error = measured(both.mesh);
                ++st.error_probes;
                take = both.error.max <= bound;
            }
            if (take) best = std::move(both);
            else best.placement.flat_rms_flat_first = both.placement.flat_rms_flat_first;
        }
        copy_placement_stats(best.placement, st);
        st.collapses = lo;
        st.max_error_met = best.error.max <= bound;
        result.mesh = std::move(best.mesh);
        record_measurement(best.error, scale, st);
    } else {
        result.mesh = place(std::move(simplified), simplified_creases, st);
        if (options.qem_trial) {
            // The same run with flat QEM's collapses (options check: PN with a fit, no bound, no
            // reference), placed and fitted alike; the lower measured RMS is kept.
            SimplifyOptions qo = options;
            qo.metric = Metric::QEM;
            qo.features = false;
            SimplifyStats qs = before_engine;
            TriangleMesh qm, own;
            std::vector<CollapseEngine::EdgePair> qc;
            {
                CollapseEngine qe(work, target_normals, {}, qo, qs);
                qe.run(face_target, vertex_target);
                qm = qe.extract();
                qc = qe.extract_creases();
            }
            // Flat QEM's own base (its collapses without creases, its vertices where its quadrics
            // put them) with flat patches first: on a CAD part most of its faces lie on the
            // input's facets, where the creases' constraint and the move onto the surface cost
            // a flat base accuracy (fandisk at 3000 faces: flat RMS 4.24e-5 free, 4.48e-5 with
            // creases at 40°, 7.76e-5 moved). Only with flat patches, and with their gate.
            SimplifyStats os = before_engine;
            const bool try_own = flat;
            if (try_own && options.crease_angle_deg > 0) {
                SimplifyOptions oo = qo;
                oo.crease_angle_deg = 0;
                CollapseEngine oe(work, target_normals, {}, oo, os);
                oe.run(face_target, vertex_target);
                own = oe.extract();
            } else if (try_own) {
                own = qm;  // no creases: the same collapses
                os = qs;
            }
            // With the Hausdorff pass, flat QEM's own output as it is (flat, unplaced) is the
            // maximum to stay within (below).
            double flat_max = std::numeric_limits<double>::infinity();
            if (options.hausdorff_pass && try_own) {
                MeasureOptions fm = FitOptions{}.check;
                fm.threads = options.threads;
                fm.samples = check_samples(target.num_faces(), 16 * own.num_faces());  // as for its PN4 tessellation
                flat_max = measure_distance(target, *index, own, fm).max * scale;
            }
            qm = place(std::move(qm), qc, qs);
            const double rms_pn = placed_rms(st), rms_qem = placed_rms(qs);
            FlatFirst of;
            if (try_own && std::isfinite(std::min(rms_pn, rms_qem))) {
                move_to_surface(own, target, *index, target_normals, /*move=*/false);
                of = flat_first_order(own, std::min(rms_pn, rms_qem), os);
            }
            std::string chosen;
            // The lowest RMS is kept, but a near tie (RMS within tie_margin of the lowest) goes to the
            // lower maximum of the same check: on smooth scans flat QEM's base often won by
            // 0.5–2 % of RMS with a larger Hausdorff distance (man 3000 / 5000: 1.03 / 1.10× flat
            // QEM's, the PN metric's base 0.60 / 0.55×). The check measures each placed base as
            // it measured it last, so its RMS is the one compared. With the Hausdorff pass the
            // kept base then gets the pass, and if its maximum is still above flat QEM's own
            // output's, the candidate with the lowest RMS among those within that maximum and
            // switch_margin of the lowest RMS is kept instead and gets the pass (man 2000: flat
            // QEM's collapses measured 12 % lower RMS and 1.01× flat QEM's Hausdorff distance,
            // the PN metric's base 0.60×). maxima: pn, qem, qem-flat (model units; 0 where not
            // measured).
            double maxima[3] = {0, 0, 0};
            bool tie = false;
            std::optional<Pass> pass;
            double pass_time = 0;
            std::string switched_from;
            {
                const char* const names[] = {"pn", "qem", "qem-flat"};
                const double rms[] = {rms_pn, rms_qem, of.rms};
                TriangleMesh* const meshes[] = {&result.mesh, &qm, &own};
                auto max_of = [&](int k) {
                    if (maxima[k] == 0)
                        maxima[k] = pn_surface_error(*meshes[k], target, *index, 4, layout_angle, FitOptions{}.check,
                                                     options.threads).max * scale;
                    return maxima[k];
                };
                const double lowest = std::min({rms_pn, rms_qem, of.rms});
                int pick = of.rms < std::min(rms_pn, rms_qem) ? 2 : rms_qem < rms_pn ? 1 : 0;
                bool near[3];
                for (int k = 0; k < 3; ++k) near[k] = std::isfinite(rms[k]) && rms[k] <= tie_margin * lowest;
                tie = near[0] + near[1] + near[2] > 1;
                if (tie) {
                    pick = -1;
                    for (int k = 0; k < 3; ++k)
                        if (near[k] && (pick < 0 || max_of(k) < max_of(pick))) pick = k;
                }
                if (options.hausdorff_pass) {
                    // Within flat QEM's maximum, the pass may cost RMS up to switch_margin of
                    // the lowest, as a switch may (beetle 1000: its maximum fell from 1.09 to
                    // 0.93x flat QEM's for 1.13x its RMS, undone without the goal).
                    const double goal = std::isfinite(flat_max) ? flat_max / scale : 0,
                                 goal_rms = switch_margin * lowest / scale;
                    pass = hausdorff(*meshes[pick], goal, goal_rms);
                    pass_time += pass->report.seconds;
                    if (std::isfinite(flat_max) && pass->report.max_after * scale > flat_max) {
                        int within = -1;
                        for (int k = 0; k < 3; ++k)
                            if (k != pick && rms[k] <= switch_margin * lowest && max_of(k) <= flat_max &&
                                (within < 0 || rms[k] < rms[within]))
                                within = k;
                        if (within >= 0) {
                            switched_from = names[pick];
                            pick = within;
                            pass = hausdorff(*meshes[pick], goal, goal_rms);
                            pass_time += pass->report.seconds;
                        }
                    }
                }
                chosen = names[pick];
            }
            // All runs' times count, whichever is kept (os: its own engine's only with creases;
            // its fit time is the flat-first order's alone, as os left the engine before any fit).
            const bool own_engine = try_own && options.crease_angle_deg > 0;
            const double queue = st.time_queue + qs.time_queue + (own_engine ? os.time_queue : 0),
                         collapse = st.time_collapse + qs.time_collapse + (own_engine ? os.time_collapse : 0),
                         fit_time = st.time_fit + qs.time_fit + os.time_fit;
            if (chosen == "qem") {
                st = std::move(qs);
                result.mesh = std::move(qm);
            } else if (chosen == "qem-flat") {
                st = std::move(os);
                st.crease_edges = qs.crease_edges;  // found on the input, not kept by this base
                st.fit_positions = fo.positions;
                st.fit_rms_before = of.fit_rms_before;
                st.fit_rms_after = of.fit_rms_after;
                st.fit_kept = of.fit_kept;
                take_flat_first(of, st);
                st.flat_rms_flat_first = of.rms;
                result.mesh = std::move(own);
            }
            st.time_queue = queue;
            st.time_collapse = collapse;
            st.time_fit = fit_time + pass_time;
            st.trial_rms_pn = rms_pn;
            st.trial_rms_qem = rms_qem;
            st.trial_rms_qem_flat = std::isfinite(of.rms) ? of.rms : 0;
            if (pass && !pass->report.skipped) record_pass(*pass, st);
            st.trial_tie = tie;
            st.hausdorff_flat_max = std::isfinite(flat_max) ? flat_max : 0;
            st.hausdorff_switched_from = switched_from;
            st.trial_max_pn = maxima[0];
            st.trial_max_qem = maxima[1];
            st.trial_max_qem_flat = maxima[2];
            st.trial_kept = chosen;
        }
        if (options.hausdorff_pass && !options.qem_trial && !st.fit_skipped) {
            const Pass hp = hausdorff(result.mesh);
            if (!hp.report.skipped) record_pass(hp, st);
            st.time_fit += hp.report.seconds;
        }
        if (options.measure_output) record_measurement(measured(result.mesh), scale, st);
    }
    for (Vec3& p : result.mesh.positions) p = p * scale + centre;
    st.base_normals = fit && !st.fit_skipped ? "fit" : surface ? "surface" : "carried";
    st.output_vertices = result.mesh.num_vertices();
    st.output_faces = result.mesh.num_faces();
    st.max_cost *= scale * scale;
    st.time_output = since(t0) - st.time_fit;
    return result;
}

}  // namespace pnsimp
