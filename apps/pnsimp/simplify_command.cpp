// pnsimp simplify and pnsimp features.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "io/atomic_file.h"
#include "pnsimp/errors.h"
#include "pnsimp/features.h"
#include "fit/fit_pn_surface.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"
#include "report.h"

namespace pnsimp::cli {

namespace {

// Peak resident memory of `simplify`, from `/usr/bin/time -v` on the 871,414-face dragon and on
// 19k- and 86k-face scans (README, Robustness), rounded up: the program and its reading, the
// simplifier's arrays per input face (the measurement of the output, the default, comes after
// them and needs less: an index of the input and a stream of samples), and for --max-error the
// search, which keeps the engine beside the index and places and measures bases up to the
// input's size (for pn, a fit of such a base: about 160 MiB whatever the input).
double memory_need_mib(std::size_t faces, const SimplifyOptions& s, bool error_bounded) {
    const bool qem = s.metric == Metric::QEM;
    constexpr double mib = 1 << 20;
    double bytes = 64 * mib + double(faces) * (qem ? 300 : 570);  // pn: 120 of them the midpoint cache
    if (s.measure_output || error_bounded) bytes += 16 * mib;
    if (error_bounded) bytes += double(faces) * (qem ? 300 : 500) + (qem ? 0 : 160 * mib);
    return bytes / mib;
}

}  // namespace

Command add_simplify(CLI::App& app) {
    auto* cmd = app.add_subcommand("simplify", "Simplify a mesh into a base mesh of curved PN triangles (or flat QEM)");
    struct Opts {
        std::string in, out, metric = "pn", preset, tess_out, rule = "step", inherit = "max", normals = "auto";
        std::size_t faces = 0, vertices = 0;
        double ratio = 0, feature_scale = 7, feature_percentile = 70, max_change = 60;
        std::optional<double> boundary_weight;
        std::vector<double> lambda;
        std::string lambda_mix;  // empty: normalized, raw with --features
        bool features = false, no_features = false, json = false, quiet = false, ascii = false, file_normals = false,
             fit_positions = false, flat_patches = false, no_flat_patches = false, qem_trial = false, hausdorff_pass = false;
        bool no_repair = false;
        double weld = 0, max_memory = 0;
        int tessellate = 0, threads = 0;
        double crease = 0, max_error = 0;
        std::size_t crease_min_edges = SimplifyOptions{}.crease_min_edges;
        double crease_min_base_edges = SimplifyOptions{}.crease_min_base_edges;
        bool absolute_error = false, no_measure = false, pn_float64 = false;
        std::string pn_export;
        int error_factor = 0;
        std::size_t error_samples = 0;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Input mesh")->required();
    cmd->add_option("-o,--output", o->out, "Base mesh to write, with the normals that define its PN surface")->required();
    auto* gf = cmd->add_option("--faces", o->faces, "Target face count");
    auto* gr = cmd->add_option("--ratio", o->ratio, "Target as a fraction of the input faces, (0, 1]");
    auto* gv = cmd->add_option("--vertices", o->vertices, "Target vertex count");
    gf->excludes(gr)->excludes(gv);
    gr->excludes(gv);
    cmd->add_option("--max-error", o->max_error,
                    "Error bound, a fraction of the bounding-box diagonal (see --absolute-error): the measured symmetric "
                    "Hausdorff distance of the output as it will be used (flat for qem, the PN surface at --error-factor "
                    "for pn) stays within it; alone or with a target, whichever stops first")
        ->check(non_negative_number());
    cmd->add_flag("--absolute-error", o->absolute_error, "--max-error is in model units, not a fraction of the diagonal");
    cmd->add_option("--error-factor", o->error_factor,
                    "Tessellation factor at which a pn output's error is measured (default: --tessellate N, else 4)")
        ->check(CLI::Range(1, 64));
    cmd->add_option("--error-samples", o->error_samples,
                    "Area samples per direction of the error measurement (default: as pnsimp measure, "
                    "max(1e6, 10 x the larger face count))");
    cmd->add_flag("--no-measure", o->no_measure, "Do not measure the output's error (saves the time of a measurement)");
    cmd->add_option("--metric", o->metric, "pn: the paper's PN metric (SPEC §3); qem: Garland–Heckbert planes")
        ->check(CLI::IsMember({"pn", "qem"}))
        ->capture_default_str();
    cmd->add_option("--preset", o->preset,
                    "paper: the paper's method exactly (pn, raw lambda mix 0.5,0.25,0.25, features on, max inheritance, step rule)")
        ->check(CLI::IsMember({"paper"}));
    auto* ff = cmd->add_flag("--features", o->features, "Weight PN costs by the mean-curvature feature metric (SPEC §4)");
    auto* nf = cmd->add_flag("--no-features", o->no_features, "No feature weights (the default)");
    ff->excludes(nf);
    cmd->add_option("--lambda", o->lambda,
                    "PN mix L1,L2,L3 of Q_v, Q_w, Q_e, summing to 1 (default 0.6,0.39,0.01 for the normalized mix, "
                    "the paper's 0.5,0.25,0.25 for the raw one)")
        ->delimiter(',')
        ->expected(3);
    cmd->add_option("--lambda-mix", o->lambda_mix,
                    "normalized: Q_v, Q_w, Q_e each divided by the trace of its 3x3 part (Q_v: its plane count) before the --lambda "
                    "mix, so the mix does not drift as collapses merge planes (measured better: docs/results.md); raw: the "
                    "paper's sum of unnormalized terms. Default: normalized, but raw with --features (the feature weights "
                    "scale costs that the normalized mix no longer scales by area: measured worse together)")
        ->check(CLI::IsMember({"normalized", "raw"}));
    cmd->add_option("--feature-scale", o->feature_scale, "l: weight of feature vertices")->capture_default_str();
    cmd->add_option("--feature-percentile", o->feature_percentile, "α is this percentile of F")->capture_default_str();
    cmd->add_option("--feature-rule", o->rule, "step: the paper's l·F/α above α; ramp: 1 + (l − 1)·clamp(F/α − 1, 0, 1)")
        ->check(CLI::IsMember({"step", "ramp"}))
        ->capture_default_str();
    cmd->add_option("--inherit", o->inherit, "Feature weight of a merged vertex: max, sum or mean")
        ->check(CLI::IsMember({"max", "sum", "mean"}))
        ->capture_default_str();
    cmd->add_flag("--file-normals", o->file_normals, "Use the file's normals (default: angle-weighted normals)");
    cmd->add_option("--normals", o->normals,
                    "Base vertices and normals: carried (the paper: normalize(n1 + n2) through the collapses), surface "
                    "(each vertex moved to its closest point on the input, with the input's smoothed normal there), or "
                    "fit (surface, then a least-squares fit of the normals so that the PN surface tessellated at N = 4 "
                    "is closest to the input; kept only if its measured RMS distance falls), or auto (fit with "
                    "--fit-positions for --metric pn, carried for qem; measured in docs/results.md)")
        ->check(CLI::IsMember({"auto", "carried", "surface", "fit"}))
        ->capture_default_str();
    cmd->add_flag("--fit-positions", o->fit_positions,
                  "With --normals fit: also fit the positions (boundary and crease vertices stay)");
    auto* fp = cmd->add_flag("--flat-patches", o->flat_patches,
                             "pn with a fit: after the fit, make flat each face whose flat triangle is much closer to the "
                             "input than its PN patch (a CAD part's facets, flat panels), its edges to curved faces stored "
                             "as creases (split vertices: the base is no longer one closed mesh by index); kept only if "
                             "the measured RMS falls, then the fit runs again. Also tried before the fit (where a faceted "
                             "input's base still has its vertices on the facets); the order measuring the lower RMS is "
                             "kept. Default: on with --crease-angle");
    cmd->add_flag("--no-flat-patches", o->no_flat_patches, "Keep every patch curved, also with --crease-angle")->excludes(fp);
    cmd->add_flag("--qem-trial", o->qem_trial,
                  "pn with a fit: also simplify with flat QEM's collapses, place and fit that base the same way, and keep "
                  "the base whose PN surface measures the lower RMS (the report says which); about twice the time. "
                  "With flat patches, flat QEM's own base (no creases, its vertices not moved) made flat first is a "
                  "third candidate (a CAD part's best, nearly all flat). Not with --max-error");
    cmd->add_flag("--hausdorff-pass", o->hausdorff_pass,
                  fmt::format(
                      "pn with a fit: a last fit of the base that weighs the points furthest from the input (and of the "
                      "input furthest from the surface) up to {0:g}x more; kept only if the measured Hausdorff distance of "
                      "its check falls and its RMS rises by at most {1:g} %. It runs twice, the second time giving a vertex "
                      "whose normal ends up against one of its faces its faces' normal instead of undoing its move, and "
                      "moving the points of a crease line (a crease's copies as one; corners stay), and keeps the lower "
                      "Hausdorff distance. With --qem-trial and flat patches, a pass that brings it "
                      "within flat QEM's own output's is also kept for an RMS up to {2:g}x the lowest candidate's; if the "
                      "kept base then still measures a larger Hausdorff distance than flat QEM's own output, the candidate "
                      "with the lowest RMS among those within it (and within {2:g}x the lowest RMS) is kept instead. Not "
                      "with --max-error",
                      kHausdorffPassWeight, 100 * FitOptions{}.tail_rms_rise, kHausdorffSwitchMargin));
    cmd->add_option("--max-normal-change", o->max_change, "Refuse collapses that turn a face by more than this (degrees)")
        ->capture_default_str();
    cmd->add_option("--boundary-weight", o->boundary_weight,
                    "Weight of the boundary-preserving planes, relative to one face plane (default: 10 for qem, 30 "
                    "for pn, whose planes are many more per collapse)")
        ->check(non_negative_number());
    auto* tn = cmd->add_option("--tessellate", o->tessellate, "Also tessellate the result at factor N")->check(CLI::Range(1, 1024));
    auto* to = cmd->add_option("--tessellated-output", o->tess_out, "Where to write the tessellation");
    tn->needs(to);
    to->needs(tn);
    cmd->add_option("--crease-angle", o->crease,
                    "Creases (SPEC §7), degrees; 0 = off: input edges whose faces turn more than this are kept through the "
                    "simplification (crease vertices slide along them, corners stay) and get straight PN curves; a pn "
                    "base stores them as split vertices (a copy per side, each with its side's normal), which "
                    "pnsimp tessellate, render and --pn-export read as creases with no angle given")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--crease-min-edges", o->crease_min_edges,
                    "With --crease-angle: crease lines (chains of crease edges between loose ends and corners) of fewer "
                    "input edges are noise, not features, and are dropped (repeatedly, as dropping one can join others); "
                    "0 keeps every crease edge")
        ->capture_default_str();
    cmd->add_option("--crease-min-base-edges", o->crease_min_base_edges,
                    "With --crease-angle: crease lines shorter than this many edges of the base at its target (an "
                    "equilateral triangle's edge for the input's area over the target faces) are dropped too, as "
                    "features the base cannot draw; 0 = by input edges only")
        ->check(non_negative_number())
        ->capture_default_str();
    cmd->add_option("--pn-export", o->pn_export,
                    "Also write the base mesh's PN patches (10 control points, 6 normal coefficients and crease flags "
                    "per face, the creases of --crease-angle) for a GPU to evaluate: binary with a JSON header, "
                    "docs/pn-export.md");
    cmd->add_flag("--pn-export-float64", o->pn_float64,
                  "--pn-export as float64 (default float32); float64 data reproduces pnsimp tessellate bit for bit");
    cmd->add_option("--weld", o->weld,
                    "Repair: merge vertices closer than this fraction of the bounding-box diagonal (0 = only "
                    "bit-identical positions)")
        ->check(CLI::Range(0.0, 0.1))
        ->capture_default_str();
    cmd->add_flag("--no-repair", o->no_repair,
                  "Refuse an input that needs repair instead of repairing it (by default duplicate vertices are welded, "
                  "degenerate and duplicate faces removed, non-manifold vertices split, components oriented "
                  "consistently and unreferenced vertices removed, each counted in the report)");
    cmd->add_option("--max-memory", o->max_memory,
                    "Refuse, before simplifying, an input whose memory need exceeds this many MiB (about 64 MiB, plus "
                    "300 bytes per input face for qem, 570 for pn, 16 MiB for the measurement of the output, and "
                    "for --max-error another 300 bytes per face for qem, 500 and 160 MiB for pn; 0 = no limit)")
        ->check(non_negative_number());
    cmd->add_flag("--ascii", o->ascii, "Write PLY/STL as ASCII");
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (output does not depend on it)")->capture_default_str();
    cmd->add_flag("--json", o->json, "Print the report as one JSON object on stdout");
    cmd->add_flag("-q,--quiet", o->quiet, "No report and no progress line");
    return [=] {
        if (!o->faces && !o->vertices && o->ratio == 0 && o->max_error == 0)
            throw Error(ErrorKind::InvalidArgument, "simplify: give --faces N, --ratio R, --vertices N or --max-error E");
        if (o->max_error > 0 && o->no_measure)
            throw Error(ErrorKind::InvalidArgument, "simplify: --max-error measures the output; drop --no-measure");
        SimplifyOptions s;
        s.metric = o->metric == "qem" ? Metric::QEM : Metric::PN;
        s.target_faces = o->faces;
        s.target_vertices = o->vertices;
        s.target_ratio = o->ratio;
        s.error_factor = o->error_factor ? o->error_factor : o->tessellate ? std::min(o->tessellate, 64) : 4;
        s.measure_output = !o->no_measure;
        s.error_samples = o->error_samples;
        s.features = o->features;
        s.feature.scale = o->feature_scale;
        s.feature.percentile = o->feature_percentile;
        s.feature.rule = o->rule == "ramp" ? WeightRule::Ramp : WeightRule::Step;
        s.inheritance = o->inherit == "sum" ? WeightInheritance::Sum
                        : o->inherit == "mean" ? WeightInheritance::Mean
                                               : WeightInheritance::Max;
        s.lambda_mix = o->lambda_mix.empty()            ? LambdaMix::Auto
                       : o->lambda_mix == "normalized" ? LambdaMix::Normalized
                                                       : LambdaMix::Raw;
        if (o->lambda.size() == 3) s.lambda = {o->lambda[0], o->lambda[1], o->lambda[2]};
        s.use_file_normals = o->file_normals;
        s.base_normals = o->normals == "fit"       ? BaseNormals::Fit
                         : o->normals == "surface" ? BaseNormals::Surface
                         : o->normals == "carried" ? BaseNormals::Carried
                                                   : BaseNormals::Auto;
        if (o->fit_positions && s.base_normals != BaseNormals::Fit)
            throw Error(ErrorKind::InvalidArgument, "--fit-positions needs --normals fit");
        s.fit_positions = o->fit_positions;
        if (o->flat_patches) s.flat_patches = true;
        if (o->no_flat_patches) s.flat_patches = false;
        s.qem_trial = o->qem_trial;
        s.hausdorff_pass = o->hausdorff_pass;
        s.max_normal_change_deg = o->max_change;
        s.crease_angle_deg = o->crease;
        s.crease_min_edges = o->crease_min_edges;
        s.crease_min_base_edges = o->crease_min_base_edges;
        s.boundary_weight = o->boundary_weight;
        s.threads = o->threads;
        if (o->preset == "paper") {
            if (o->metric == "qem") throw Error(ErrorKind::InvalidArgument, "--preset paper uses the PN metric; drop --metric qem");
            s.metric = Metric::PN;
            if (!o->lambda.empty())
                throw Error(ErrorKind::InvalidArgument, "--preset paper sets the paper's lambda (0.5,0.25,0.25, raw mix); drop --lambda");
            use_paper_lambda_mix(s);
            s.features = !o->no_features;
            s.inheritance = WeightInheritance::Max;
            s.feature = FeatureOptions{};
            s.base_normals = BaseNormals::Carried;
            s.crease_angle_deg = 0;
        }
        require_output_folder(o->out);
        if (o->tessellate) require_output_folder(o->tess_out);
        if (!o->pn_export.empty()) require_output_folder(o->pn_export);
        ReadResult r = read_mesh(o->in);
        if (o->max_memory > 0) {
            const double need = memory_need_mib(r.mesh.num_faces(), s, o->max_error > 0);
            if (need > o->max_memory)
                throw Error(ErrorKind::InvalidArgument,
                            fmt::format("{}: simplifying {} faces with --metric {}{} needs about {:.0f} MiB, above --max-memory {:.0f}",
                                        o->in, r.mesh.num_faces(), o->metric, s.measure_output ? "" : " --no-measure", need,
                                        o->max_memory));
        }
        RepairOptions ro;
        ro.weld = o->weld;
        RepairReport repaired;
        if (o->no_repair) {
            TriangleMesh copy = r.mesh;
            const RepairReport need = repair(copy, ro);
            if (need.changed())
                throw Error(ErrorKind::InvalidMesh, o->in + ": needs repair (" + need.summary() +
                                                        "); run without --no-repair to repair it");
        } else {
            repaired = repair(r.mesh, ro);
        }
        if (o->max_error > 0) {
            const double diagonal = bounding_box(r.mesh.positions).diagonal();
            s.max_error = o->absolute_error ? o->max_error : o->max_error * diagonal;
        }
        ProgressLine progress(!o->quiet && !o->json, "simplifying");
        s.progress = [&](double f) { return progress.update(f); };
        SimplifyResult res = simplify(std::move(r.mesh), s);  // r.mesh is not read again
        progress.finish();
        if (o->max_error > 0 && !res.stats.max_error_met)
            throw Error(ErrorKind::InvalidArgument,
                        fmt::format("{}: no simplification is within --max-error: even the input itself, {}, measures {:.6g} "
                                    "(bound {:.6g}); nothing written",
                                    o->in, s.metric == Metric::PN ? fmt::format("as a PN surface at N = {}", s.error_factor) : "flat",
                                    res.stats.measured_max, s.max_error));
        // A pn base carries its creases as split vertices; qem's flat base gets the angle rule.
        const double layout_angle = s.metric == Metric::PN ? 0.0 : s.crease_angle_deg;
        TriangleMesh tess;
        if (o->tessellate) tess = tessellate(res.mesh, o->tessellate, o->threads, layout_angle);
        std::string pn_bytes;  // built before anything is written: a refusal leaves no file behind
        if (!o->pn_export.empty()) {
            PNExportOptions pe;
            pe.crease_angle_deg = layout_angle;
            pe.float64 = o->pn_float64;
            pn_bytes = pn_export_bytes(res.mesh, pe);
        }
        WriteOptions w;
        w.ascii = o->ascii;
        write_mesh(o->out, res.mesh, w);
        if (o->tessellate) write_mesh(o->tess_out, tess, w);
        if (!o->pn_export.empty()) write_file_atomically(o->pn_export, pn_bytes);
        nlohmann::json j = report_json(res.stats, s);
        j["input"] = o->in;
        j["output"] = o->out;
        j["repair"] = {{"summary", repaired.summary()}, {"welded_vertices", repaired.welded_vertices},
                       {"degenerate_faces_removed", repaired.degenerate_faces}, {"duplicate_faces_removed", repaired.duplicate_faces},
                       {"non_manifold_vertex_copies", repaired.split_vertices}, {"faces_reoriented", repaired.flipped_faces},
                       {"non_orientable_components", repaired.non_orientable_components},
                       {"unreferenced_vertices_removed", repaired.unreferenced_vertices}};
        if (o->tessellate) j["tessellation"] = {{"factor", o->tessellate}, {"file", o->tess_out},
                                                {"vertices", tess.num_vertices()}, {"faces", tess.num_faces()}};
        if (!o->pn_export.empty())
            j["pn_export"] = {{"file", o->pn_export},
                              {"patches", res.mesh.num_faces()},
                              {"bytes", pn_bytes.size()},
                              {"scalar", o->pn_float64 ? "float64" : "float32"}};
        if (o->json) fmt::print("{}\n", j.dump(2));
        else if (!o->quiet) print_report(stderr, j);
        return 0;
    };
}

Command add_features(CLI::App& app) {
    auto* cmd = app.add_subcommand("features", "Write the paper's feature metric F and weight w per vertex (Fig. 6) as PLY");
    struct Opts {
        std::string in, out, rule = "step";
        double scale = 7, percentile = 70;
        bool file_normals = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Input mesh")->required();
    cmd->add_option("-o,--output", o->out, "Output PLY with properties H, F, w and a blue-to-red colour of F")->required();
    cmd->add_option("--feature-scale", o->scale, "l")->capture_default_str();
    cmd->add_option("--feature-percentile", o->percentile, "α percentile")->capture_default_str();
    cmd->add_option("--feature-rule", o->rule, "step or ramp")->check(CLI::IsMember({"step", "ramp"}))->capture_default_str();
    cmd->add_flag("--file-normals", o->file_normals, "Use the file's normals");
    return [=] {
        ReadResult r = read_mesh(o->in);
        if (!(o->file_normals && r.mesh.has_normals())) r.mesh.normals = angle_weighted_normals(r.mesh);
        FeatureOptions fo;
        fo.scale = o->scale;
        fo.percentile = o->percentile;
        fo.rule = o->rule == "ramp" ? WeightRule::Ramp : WeightRule::Step;
        const FeatureField f = compute_features(r.mesh, r.mesh.normals, fo);
        WriteOptions w;
        auto as_float = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
        w.vertex_properties = {{"H", as_float(f.mean_curvature)}, {"F", as_float(f.metric)}, {"w", as_float(f.weight)}};
        // Colour: F on a log scale around α, blue (low) to red (high), as in the paper's Fig. 6.
        w.vertex_colors.resize(r.mesh.num_vertices());
        for (std::size_t i = 0; i < r.mesh.num_vertices(); ++i) {
            const double x = f.alpha > 0 && f.metric[i] > 0 ? std::clamp(0.5 + 0.25 * std::log10(f.metric[i] / f.alpha), 0.0, 1.0)
                                                            : (f.metric[i] > 0 ? 1.0 : 0.0);
            w.vertex_colors[i] = {std::uint8_t(255 * x), std::uint8_t(255 * (1 - std::abs(2 * x - 1))), std::uint8_t(255 * (1 - x))};
        }
        const std::string ext = o->out.size() >= 4 ? o->out.substr(o->out.size() - 4) : "";
        if (ext != ".ply") throw Error(ErrorKind::InvalidArgument, o->out + ": features are written as PLY (use a .ply name)");
        write_mesh(o->out, r.mesh, w);
        std::size_t featured = 0;
        for (double x : f.weight) featured += x > 1;
        fmt::print("{}: alpha = {:.6g}; {} of {} vertices above alpha (weight > 1) -> {}\n", o->in, f.alpha, featured,
                   r.mesh.num_vertices(), o->out);
        return 0;
    };
}

}  // namespace pnsimp::cli
