// pnsimp info: what a mesh file holds.
#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/simplify.h"

namespace pnsimp::cli {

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
        j["attributes"] = r->attributes;
        j["scene"] = r->scene.empty() ? nlohmann::json(nullptr) : nlohmann::json(r->scene);
        j["not_kept"] = r->dropped;
    }
    return j;
}

}  // namespace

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
    if (r) fmt::print("  attributes           {}\n", r->attributes);
    if (r && !r->scene.empty()) fmt::print("  scene                {}\n", r->scene);
    if (r)
        for (const std::string& d : r->dropped) fmt::print("  not kept             {}\n", d);
}

Command add_info(CLI::App& app, bool /*all*/) {
    auto* cmd = app.add_subcommand("info", "Print size, bounding box, topology and defects of a mesh file");
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    cmd->add_option("FILE", *path, "Mesh file (.obj .off .ply .stl .gltf .glb, optionally .gz)")->required();
    cmd->add_flag("--json", *json, "Print one JSON object instead of text");
    return [=] {
        const ReadResult r = read_mesh(*path);
        const MeshInfo info = compute_info(r.mesh);
        TriangleMesh copy;  // what simplify would repair: the geometry, its attributes kept aside
        copy.positions = r.mesh.positions;
        copy.triangles = r.mesh.triangles;
        const std::string repair_summary = repair(copy).summary();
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

}  // namespace pnsimp::cli
