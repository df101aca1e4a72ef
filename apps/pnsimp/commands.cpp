// info, tessellate and demo.
#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

namespace pnsimp::cli {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

void require_output_folder(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(fs::path(path)).parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(ErrorKind::Io, path + ": cannot write there: folder " + dir.string() + " does not exist");
}

namespace {

nlohmann::json info_json(const MeshInfo& i, const ReadReport* r) {
    nlohmann::json j = {
        {"vertices", i.vertices}, {"triangles", i.faces}, {"edges", i.edges},
        {"boundary_edges", i.boundary_edges}, {"boundary_loops", i.boundary_loops},
        {"non_manifold_edges", i.non_manifold_edges}, {"non_manifold_vertices", i.non_manifold_vertices},
        {"components", i.components}, {"euler_characteristic", i.euler_characteristic},
        {"genus", i.genus >= 0 ? nlohmann::json(i.genus) : nlohmann::json(nullptr)},
        {"duplicate_positions", i.duplicate_positions}, {"unreferenced_vertices", i.unreferenced_vertices},
        {"split_crease_edges", i.split_crease_edges},
        {"degenerate_faces", i.degenerate_faces}, {"zero_area_faces", i.zero_area_faces},
        {"misoriented_edges", i.misoriented_edges}, {"manifold", i.manifold()}, {"closed", i.closed()},
        {"bbox_min", {i.bbox.min.x, i.bbox.min.y, i.bbox.min.z}},
        {"bbox_max", {i.bbox.max.x, i.bbox.max.y, i.bbox.max.z}}, {"bbox_diagonal", i.bbox.diagonal()}};
    if (r) {
        j["format"] = r->format;
        j["compressed"] = r->compressed;
        j["faces"] = r->source_faces;
        j["polygons_triangulated"] = r->polygons_split;
        j["stl_corners_welded"] = r->welded;
        j["has_normals"] = r->file_normals;
    }
    return j;
}

void print_info(const std::string& name, const MeshInfo& i, const ReadReport* r) {
    fmt::print("{}\n", name);
    if (r)
        fmt::print("  format               {}{}\n  faces in file        {} ({} polygons fan-triangulated)\n", r->format,
                   r->compressed ? " (gzip)" : "", r->source_faces, r->polygons_split);
    if (r && r->welded) fmt::print("  STL corners welded   {}\n", r->welded);
    fmt::print("  vertices             {}\n  triangles            {}\n  edges                {}\n", i.vertices, i.faces, i.edges);
    fmt::print("  bounding box         [{:.6g}, {:.6g}, {:.6g}] – [{:.6g}, {:.6g}, {:.6g}]\n", i.bbox.min.x, i.bbox.min.y,
               i.bbox.min.z, i.bbox.max.x, i.bbox.max.y, i.bbox.max.z);
    fmt::print("  diagonal             {:.6g}\n", i.bbox.diagonal());
    fmt::print("  boundary             {} edges in {} loops{}\n", i.boundary_edges, i.boundary_loops, i.closed() ? " (closed)" : "");
    if (i.split_crease_edges)
        fmt::print("  split creases        {} edge pairs (vertex copies at one position with different normals: a crease "
                   "for pnsimp tessellate; {} of the boundary edges)\n",
                   i.split_crease_edges, 2 * i.split_crease_edges);
    fmt::print("  non-manifold         {} edges, {} vertices{}\n", i.non_manifold_edges, i.non_manifold_vertices,
               i.manifold() ? " (manifold)" : "");
    fmt::print("  components           {}\n", i.components);
    if (i.genus >= 0) fmt::print("  genus                {}\n", i.genus);
    else fmt::print("  genus                n/a (not manifold)\n");
    fmt::print("  euler characteristic {}\n", i.euler_characteristic);
    fmt::print("  duplicate positions  {}\n  unreferenced verts   {}\n", i.duplicate_positions, i.unreferenced_vertices);
    fmt::print("  degenerate faces     {} (repeated index), {} zero-area\n", i.degenerate_faces, i.zero_area_faces);
    fmt::print("  misoriented edges    {}\n", i.misoriented_edges);
    if (r) fmt::print("  normals in file      {}\n", r->file_normals ? "yes" : "no");
}

}  // namespace

Command add_info(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "Print size, bounding box, topology and defects of a mesh file");
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    cmd->add_option("FILE", *path, "Mesh file (.obj .off .ply .stl .gltf .glb, optionally .gz)")->required();
    cmd->add_flag("--json", *json, "Print one JSON object instead of text");
    return [=] {
        const ReadResult r = read_mesh(*path);
        const MeshInfo info = compute_info(r.mesh);
        TriangleMesh copy = r.mesh;
        const std::string repair_summary = repair(copy).summary();  // what simplify would repair
        if (*json) {
            nlohmann::json j = info_json(info, &r.report);
            j["file"] = *path;
            j["repair"] = repair_summary;
            fmt::print("{}\n", j.dump(2));
        } else {
            print_info(*path, info, &r.report);
            fmt::print("  repair (simplify)    {}\n", repair_summary);
        }
        return 0;
    };
}

Command add_tessellate(CLI::App& app) {
    auto* cmd = app.add_subcommand("tessellate", "Tessellate the curved PN surface of a mesh (SPEC §1)");
    struct Opts {
        std::string in, out;
        int factor = 0, levels = -1, threads = 0;
        double crease = 0;
        bool file_normals = false, angle_weighted = false, ascii = false, quiet = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Base mesh (its normals, which define its PN surface, are used if it has them)")->required();
    cmd->add_option("-o,--output", o->out, "Output mesh (format by extension)")->required();
    auto* f = cmd->add_option("--factor", o->factor, "N segments per edge, 1..1024 (F·N² triangles)")->check(CLI::Range(1, 1024));
    auto* l = cmd->add_option("--levels", o->levels, "K recursive 1-to-4 splits, i.e. N = 2^K, 0..10")->check(CLI::Range(0, 10));
    f->excludes(l);
    l->excludes(f);
    auto* fn = cmd->add_flag("--file-normals", o->file_normals,
                             "Require the file's normals (the default uses them when the file has them, else angle-weighted "
                             "normals of the faces)");
    auto* aw = cmd->add_flag("--angle-weighted-normals", o->angle_weighted,
                             "Ignore the file's normals: angle-weighted normals of the faces (a base's own PN surface is "
                             "the one with its normals)");
    fn->excludes(aw);
    aw->excludes(fn);
    cmd->add_flag("--ascii", o->ascii, "Write PLY/STL as ASCII (default: binary little-endian)");
    cmd->add_option("--crease-angle", o->crease,
                    "Crease rule (SPEC §7): edges whose faces' normals differ by more than this many degrees get straight "
                    "boundary curves and per-sector normals; 0 = off (the paper's plain PN triangles). Creases stored as "
                    "split vertices (copies at one position with different normals, as pnsimp simplify --crease-angle "
                    "writes a pn base) are read as creases at any setting")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (output does not depend on it)")->capture_default_str();
    cmd->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
    return [=] {
        if (o->factor == 0 && o->levels < 0) throw Error(ErrorKind::InvalidArgument, "tessellate: give --factor N or --levels K");
        const int n = o->factor ? o->factor : (1 << o->levels);
        require_output_folder(o->out);
        ReadResult r = read_mesh(o->in);
        // A pnsimp base is its positions and normals together: by default they are used as read.
        const bool used_file = !o->angle_weighted && r.mesh.has_normals();
        if (o->file_normals && !r.mesh.has_normals())
            throw Error(ErrorKind::InvalidArgument, o->in + ": --file-normals given but the file has no per-vertex normals");
        if (!used_file) r.mesh.normals = angle_weighted_normals(r.mesh);
        const auto t0 = Clock::now();
        const TriangleMesh out = tessellate(r.mesh, n, o->threads, o->crease);
        const double dt = seconds_since(t0);
        WriteOptions w;
        w.ascii = o->ascii;
        write_mesh(o->out, out, w);
        if (!o->quiet)
            fmt::print("tessellated {} triangles at N = {} ({} normals) into {} vertices, {} triangles in {:.3f} s -> {}\n",
                       r.mesh.num_faces(), n, used_file ? "file" : "angle-weighted", out.num_vertices(), out.num_faces(),
                       dt, o->out);
        return 0;
    };
}

Command add_demo(CLI::App& app) {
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
        write_mesh(in_path, shape);
        fmt::print("Built-in input: a capped cylinder (flat bottom with a sharp rim, hemispherical dome), {}\n\n", in_path);
        print_info(in_path, compute_info(shape), nullptr);
        struct Row {
            std::string name;
            SimplifyStats stats;
            DistanceReport flat, pn;
        };
        std::vector<Row> rows;
        MeasureOptions mo;
        mo.samples = 300000;
        struct Variant {
            std::string name;
            Metric metric;
            BaseNormals normals;
            double crease;
        };
        const Variant variants[] = {{"qem", Metric::QEM, BaseNormals::Auto, 0.0},
                                    {"pn-paper", Metric::PN, BaseNormals::Carried, 0.0},
                                    {"pn-best", Metric::PN, BaseNormals::Auto, 40.0}};
        for (const Variant& v : variants) {
            SimplifyOptions o;
            o.metric = v.metric;
            o.base_normals = v.normals;
            o.target_faces = *faces;
            o.crease_angle_deg = v.crease;
            if (v.normals == BaseNormals::Carried) use_paper_lambda_mix(o);  // the paper's method: its λ mix too
            const SimplifyResult r = simplify(shape, o);
            const std::string base = (fs::path(*dir) / ("dome_cylinder_" + v.name + ".ply")).string();
            const std::string tess = (fs::path(*dir) / ("dome_cylinder_" + v.name + "_pn4.ply")).string();
            const TriangleMesh t = tessellate(r.mesh, 4, 0, 0.0);  // a pn base's creases are its split vertices
            write_mesh(base, r.mesh);
            write_mesh(tess, t);
            rows.push_back({v.name, r.stats, measure_distance(shape, r.mesh, mo), measure_distance(shape, t, mo)});
            fmt::print("\n{}: base -> {} ({} faces), PN tessellation N = 4 -> {} ({} faces)\n", v.name, base, r.mesh.num_faces(),
                       tess, t.num_faces());
        }
        const double d = rows[0].flat.diagonal;
        fmt::print("\nSide by side (error vs the input, % of its bounding-box diagonal {:.4g}; Metro-style, {} samples per direction):\n",
                   d, mo.samples);
        fmt::print("{:<9} {:>6} {:>6} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "variant", "faces", "verts", "time s",
                   "flat max", "flat mean", "flat rms", "PN4 max", "PN4 mean", "PN4 rms");
        for (const Row& r : rows) {
            const double t = r.stats.time_setup + r.stats.time_curvature + r.stats.time_queue + r.stats.time_collapse + r.stats.time_output;
            fmt::print("{:<9} {:>6} {:>6} {:>7.3f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f}\n", r.name,
                       r.stats.output_faces, r.stats.output_vertices, t, 100 * r.flat.max / d, 100 * r.flat.mean / d,
                       100 * r.flat.rms / d, 100 * r.pn.max / d, 100 * r.pn.mean / d, 100 * r.pn.rms / d);
        }
        fmt::print("\nqem: Garland-Heckbert QEM. pn-paper: the paper's PN metric with its carried normals, plain PN triangles.\n"
                   "pn-best: the PN metric with its normalized lambda mix, base normals and positions fitted to the\n"
                   "input (the defaults), and creases at 40 degrees kept, made straight and stored as split\n"
                   "vertices (SPEC section 7; verts counts the copies). A PN base is meant to be used through\n"
                   "its PN surface (PN4 columns).\n");
        return 0;
    };
}

}  // namespace pnsimp::cli
