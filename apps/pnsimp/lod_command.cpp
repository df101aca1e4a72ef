// pnsimp lod: a chain of levels of detail, each simplified from the previous one (so vertices
// nest), each measured against the input, written as one file per level, one glTF/GLB with the
// levels as separate meshes, and a JSON manifest an engine can pick a level from.
#include <fmt/core.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "util/whole_file.h"
#include "interrupt.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "report.h"

namespace pnsimp::cli {
namespace {

// "1%,5%,20%" or "0.01,0.05": fractions; "1e-2,3e-3": plain numbers.
std::vector<double> parse_list(const std::string& text, const std::string& what, bool percent_allowed) {
    std::vector<double> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
        const bool pct = !item.empty() && item.back() == '%';
        if (pct && !percent_allowed) throw Error(ErrorKind::InvalidArgument, what + ": '" + item + "': no % here");
        try {
            std::size_t used = 0;
            const std::string num = pct ? item.substr(0, item.size() - 1) : item;
            double v = std::stod(num, &used);
            if (used != num.size()) throw std::invalid_argument(item);
            if (pct) v /= 100;
            out.push_back(v);
        } catch (const std::logic_error&) {
            throw Error(ErrorKind::InvalidArgument, what + ": '" + item + "' is not a number");
        }
    }
    if (out.empty()) throw Error(ErrorKind::InvalidArgument, what + ": empty list");
    return out;
}

struct Opts {
    std::string in, prefix, levels, errors, metric = "pn", format = "ply";
    int error_factor = 4, threads = 0;
    std::size_t error_samples = 0;
    double crease = 0;
    bool json = false, quiet = false;
};

// Level i's file: what the outputs' check names before any work and what the manifest lists.
std::string level_file(const Opts& o, std::size_t i) { return fmt::format("{}_lod{}.{}", o.prefix, i, o.format); }

// A glTF scene's levels: each triangle primitive its own chain (in its mesh's frame, bounds
// relative to its own diagonal), each level written as the whole scene with that level's
// primitives, and PREFIX.glb holding every level under its own root node, materials, textures
// and images shared.
int lod_scene(const Opts& o, const LodOptions& lo, bool by_error) {
    if (o.format != "glb" && o.format != "gltf")
        throw Error(ErrorKind::InvalidArgument, "lod: a glTF scene's levels are written as scenes: use --format glb or gltf");
    GltfScene scene = GltfScene::read(o.in);
    for (const std::string& d : scene.not_carried) fmt::print(stderr, "warning: {}: not kept: {}\n", o.in, d);
    std::vector<std::vector<LodLevel>> chains;
    for (const auto& p : scene.primitives) chains.push_back(lod(p.geometry, lo));
    const std::size_t n = chains.front().size();
    nlohmann::json manifest = {{"input", o.in}, {"metric", o.metric}, {"scene", true},
                               {"error_as_used", o.metric == "pn" ? fmt::format("PN surface, N = {}", o.error_factor) : "flat"},
                               {"errors_relative_to", "each primitive's own bounding-box diagonal"},
                               {"glb", o.prefix + ".glb"}, {"levels", nlohmann::json::array()}};
    std::vector<std::vector<const TriangleMesh*>> levels(n);
    for (std::size_t i = 0; i < n; ++i) {
        std::size_t faces = 0;
        double worst = 0;
        nlohmann::json prims = nlohmann::json::array();
        for (std::size_t k = 0; k < chains.size(); ++k) {
            const SimplifyReport& st = chains[k][i].report;
            faces += st.output_faces;
            const double rel = st.measured_diagonal > 0 ? st.measured_max / st.measured_diagonal : 0;
            worst = std::max(worst, rel);
            prims.push_back({{"primitive", scene.primitives[k].name}, {"faces", st.output_faces}, {"max_rel", rel},
                             {"rms_rel", st.measured_diagonal > 0 ? st.measured_rms / st.measured_diagonal : 0}});
            levels[i].push_back(&chains[k][i].mesh);
        }
        manifest["levels"].push_back({{"level", i}, {"faces", faces}, {"file", level_file(o, i)},
                                      {by_error ? "max_error_rel" : "target_fraction", chains.front()[i].requested},
                                      {"max_rel", worst}, {"primitives", prims}});
        if (!o.quiet && !o.json) fmt::print(stderr, "  level {}  {:>8} faces  Hausdorff ≤ {:.4f} % of each primitive's diagonal\n", i, faces, 100 * worst);
    }
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < chains.size(); ++k) scene.primitives[k].geometry = chains[k][i].mesh;
        const std::string file = manifest["levels"][i]["file"];
        register_output(file);
        scene.write(file);
    }
    register_output(o.prefix + ".glb");
    scene.write_levels(o.prefix + ".glb", levels);
    register_output(o.prefix + ".json");
    write_file_atomically(o.prefix + ".json", manifest.dump(2) + "\n");
    if (o.json) fmt::print("{}\n", manifest.dump(2));
    else if (!o.quiet) fmt::print(stderr, "{} -> {}_lod*.{}, {}.glb, {}.json\n", o.in, o.prefix, o.format, o.prefix, o.prefix);
    return 0;
}

}  // namespace

Command add_lod(CLI::App& app, bool all) {
    auto* cmd = app.add_subcommand(
        "lod", "Levels of detail: a chain of simplifications, each from the previous level, each measured against the input");
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Input mesh")->required();
    cmd->add_option("-o,--output-prefix", o->prefix,
                    "Writes PREFIX_lod0.EXT (finest) ..., PREFIX.glb with every level as its own mesh, and PREFIX.json")
        ->required();
    auto* lv = cmd->add_option("--levels", o->levels, "Face counts as fractions of the input, e.g. 20%,5%,1% (any order)");
    auto* le = cmd->add_option("--errors", o->errors,
                               "Error bounds as fractions of the input's diagonal, e.g. 1e-3,3e-3,1e-2 (symmetric Hausdorff of "
                               "each level as used, against the input)");
    lv->excludes(le);
    cmd->add_option("--metric", o->metric, "pn (PN base meshes) or qem (flat)")->check(CLI::IsMember({"pn", "qem"}))->capture_default_str();
    cmd->add_option("--format", o->format, "Format of the per-level files")
        ->check(CLI::IsMember({"ply", "obj", "off", "stl", "glb", "gltf"}))
        ->capture_default_str();
    cmd->add_option("--error-factor", o->error_factor, "pn: tessellation factor at which each level's error is measured")
        ->check(CLI::Range(1, 64))
        ->capture_default_str()
        ->group(research_group(all));
    cmd->add_option("--error-samples", o->error_samples, "Area samples per direction of each measurement (0 = measure's default)");
    cmd->add_option("--crease-angle", o->crease, "Sharp features, as for simplify: degrees, 0 = none")->check(CLI::Range(0.0, 180.0))->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (output does not depend on it)")->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_flag("--json", o->json, "Print the manifest on stdout");
    cmd->add_flag("-q,--quiet", o->quiet, "No report");
    return [=] {
        if (o->levels.empty() == o->errors.empty())
            throw Error(ErrorKind::InvalidArgument, "lod: give --levels F1,F2,... or --errors E1,E2,...");
        const bool by_error = !o->errors.empty();
        std::vector<double> steps = parse_list(by_error ? o->errors : o->levels, by_error ? "--errors" : "--levels", !by_error);
        for (double v : steps)
            if (!(v > 0) || (!by_error && v > 1))
                throw Error(ErrorKind::InvalidArgument, fmt::format("lod: {} must be in (0, 1], got {}", by_error ? "an error" : "a level", v));
        // Finest first: the largest face fraction, or the smallest error.
        if (by_error) std::sort(steps.begin(), steps.end());
        else std::sort(steps.begin(), steps.end(), std::greater<>());
        steps.erase(std::unique(steps.begin(), steps.end()), steps.end());

        // Every file the levels will be written to, checked before any work (at most one per step).
        std::vector<std::string> outputs;
        for (std::size_t i = 0; i < steps.size(); ++i) outputs.push_back(level_file(*o, i));
        outputs.push_back(o->prefix + ".glb");
        outputs.push_back(o->prefix + ".json");
        require_outputs({o->in}, outputs);
        LodOptions lo;
        (by_error ? lo.error_bounds : lo.face_fractions) = steps;
        lo.simplify.metric = o->metric == "qem" ? Metric::QEM : Metric::PN;
        lo.simplify.crease_angle_deg = o->crease;
        lo.simplify.threads = o->threads;
        lo.simplify.error_factor = o->error_factor;
        lo.simplify.error_samples = o->error_samples;
        if (is_gltf(o->in)) return lod_scene(*o, lo, by_error);
        ReadResult r = read_input(o->in, !o->quiet && !o->json);
        const std::vector<LodLevel> chain = lod(r.mesh, lo);
        const double diagonal = chain.front().report.measured_diagonal;
        const std::string ext = "." + o->format;
        nlohmann::json manifest = {{"input", o->in}, {"input_faces", chain.front().report.input_faces}, {"metric", o->metric},
                                   {"diagonal", diagonal}, {"repair", chain.front().report.repair.summary()},
                                   {"error_as_used", o->metric == "pn" ? fmt::format("PN surface, N = {}", o->error_factor) : "flat"},
                                   {"glb", o->prefix + ".glb"}, {"levels", nlohmann::json::array()}};
        std::vector<TriangleMesh> levels;
        for (std::size_t i = 0; i < chain.size(); ++i) {
            const SimplifyReport& st = chain[i].report;
            manifest["levels"].push_back({{"level", i}, {"faces", st.output_faces}, {"vertices", st.output_vertices},
                                          {"file", level_file(*o, i)}, {"glb_mesh", i},
                                          {by_error ? "max_error_rel" : "target_fraction", chain[i].requested},
                                          {"error", {{"max", st.measured_max}, {"mean", st.measured_mean}, {"rms", st.measured_rms},
                                                     {"max_rel", st.measured_max / diagonal}, {"mean_rel", st.measured_mean / diagonal},
                                                     {"rms_rel", st.measured_rms / diagonal}}}});
            if (!o->quiet && !o->json)
                fmt::print(stderr, "  level {}  {:>8} faces  Hausdorff {:.4f} %  mean {:.4f} %  RMS {:.4f} %\n", i, st.output_faces,
                           100 * st.measured_max / diagonal, 100 * st.measured_mean / diagonal, 100 * st.measured_rms / diagonal);
            levels.push_back(chain[i].mesh);
        }
        // Everything computed: now write (each file atomically; nothing is written on failure above).
        std::vector<std::pair<std::string, const TriangleMesh*>> named;
        for (std::size_t i = 0; i < levels.size(); ++i) {
            const std::string file = manifest["levels"][i]["file"];
            register_output(file);
            write_output(file, levels[i], {});
            named.emplace_back(fmt::format("lod{}", i), &levels[i]);
        }
        register_output(o->prefix + ".glb");
        write_gltf_meshes(o->prefix + ".glb", named);
        register_output(o->prefix + ".json");
        write_file_atomically(o->prefix + ".json", manifest.dump(2) + "\n");
        if (o->json) fmt::print("{}\n", manifest.dump(2));
        else if (!o->quiet) fmt::print(stderr, "{} -> {}_lod*{}, {}.glb, {}.json\n", o->in, o->prefix, ext, o->prefix, o->prefix);
        return 0;
    };
}

}  // namespace pnsimp::cli
