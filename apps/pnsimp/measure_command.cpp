// pnsimp measure: Metro-style distance between two meshes (SPEC §6).
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh_io.h"
#include "pnsimp/tessellate.h"

namespace pnsimp::cli {
namespace {

nlohmann::json one_side(const OneSidedDistance& d, double diag) {
    return {{"max", d.max}, {"mean", d.mean}, {"rms", d.rms}, {"max_rel", d.max / diag}, {"mean_rel", d.mean / diag},
            {"rms_rel", d.rms / diag}, {"area_samples", d.area_samples}, {"edge_samples", d.edge_samples},
            {"vertex_samples", d.vertex_samples}};
}

TriangleMesh load_for_measure(const std::string& path, int pn_factor, bool file_normals) {
    ReadResult r = read_mesh(path);
    if (pn_factor <= 1) return std::move(r.mesh);
    if (!file_normals || !r.mesh.has_normals()) {
        if (!r.mesh.has_normals())
            throw Error(ErrorKind::InvalidArgument, path + ": --pn-factor needs per-vertex normals in the file (the PN surface is defined by them)");
    }
    return tessellate(r.mesh, pn_factor, 0);
}

}  // namespace

Command add_measure(CLI::App& app) {
    auto* cmd = app.add_subcommand("measure", "Metro-style Hausdorff, mean and RMS distance between two meshes");
    struct Opts {
        std::string a, b;
        std::size_t samples = 0;
        std::uint64_t seed = 1;
        int fa = 1, fb = 1, threads = 0;
        bool json = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("A", o->a, "Reference mesh (relative figures use its bounding-box diagonal)")->required();
    cmd->add_option("B", o->b, "Mesh to compare")->required();
    cmd->add_option("--samples", o->samples, "Area samples per direction (0 = max(1e6, 10 × the larger face count))")
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Sampling seed: the same seed gives the same report")->capture_default_str();
    cmd->add_option("--pn-factor-a", o->fa, "Measure A through its PN surface tessellated at this factor (needs normals)")
        ->check(CLI::Range(1, 64));
    cmd->add_option("--pn-factor-b", o->fb, "Measure B through its PN surface tessellated at this factor (needs normals)")
        ->check(CLI::Range(1, 64));
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (the report does not depend on it)")->capture_default_str();
    cmd->add_flag("--json", o->json, "Print one JSON object");
    return [=] {
        const TriangleMesh A = load_for_measure(o->a, o->fa, true);
        const TriangleMesh B = load_for_measure(o->b, o->fb, true);
        MeasureOptions mo;
        mo.samples = o->samples;
        mo.seed = o->seed;
        mo.threads = o->threads;
        const DistanceReport r = measure_distance(A, B, mo);
        const double diag = r.diagonal > 0 ? r.diagonal : 1.0;
        if (o->json) {
            nlohmann::json j = {{"a", o->a}, {"b", o->b}, {"pn_factor_a", o->fa}, {"pn_factor_b", o->fb},
                                {"diagonal", r.diagonal}, {"a_to_b", one_side(r.a_to_b, diag)},
                                {"b_to_a", one_side(r.b_to_a, diag)},
                                {"symmetric", {{"max", r.max}, {"mean", r.mean}, {"rms", r.rms}, {"max_rel", r.max / diag},
                                               {"mean_rel", r.mean / diag}, {"rms_rel", r.rms / diag}}}};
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
        return 0;
    };
}

}  // namespace pnsimp::cli
