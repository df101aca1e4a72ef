// pnsimp measure: Metro-style distance between two meshes.
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/pn_surface.h"

namespace pnsimp::cli {
namespace {

// A mesh as measured: itself, or its PN surface tessellated at `pn_factor` (defined by the
// normals the file carries).
TriangleMesh load_for_measure(const std::string& path, int pn_factor, double crease) {
    ReadResult r = read_input(path);
    if (pn_factor <= 1) return std::move(r.mesh);
    if (!r.mesh.has_normals())
        throw Error(ErrorKind::InvalidArgument, path + ": --pn-factor needs per-vertex normals in the file (they define the PN surface)");
    return tessellate(r.mesh, pn_factor, 0, crease);
}

}  // namespace

Command add_measure(CLI::App& app, bool all) {
    auto* cmd = app.add_subcommand("measure", "Metro-style Hausdorff, mean and RMS distance between two meshes");
    struct Opts {
        std::string a, b;
        std::size_t samples = 0;
        std::uint64_t seed = 1;
        int fa = 1, fb = 1, threads = 0;
        double crease = 0;
        bool json = false, feature_region = false;
        std::string per_vertex;
        double texture_size = 0;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("A", o->a, "Reference mesh (relative figures use its bounding-box diagonal)")->required();
    cmd->add_option("B", o->b, "Mesh to compare")->required();
    cmd->add_option("--samples", o->samples, "Area samples per direction (0 = max(1e6, 10 × the larger face count), measure.h)")
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Sampling seed: the same seed gives the same report")
        ->capture_default_str()
        ->group(research_group(all));
    cmd->add_option("--pn-factor-a", o->fa, "Measure A through its PN surface tessellated at this factor (needs normals)")
        ->check(CLI::Range(1, 64));
    cmd->add_option("--pn-factor-b", o->fb, "Measure B through its PN surface tessellated at this factor (needs normals)")
        ->check(CLI::Range(1, 64));
    cmd->add_option("--crease-angle", o->crease, "With --pn-factor: the crease rule's angle in degrees (0 = off)")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (the report does not depend on it)")->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->add_flag("--feature-region", o->feature_region,
                  "Also report the figures restricted to samples whose nearest vertex of A is in the top 30 % of the "
                  "feature metric F")
        ->group(research_group(all));
    cmd->add_option("--per-vertex", o->per_vertex, "Write B as PLY with each vertex's distance to A and a heat-map colour");
    cmd->add_option("--texture-size", o->texture_size, "Texture width in pixels: uv deviation also in pixels")
        ->check(positive_number());
    return [=] {
        if (!o->per_vertex.empty()) {
            if (o->per_vertex.size() < 4 || o->per_vertex.substr(o->per_vertex.size() - 4) != ".ply")
                throw Error(ErrorKind::InvalidArgument, o->per_vertex + ": --per-vertex writes PLY (use a .ply name)");
            require_outputs({o->a, o->b}, {o->per_vertex});
        }
        const TriangleMesh A = load_for_measure(o->a, o->fa, o->crease);
        const TriangleMesh B = load_for_measure(o->b, o->fb, o->crease);
        MeasureOptions mo;
        mo.samples = o->samples;
        mo.seed = o->seed;
        mo.threads = o->threads;
        const DistanceReport r = measure_distance(A, B, mo);
        const AttributeDeviation ad = measure_attribute_deviation(A, B, mo);
        const double diag = r.diagonal > 0 ? r.diagonal : 1.0;
        DistanceReport fr;
        if (o->feature_region) {
            const FeatureField f = compute_features(A, A.has_normals() ? A.normals : angle_weighted_normals(A));
            std::vector<char> region(A.num_vertices());
            for (std::size_t i = 0; i < region.size(); ++i) region[i] = f.metric[i] > f.alpha;
            fr = measure_distance_in_region(A, B, region, mo);
        }
        if (!o->per_vertex.empty()) {
            std::vector<double> vd;
            vd = vertex_distances(B, SurfaceIndex(A), mo.threads);
            double mx = 0;
            for (double x : vd) mx = std::max(mx, x);
            WriteOptions w;
            w.vertex_properties = {{"distance", std::vector<float>(vd.begin(), vd.end())}};
            w.vertex_colors.resize(vd.size());
            for (std::size_t i = 0; i < vd.size(); ++i) {
                const double x = mx > 0 ? vd[i] / mx : 0;  // blue (0) → green → red (max)
                w.vertex_colors[i] = {std::uint8_t(255 * std::clamp(2 * x - 1, 0.0, 1.0)),
                                      std::uint8_t(255 * (1 - std::abs(2 * x - 1))),
                                      std::uint8_t(255 * std::clamp(1 - 2 * x, 0.0, 1.0))};
            }
            write_output(o->per_vertex, B, w);
        }
        if (o->json) {
            nlohmann::json j = nlohmann::json::parse(measure_json(r, &ad, o->texture_size));
            j["a"] = o->a;
            j["b"] = o->b;
            j["pn_factor_a"] = o->fa;
            j["pn_factor_b"] = o->fb;
            if (o->feature_region) {
                j["feature_region"] = nlohmann::json::parse(measure_json(fr));
                j["feature_region"].erase("diagonal");
            }
            fmt::print("{}\n", j.dump(2));
            return 0;
        }
        fmt::print("A = {}{}\nB = {}{}\ndiagonal of A = {:.6g}\n", o->a, o->fa > 1 ? fmt::format(" (PN, N = {})", o->fa) : "",
                   o->b, o->fb > 1 ? fmt::format(" (PN, N = {})", o->fb) : "", r.diagonal);
        fmt::print("{:<10} {:>13} {:>13} {:>13} {:>10} {:>10} {:>10}  samples (area/edge/vertex)\n", "", "max", "mean", "rms",
                   "max %", "mean %", "rms %");
        auto row = [&](const char* name, double mx, double mean, double rms, std::string samples) {
            fmt::print("{:<10} {:>13.6g} {:>13.6g} {:>13.6g} {:>10.5f} {:>10.5f} {:>10.5f}  {}\n", name, mx, mean, rms,
                       100 * mx / diag, 100 * mean / diag, 100 * rms / diag, samples);
        };
        auto s = [](const OneSidedDistance& d) { return fmt::format("{}/{}/{}", d.area_samples, d.edge_samples, d.vertex_samples); };
        row("A -> B", r.a_to_b.max, r.a_to_b.mean, r.a_to_b.rms, s(r.a_to_b));
        row("B -> A", r.b_to_a.max, r.b_to_a.mean, r.b_to_a.rms, s(r.b_to_a));
        row("symmetric", r.max, r.mean, r.rms, "");
        auto attr = [&](const char* name, const AttributeDeviation::Figures& f, double scale, const char* unit) {
            fmt::print("{:<10} {:>13.6g} {:>13.6g} {:>13.6g}  p90 {:.6g} ({}, both directions)\n", name, f.max * scale, f.mean * scale,
                       f.rms * scale, f.p90 * scale, unit);
        };
        if (ad.uv) attr("uv", ad.uv_figures, 1.0, "texture units");
        if (ad.uv && o->texture_size > 0) attr("uv px", ad.uv_figures, o->texture_size, "pixels");
        if (ad.color) attr("colour", ad.color_figures, 1.0, "RGBA distance");
        if (o->feature_region) {
            fmt::print("feature region (nearest vertex of A in the top 30 % of F):\n");
            row("A -> B", fr.a_to_b.max, fr.a_to_b.mean, fr.a_to_b.rms, fmt::format("{}", fr.a_to_b.area_samples));
            row("B -> A", fr.b_to_a.max, fr.b_to_a.mean, fr.b_to_a.rms, fmt::format("{}", fr.b_to_a.area_samples));
            row("symmetric", fr.max, fr.mean, fr.rms, "");
        }
        return 0;
    };
}

}  // namespace pnsimp::cli
