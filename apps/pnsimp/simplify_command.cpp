// pnsimp simplify.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "fit/fit_pn_surface.h"
#include "util/whole_file.h"
#include "pipeline/config.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/io.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/scene.h"
#include "pnsimp/simplify.h"
#include "report.h"

namespace pnsimp::cli {

namespace {

// The research knobs (--help-all): each given one is applied to the quality's own set.
struct Research {
    std::string preset, rule, inherit, normals, lambda_mix;
    std::vector<double> lambda;
    std::optional<double> feature_scale, feature_percentile, max_change, boundary_weight, crease_min_base_edges,
        crease_max_turn, attribute_weight;
    std::optional<std::size_t> crease_min_edges;
    bool features = false, no_features = false, file_normals = false, fit_positions = false, flat_patches = false,
         no_flat_patches = false, qem_trial = false, hausdorff_pass = false, no_tiles = false;

    bool any() const {
        return !preset.empty() || !rule.empty() || !inherit.empty() || !normals.empty() || !lambda_mix.empty() ||
               !lambda.empty() || feature_scale || feature_percentile || max_change || boundary_weight ||
               crease_min_base_edges || crease_max_turn || attribute_weight || crease_min_edges || features || no_features || file_normals || fit_positions ||
               flat_patches || no_flat_patches || qem_trial || hausdorff_pass || no_tiles;
    }
};

void add_research_options(CLI::App* cmd, Research& r, const std::string& group) {
    auto opt = [&](CLI::Option* o) { o->group(group); };
    opt(cmd->add_option("--preset", r.preset,
                        "paper: the paper's method exactly (the PN metric with its raw lambda 0.5,0.25,0.25, feature "
                        "weights, the engine's carried normals, no creases)")
            ->check(CLI::IsMember({"paper"})));
    auto* ff = cmd->add_flag("--features", r.features, "Weight PN costs by the paper's mean-curvature feature metric");
    auto* nf = cmd->add_flag("--no-features", r.no_features, "No feature weights (the default; with --preset paper)");
    ff->excludes(nf);
    opt(ff);
    opt(nf);
    opt(cmd->add_option("--lambda", r.lambda, "PN mix L1,L2,L3 of Q_v, Q_w, Q_e, summing to 1 (default: the mix's own)")
            ->delimiter(',')
            ->expected(3));
    opt(cmd->add_option("--lambda-mix", r.lambda_mix,
                        "normalized: each term over the trace of its 3x3 part (default: 0.6,0.39,0.01); raw: the paper's "
                        "sum (default with --features: 0.5,0.25,0.25)")
            ->check(CLI::IsMember({"normalized", "raw"})));
    opt(cmd->add_option("--feature-scale", r.feature_scale, "Feature weight l (default 7)"));
    opt(cmd->add_option("--feature-percentile", r.feature_percentile, "alpha is this percentile of F (default 70)"));
    opt(cmd->add_option("--feature-rule", r.rule, "step: the paper's l·F/alpha above alpha; ramp: 1 + (l − 1)·clamp(F/alpha − 1, 0, 1)")
            ->check(CLI::IsMember({"step", "ramp"})));
    opt(cmd->add_option("--inherit", r.inherit, "Feature weight of a merged vertex: max (default) or sum")
            ->check(CLI::IsMember({"max", "sum"})));
    opt(cmd->add_flag("--file-normals", r.file_normals, "The file's normals instead of angle-weighted ones"));
    opt(cmd->add_option("--normals", r.normals,
                        "Base vertices and normals: carried (the paper's), surface (on the input with its normals), fit "
                        "(surface, then the normals fitted), auto (fit with positions for pn, carried for qem)")
            ->check(CLI::IsMember({"auto", "carried", "surface", "fit"})));
    opt(cmd->add_flag("--fit-positions", r.fit_positions, "With --normals fit: also fit the positions"));
    auto* fp = cmd->add_flag("--flat-patches", r.flat_patches,
                             "Make flat the faces whose flat triangle is much closer to the input than their patch "
                             "(default: with creases)");
    auto* nfp = cmd->add_flag("--no-flat-patches", r.no_flat_patches, "Keep every patch curved, also with creases");
    nfp->excludes(fp);
    opt(fp);
    opt(nfp);
    opt(cmd->add_flag("--qem-trial", r.qem_trial,
                      "Also place and fit flat QEM's bases and keep the lowest measured RMS (part of --quality best)"));
    opt(cmd->add_flag("--hausdorff-pass", r.hausdorff_pass,
                      fmt::format("A last fit weighing the furthest points up to {:g}x more, kept if the maximum falls for "
                                  "at most {:g} % more RMS (part of --quality best)",
                                  kHausdorffPassWeight, 100 * FitOptions{}.tail_rms_rise)));
    opt(cmd->add_flag("--no-tiles", r.no_tiles,
                      "One greedy run over the whole mesh, also where a large input would collapse in tiles on all cores"));
    opt(cmd->add_option("--max-normal-change", r.max_change, "Refuse collapses that turn a face by more than this (degrees, default 60)"));
    opt(cmd->add_option("--boundary-weight", r.boundary_weight,
                        "Weight of the boundary planes relative to one face plane (default 10 for qem, 30 for pn)")
            ->check(non_negative_number()));
    opt(cmd->add_option("--crease-min-edges", r.crease_min_edges, "Crease lines of fewer input edges are dropped (default 5)"));
    opt(cmd->add_option("--crease-min-base-edges", r.crease_min_base_edges,
                        "... and lines shorter than this many base edges at the target (default 2; 0 = not by length)")
            ->check(non_negative_number()));
    opt(cmd->add_option("--attribute-weight", r.attribute_weight,
                        "Weight of uv/colour error in the collapse cost (default 1; 0: attributes constrain by their seams only)")
            ->check(non_negative_number()));
    opt(cmd->add_option("--crease-max-turn", r.crease_max_turn,
                        "... and lines turning by more than this on average (degrees; default 30 for the default's own "
                        "creases, else 0 = any)")
            ->check(CLI::Range(0.0, 180.0)));
}

// The knobs given, on top of the quality's own.
ExpertOptions expert_from(const Research& r, SimplifyOptions& s) {
    ExpertOptions e = expert_options(s);
    if (r.preset == "paper") {
        if (s.metric == Metric::QEM) throw Error(ErrorKind::InvalidArgument, "--preset paper uses the PN metric; drop --metric qem");
        if (!r.lambda.empty())
            throw Error(ErrorKind::InvalidArgument, "--preset paper sets the paper's lambda (0.5,0.25,0.25, raw mix); drop --lambda");
        e = paper_method();
        e.features = !r.no_features;
        s.crease_angle_deg = 0;
        return e;
    }
    if (r.features) e.features = true;
    if (!r.lambda_mix.empty()) e.lambda_mix = r.lambda_mix == "normalized" ? LambdaMix::Normalized : LambdaMix::Raw;
    if (r.lambda.size() == 3) e.lambda = {r.lambda[0], r.lambda[1], r.lambda[2]};
    if (r.feature_scale) e.feature.scale = *r.feature_scale;
    if (r.feature_percentile) e.feature.percentile = *r.feature_percentile;
    if (!r.rule.empty()) e.feature.rule = r.rule == "ramp" ? WeightRule::Ramp : WeightRule::Step;
    if (!r.inherit.empty())
        e.inheritance = r.inherit == "sum" ? WeightInheritance::Sum : WeightInheritance::Max;
    e.use_file_normals = r.file_normals;
    if (!r.normals.empty()) {
        e.base_normals = r.normals == "fit"       ? BaseNormals::Fit
                         : r.normals == "surface" ? BaseNormals::Surface
                         : r.normals == "carried" ? BaseNormals::Carried
                                                  : BaseNormals::Auto;
    }
    if (r.fit_positions && e.base_normals != BaseNormals::Fit)
        throw Error(ErrorKind::InvalidArgument, "--fit-positions needs --normals fit");
    e.fit_positions = r.fit_positions;
    if (r.flat_patches) e.flat_patches = true;
    if (r.no_flat_patches) e.flat_patches = false;
    if (r.qem_trial) e.qem_trial = true;
    if (r.hausdorff_pass) e.hausdorff_pass = true;
    if (r.max_change) e.max_normal_change_deg = *r.max_change;
    if (r.no_tiles) e.tiles = false;
    if (r.boundary_weight) e.boundary_weight = *r.boundary_weight;
    if (r.crease_min_edges) e.crease_min_edges = *r.crease_min_edges;
    if (r.crease_min_base_edges) e.crease_min_base_edges = *r.crease_min_base_edges;
    if (r.crease_max_turn) e.crease_max_turn_deg = *r.crease_max_turn;
    if (r.attribute_weight) e.attribute_weight = *r.attribute_weight;
    return e;
}

// A glTF scene in and out (simplify_scene: each primitive to its share of the target), the
// rest of the asset as it was read.
nlohmann::json simplify_scene(const std::string& in, const std::string& out, const SimplifyOptions& s,
                              const std::optional<ExpertOptions>& expert, bool quiet) {
    GltfScene scene = GltfScene::read(in);
    for (const std::string& d : scene.not_carried) fmt::print(stderr, "warning: {}: not kept: {}\n", in, d);
    const std::vector<ScenePrimitiveReport> reports = expert ? pnsimp::simplify_scene(scene, s, *expert) : pnsimp::simplify_scene(scene, s);
    nlohmann::json list = nlohmann::json::array();
    std::size_t in_faces = 0, out_faces = 0;
    double seconds = 0;
    for (const ScenePrimitiveReport& p : reports) {
        in_faces += p.input_faces;
        out_faces += p.output_faces;
        if (p.kept_as_is) {  // at or below its share already
            list.push_back({{"primitive", p.name}, {"input_faces", p.input_faces}, {"output_faces", p.output_faces}, {"kept_as_is", true}});
            continue;
        }
        nlohmann::json j = nlohmann::json::parse(report_json(p.report));
        seconds += p.report.seconds;
        list.push_back({{"primitive", p.name},
                        {"input_faces", p.input_faces},
                        {"output_faces", p.output_faces},
                        {"instances", p.instances},
                        {"measured", j["measured"]},
                        {"attributes", j["attributes"]},
                        {"candidates", j["candidates"]}});
        if (!quiet)
            fmt::print(stderr, "  {:<28} {:>8} -> {:>7} faces{}\n", p.name, p.input_faces, p.output_faces,
                       p.report.measured ? fmt::format("  RMS {:.3g}, max {:.3g} (mesh units)", p.report.measured_rms, p.report.measured_max) : "");
    }
    scene.write(out);
    const GltfScene::Counts c = scene.counts();
    return {{"input", in},
            {"output", out},
            {"scene", {{"nodes", c.nodes}, {"meshes", c.meshes}, {"materials", c.materials}, {"textures", c.textures},
                       {"images", c.images}, {"primitives", scene.primitives.size()}, {"not_kept", scene.not_carried}}},
            {"budget", "each primitive its share of the target, by its faces"},
            {"input_faces", in_faces},
            {"output_faces", out_faces},
            {"primitives", list},
            {"seconds", seconds}};
}

}  // namespace

Command add_simplify(CLI::App& app, bool all) {
    auto* cmd = app.add_subcommand("simplify", "Simplify a mesh into a base mesh of curved PN triangles (or flat QEM)");
    struct Opts {
        std::string in, out, metric = "pn", quality = "default", tess_out, pn_export;
        std::size_t faces = 0, vertices = 0, error_samples = 0;
        double ratio = 0, max_error = 0, weld = 0, max_memory = 0;
        std::optional<double> crease;
        int tessellate = 0, threads = 0, error_factor = 0;
        bool json = false, quiet = false, ascii = false, no_repair = false, absolute_error = false, no_measure = false,
             pn_float64 = false;
        Research research;
    };
    auto o = std::make_shared<Opts>();
    const std::string research = research_group(all);
    cmd->add_option("IN", o->in, "Input mesh (.obj .off .ply .stl .gltf .glb, optionally .gz)")->required();
    cmd->add_option("-o,--output", o->out, "Base mesh to write, with the normals that define its PN surface")->required();
    auto* gf = cmd->add_option("--faces", o->faces, "Target face count");
    auto* gr = cmd->add_option("--ratio", o->ratio, "Target as a fraction of the input faces, (0, 1]");
    auto* gv = cmd->add_option("--vertices", o->vertices, "Target vertex count");
    gf->excludes(gr)->excludes(gv);
    gr->excludes(gv);
    cmd->add_option("--max-error", o->max_error,
                    "Bound on the measured Hausdorff distance of the output as used, a fraction of the diagonal; alone "
                    "or with a target, whichever stops first")
        ->check(non_negative_number());
    cmd->add_option("--quality", o->quality,
                    "fast: flat QEM's speed; default: the PN surface fitted to the input, with creases, flat QEM's bases and a last fit where its own measurements call for them; best: also creases at 40, "
                    "flat QEM's bases as candidates and a last fit for the furthest points, about 3x the time")
        ->check(CLI::IsMember({"fast", "default", "best"}))
        ->capture_default_str();
    cmd->add_option("--metric", o->metric, "pn: a base of curved PN triangles; qem: a flat mesh (Garland-Heckbert)")
        ->check(CLI::IsMember({"pn", "qem"}))
        ->capture_default_str();
    cmd->add_option("--crease-angle", o->crease,
                    "Sharp features: edges whose faces turn more than this (degrees) are kept and stored as split "
                    "vertices; 0 = none (default: the quality's, best: 40, else 0)")
        ->check(CLI::Range(0.0, 180.0));
    auto* tn = cmd->add_option("--tessellate", o->tessellate, "Also tessellate the result at factor N")->check(CLI::Range(1, 1024));
    auto* to = cmd->add_option("--tessellated-output", o->tess_out, "Where to write that tessellation");
    tn->needs(to);
    to->needs(tn);
    cmd->add_option("--pn-export", o->pn_export, "Also write the PN patches for a GPU (docs/pn-export.md)");
    cmd->add_flag("--no-measure", o->no_measure, "Do not measure the output's error");
    cmd->add_option("--error-samples", o->error_samples,
                    "Area samples per direction of that measurement (default: enough for about two significant digits)");
    cmd->add_flag("--no-repair", o->no_repair, "Refuse an input that needs repair instead of repairing it (welding, ...)");
    cmd->add_option("--max-memory", o->max_memory, "Peak memory (MiB) to stay within (default: this machine's): leaner structures where the fastest would not fit, a refusal before any work where nothing would")
        ->check(non_negative_number());
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (the output does not depend on it)")->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_flag("--json", o->json, "Print the report as one JSON object on stdout");
    cmd->add_flag("-q,--quiet", o->quiet, "No report and no progress line");
    // Behind --help-all.
    cmd->add_flag("--absolute-error", o->absolute_error, "--max-error is in model units, not a fraction of the diagonal")->group(research);
    cmd->add_option("--error-factor", o->error_factor,
                    "Tessellation factor at which a pn output's error is measured (default: --tessellate N, else 4)")
        ->check(CLI::Range(1, 64))
        ->group(research);
    cmd->add_flag("--pn-export-float64", o->pn_float64, "--pn-export as float64 (default float32)")->group(research);
    cmd->add_option("--weld", o->weld, "Repair: also merge vertices closer than this fraction of the diagonal")
        ->check(CLI::Range(0.0, 0.1))
        ->group(research);
    cmd->add_flag("--ascii", o->ascii, "Write PLY/STL as ASCII")->group(research);
    add_research_options(cmd, o->research, research);
    return [=] {
        if (!o->faces && !o->vertices && o->ratio == 0 && o->max_error == 0)
            throw Error(ErrorKind::InvalidArgument, "simplify: give --faces N, --ratio R, --vertices N or --max-error E");
        if (o->max_error > 0 && o->no_measure)
            throw Error(ErrorKind::InvalidArgument, "simplify: --max-error measures the output; drop --no-measure");
        SimplifyOptions s;
        s.metric = o->metric == "qem" ? Metric::QEM : Metric::PN;
        s.quality = o->quality == "fast" ? Quality::Fast : o->quality == "best" ? Quality::Best : Quality::Default;
        if (s.metric == Metric::QEM && s.quality != Quality::Default)
            throw Error(ErrorKind::InvalidArgument, "--quality applies to a PN base; --metric qem is flat QEM");
        s.target_faces = o->faces;
        s.target_vertices = o->vertices;
        s.target_ratio = o->ratio;
        s.crease_angle_deg = o->crease;
        s.error_factor = o->error_factor ? o->error_factor : o->tessellate ? std::min(o->tessellate, 64) : 4;
        s.measure = !o->no_measure;
        s.error_samples = o->error_samples;
        s.threads = o->threads;
        std::optional<ExpertOptions> expert;
        if (o->research.any()) expert = expert_from(o->research, s);
        // Before any work: a run of minutes must not end in a refusal of its output, nor replace
        // its own input.
        std::vector<std::string> outputs{o->out};
        if (o->tessellate) outputs.push_back(o->tess_out);
        if (!o->pn_export.empty()) outputs.push_back(o->pn_export);
        require_outputs({o->in}, outputs);
        require_mesh_format(o->out);
        if (o->tessellate) require_mesh_format(o->tess_out);
        if (is_gltf(o->in) && is_gltf(o->out)) {
            if (o->tessellate || !o->pn_export.empty())
                throw Error(ErrorKind::InvalidArgument, "simplify: --tessellate and --pn-export take one mesh; a glTF scene "
                                                        "in and out is simplified primitive by primitive");
            if (o->no_repair) s.repair.reset();
            else {
                s.repair.emplace();
                s.repair->weld = o->weld;
            }
            s.max_error = o->max_error;
            s.max_error_relative = !o->absolute_error;
            s.max_memory_mib = o->max_memory;  // for each primitive
            const nlohmann::json j = simplify_scene(o->in, o->out, s, expert, o->quiet || o->json);
            if (o->json) fmt::print("{}\n", j.dump(2));
            else if (!o->quiet)
                fmt::print(stderr, "{}: {} -> {} faces in {} primitives; {} nodes, {} materials, {} textures, {} images kept\n", o->out,
                           j["input_faces"].get<std::size_t>(), j["output_faces"].get<std::size_t>(), j["scene"]["primitives"].get<std::size_t>(),
                           j["scene"]["nodes"].get<std::size_t>(), j["scene"]["materials"].get<std::size_t>(),
                           j["scene"]["textures"].get<std::size_t>(), j["scene"]["images"].get<std::size_t>());
            return 0;
        }
        ReadResult r = read_input(o->in, !o->quiet && !o->json);
        s.max_memory_mib = o->max_memory;
        RepairOptions ro;
        ro.weld = o->weld;
        if (o->no_repair) {
            TriangleMesh copy = r.mesh;
            const RepairReport need = repair(copy, ro);
            if (need.changed())
                throw Error(ErrorKind::InvalidMesh, o->in + ": needs repair (" + need.summary() + "); run without --no-repair to repair it");
            s.repair.reset();
        } else {
            s.repair = ro;
        }
        s.max_error = o->max_error;
        s.max_error_relative = !o->absolute_error;
        ProgressLine progress(!o->quiet && !o->json, "simplifying");
        s.progress = [&](double f) { return progress.update(f); };
        SimplifyResult res;
        try {
            res = expert ? simplify(std::move(r.mesh), s, *expert) : simplify(std::move(r.mesh), s);
        } catch (const Error& e) {  // a refusal of this input (its size, its targets, its faces): named, for batches
            if (e.kind() != ErrorKind::InvalidArgument && e.kind() != ErrorKind::InvalidMesh) throw;
            throw Error(e.kind(), o->in + ": " + e.what());
        }
        progress.finish();
        if (o->max_error > 0 && !res.report.max_error_met)
            throw Error(ErrorKind::InvalidArgument,
                        fmt::format("{}: no simplification is within --max-error: even the input itself, {}, measures {:.6g} "
                                    "(bound {:.6g}); nothing written",
                                    o->in, s.metric == Metric::PN ? fmt::format("as a PN surface at N = {}", s.error_factor) : "flat",
                                    res.report.measured_max, res.report.max_error));
        // The base carries its creases (split vertices): its tessellation and export need no angle.
        TriangleMesh tess;
        if (o->tessellate) tess = tessellate(res.mesh, o->tessellate, o->threads);
        std::string pn_bytes;  // built before anything is written: a refusal leaves no file behind
        if (!o->pn_export.empty()) {
            PNExportOptions pe;
            pe.float64 = o->pn_float64;
            pn_bytes = pn_export_bytes(res.mesh, pe);
        }
        WriteOptions w;
        w.ascii = o->ascii;
        write_output(o->out, res.mesh, w);
        if (o->tessellate) write_output(o->tess_out, tess, w);
        if (!o->pn_export.empty()) write_file_atomically(o->pn_export, pn_bytes);
        nlohmann::json j = nlohmann::json::parse(report_json(res.report));
        j["input"] = o->in;
        j["output"] = o->out;
        if (o->tessellate)
            j["tessellation"] = {{"factor", o->tessellate}, {"file", o->tess_out}, {"vertices", tess.num_vertices()}, {"faces", tess.num_faces()}};
        if (!o->pn_export.empty())
            j["pn_export"] = {{"file", o->pn_export}, {"patches", res.mesh.num_faces()}, {"bytes", pn_bytes.size()},
                              {"scalar", o->pn_float64 ? "float64" : "float32"}};
        if (o->json) fmt::print("{}\n", j.dump(2));
        else if (!o->quiet) print_report(stderr, j);
        return 0;
    };
}

}  // namespace pnsimp::cli
