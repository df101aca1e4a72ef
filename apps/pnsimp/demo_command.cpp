// pnsimp demo: the main job end to end on a built-in shape.
#include <fmt/core.h>

#include <filesystem>

#include "commands.h"
#include "pnsimp/expert.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/simplify.h"

namespace pnsimp::cli {

Command add_demo(CLI::App& app, bool /*all*/) {
    auto* cmd = app.add_subcommand("demo", "Run the main job end to end on a built-in shape (no input files needed)");
    auto dir = std::make_shared<std::string>("pnsimp-demo");
    auto faces = std::make_shared<std::size_t>(400);
    cmd->add_option("--output-dir", *dir, "Folder for the demo's output files")->capture_default_str();
    cmd->add_option("--faces", *faces, "Base faces to simplify to")->capture_default_str();
    return [=] {
        namespace fs = std::filesystem;
        fs::create_directories(*dir);
        const TriangleMesh shape = shapes::dome_cylinder(96);
        const std::string in_path = (fs::path(*dir) / "dome_cylinder.ply").string();
        write_output(in_path, shape, {});
        fmt::print("Built-in input: a capped cylinder (flat bottom with a sharp rim, hemispherical dome), {}\n\n", in_path);
        print_info(in_path, compute_info(shape), nullptr);
        struct Row {
            std::string name;
            SimplifyReport report;
            DistanceReport flat, pn;
        };
        std::vector<Row> rows;
        std::vector<TriangleMesh> bases;
        MeasureOptions mo;
        mo.samples = 300000;
        // The paper's metric with its carried normals and λ, no feature weights (they raise the
        // error: docs/results.md); then the quality levels.
        ExpertOptions paper = paper_method();
        paper.features = false;
        struct Variant {
            std::string name;
            Metric metric;
            Quality quality;
            const ExpertOptions* expert;
        };
        const Variant variants[] = {{"qem", Metric::QEM, Quality::Default, nullptr},
                                    {"pn-paper", Metric::PN, Quality::Default, &paper},
                                    {"fast", Metric::PN, Quality::Fast, nullptr},
                                    {"default", Metric::PN, Quality::Default, nullptr},
                                    {"best", Metric::PN, Quality::Best, nullptr}};
        for (const Variant& v : variants) {
            SimplifyOptions o;
            o.metric = v.metric;
            o.quality = v.quality;
            o.target_faces = *faces;
            o.measure = false;  // measured below, both ways, at one sample count for every row
            const SimplifyResult r = v.expert ? simplify(shape, o, *v.expert) : simplify(shape, o);
            const std::string base = (fs::path(*dir) / ("dome_cylinder_" + v.name + ".ply")).string();
            const std::string tess = (fs::path(*dir) / ("dome_cylinder_" + v.name + "_pn4.ply")).string();
            const TriangleMesh t = tessellate(r.mesh, 4);  // the base carries its creases
            write_output(base, r.mesh, {});
            write_output(tess, t, {});
            bases.push_back(r.mesh);
            rows.push_back({v.name, r.report, measure_distance(shape, r.mesh, mo), measure_distance(shape, t, mo)});
            fmt::print("\n{}: base -> {} ({} faces), PN tessellation N = 4 -> {} ({} faces)\n", v.name, base, r.mesh.num_faces(),
                       tess, t.num_faces());
        }
        const double d = rows[0].flat.diagonal;
        fmt::print("\nSide by side (error vs the input, % of its bounding-box diagonal {:.4g}; Metro-style, {} samples per direction):\n",
                   d, mo.samples);
        fmt::print("{:<9} {:>6} {:>6} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "variant", "faces", "verts", "time s",
                   "flat max", "flat mean", "flat rms", "PN4 max", "PN4 mean", "PN4 rms");
        for (const Row& r : rows)
            fmt::print("{:<9} {:>6} {:>6} {:>7.3f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f}\n", r.name,
                       r.report.output_faces, r.report.output_vertices, r.report.seconds, 100 * r.flat.max / d,
                       100 * r.flat.mean / d, 100 * r.flat.rms / d, 100 * r.pn.max / d, 100 * r.pn.mean / d, 100 * r.pn.rms / d);
        fmt::print("\nqem: flat Garland-Heckbert QEM, used flat. pn-paper: the paper's PN metric with its carried normals.\n"
                   "fast, default, best: pnsimp's quality levels (--quality), used through their PN surface at\n"
                   "N = 4 (PN4 columns); best keeps the rim as a crease (split vertices: verts counts the copies).\n");
        std::vector<ViewBase> named;
        for (std::size_t i = 0; i < bases.size(); ++i) named.push_back({rows[i].name, &bases[i], {}});
        const std::string page = (fs::path(*dir) / "view.html").string();
        write_view_page({"dome_cylinder.ply", &shape, {}}, named, page, 0, 4, 0);
        fmt::print("\nEvery base and its PN surface, drawn by the GPU in a browser (WebGL2, no server): {}\n", page);
        return 0;
    };
}

}  // namespace pnsimp::cli
