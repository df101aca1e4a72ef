// pnsimp view: one self-contained HTML page that draws the input, its bases and their PN
// surfaces with WebGL2 (viewer/viewer.js evaluates the patches on the GPU from the PN export).
#include <fmt/core.h>

#include <algorithm>
#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "util/whole_file.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "viewer_page.h"

namespace pnsimp::cli {
namespace {

// Binary data in the page's JSON: base64 (Boost.Serialization's iterators), padded to a multiple
// of 4 characters as atob() expects.
std::string base64(const void* data, std::size_t size) {
    using namespace boost::archive::iterators;
    using Encoder = base64_from_binary<transform_width<const char*, 6, 8>>;
    const char* p = static_cast<const char*>(data);
    std::string out(Encoder(p), Encoder(p + size));
    out.append((3 - size % 3) % 3, '=');
    return out;
}
template <class T>
std::string base64(const std::vector<T>& v) {
    return base64(v.data(), v.size() * sizeof(T));
}

// The looks of a mesh's materials as the page reads them (the images base64).
nlohmann::json looks_json(const std::vector<MaterialLook>& looks) {
    nlohmann::json out = nlohmann::json::array();
    for (const MaterialLook& m : looks) {
        nlohmann::json l = {{"name", m.name}, {"color", m.color}};
        if (!m.image.empty()) l["image"] = base64(m.image.data(), m.image.size()), l["mime"] = m.mime_type;
        out.push_back(l);
    }
    return out;
}

// The viewer's files, as cmake/embed_text.cmake embedded them (UTF-8 bytes, zero-terminated).
std::string embedded(const unsigned char* text) { return reinterpret_cast<const char*>(text); }

std::string replaced(std::string text, const std::string& key, const std::string& value) {
    const std::size_t at = text.find(key);
    if (at == std::string::npos) throw Error(ErrorKind::InvalidArgument, "view: the page template has no " + key);
    return text.replace(at, key.size(), value);
}

// The bases a `pnsimp lod` manifest lists: each level's file as written (relative to where lod
// ran), else beside the manifest.
std::vector<std::string> manifest_levels(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(ErrorKind::Io, path + ": cannot open the LOD manifest");
    nlohmann::json m;
    try {
        m = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw Error(ErrorKind::Parse, path + ": not a JSON manifest (" + e.what() + ")");
    }
    if (!m.contains("levels") || !m["levels"].is_array())
        throw Error(ErrorKind::Parse, path + ": not a pnsimp lod manifest (no \"levels\" array)");
    std::vector<std::string> files;
    for (const auto& level : m["levels"]) {
        if (!level.contains("file") || !level["file"].is_string()) throw Error(ErrorKind::Parse, path + ": a level without a \"file\"");
        const std::filesystem::path f = level["file"].get<std::string>();
        const std::filesystem::path beside = std::filesystem::path(path).parent_path() / f.filename();
        files.push_back(std::filesystem::exists(f) ? f.string() : beside.string());
    }
    return files;
}

}  // namespace

std::size_t write_view_page(const ViewBase& in, const std::vector<ViewBase>& bases, const std::string& path,
                            double crease_angle_deg, int heat_factor, int threads) {
    const TriangleMesh& input = *in.mesh;
    if (input.num_faces() == 0) throw Error(ErrorKind::InvalidMesh, in.name + ": no faces to draw");
    nlohmann::json data;
    {
        std::vector<float> p;
        p.reserve(3 * input.num_vertices());
        for (const Vec3& v : input.positions) p.insert(p.end(), {float(v.x), float(v.y), float(v.z)});
        std::vector<std::uint32_t> t;
        t.reserve(3 * input.num_faces());
        for (const Triangle& f : input.triangles) t.insert(t.end(), f.begin(), f.end());
        data["input"] = {{"name", in.name}, {"positions", base64(p)}, {"indices", base64(t)}, {"materials", looks_json(in.looks)}};
        if (!input.uvs.empty()) {
            std::vector<float> uv;
            for (const Vec2& x : input.uvs) uv.insert(uv.end(), {float(x[0]), float(x[1])});
            data["input"]["uvs"] = base64(uv);
        }
        if (!input.colors.empty()) {
            std::vector<float> c;
            for (const Rgba& x : input.colors) c.insert(c.end(), x.begin(), x.end());
            data["input"]["colors"] = base64(c);
        }
        if (!input.face_materials.empty()) data["input"]["face_materials"] = base64(input.face_materials);
    }
    data["bases"] = nlohmann::json::array();
    for (const ViewBase& b : bases) {
        PNExportOptions x;
        x.crease_angle_deg = crease_angle_deg;
        const std::string pn = pn_export_bytes(*b.mesh, x);
        // The heat map: how far each input vertex is from this base's PN surface.
        const TriangleMesh tess = tessellate(*b.mesh, heat_factor, threads, crease_angle_deg);
        const std::vector<double> d = vertex_distances(input, SurfaceIndex(tess), threads);
        const std::vector<float> heat(d.begin(), d.end());
        data["bases"].push_back({{"name", b.name},
                                 {"pn", base64(pn.data(), pn.size())},
                                 {"materials", looks_json(b.looks)},
                                 {"heat", base64(heat)},
                                 {"heat_max", d.empty() ? 0.0 : *std::max_element(d.begin(), d.end())}});
    }
    // Inside <script>, "</" would end the element: only strings (names) can hold '<'.
    std::string json = data.dump();
    for (std::size_t at = 0; (at = json.find('<', at)) != std::string::npos;) json.replace(at, 1, "\\u003c");
    const std::string page = replaced(replaced(embedded(kViewerHtml), "@PNSIMP_VIEWER_JS@", embedded(kViewerJs)), "@PNSIMP_DATA@", json);
    write_file_atomically(path, page);
    return page.size();
}

Command add_view(CLI::App& app, bool all) {
    auto* cmd = app.add_subcommand("view", "Write a self-contained web page that draws a mesh, its bases and their PN surfaces");
    struct Opts {
        std::string in, out, lod;
        std::vector<std::string> bases;
        double crease = 0;
        int heat_factor = 4, threads = 0;
        bool quiet = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "The input mesh")->required();
    cmd->add_option("BASE", o->bases, "Base meshes (pnsimp simplify outputs: their normals define their PN surfaces)");
    cmd->add_option("-o,--output", o->out, "The page (.html), which opens from disk with no server")->required();
    cmd->add_option("--lod", o->lod, "A pnsimp lod manifest (PREFIX.json): its levels as the bases");
    cmd->add_option("--crease-angle", o->crease, "The crease rule of the bases' tessellation, as tessellate's (0 = off)")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--heat-factor", o->heat_factor,
                    "The heat map: each input vertex's distance to the PN surface tessellated at this N")
        ->check(CLI::Range(1, 64))
        ->capture_default_str()
        ->group(research_group(all));
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores")->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
    return [=] {
        const std::string ext = std::filesystem::path(o->out).extension().string();
        if (ext != ".html" && ext != ".htm") throw Error(ErrorKind::InvalidArgument, o->out + ": view writes an HTML page (use a .html name)");
        std::vector<std::string> bases = o->bases;
        if (!o->lod.empty())
            for (const std::string& f : manifest_levels(o->lod)) bases.push_back(f);
        std::vector<std::string> inputs = bases;
        inputs.push_back(o->in);
        if (!o->lod.empty()) inputs.push_back(o->lod);
        require_outputs(inputs, {o->out});
        // Read as one mesh each, the scene's transforms applied: what the page draws. What it
        // cannot draw of a file (TANGENT, skins, ...) is named; the materials' looks are read.
        const auto read = [&](const std::string& path) {
            ReadResult r = read_mesh(path);
            if (!o->quiet)
                for (const std::string& d : r.report.dropped)
                    if (d.find("material definitions") == std::string::npos && d.find("the scene's") == std::string::npos)
                        fmt::print(stderr, "warning: {}: not drawn: {}\n", path, d);
            return r;
        };
        const auto looks_of = [&](const std::string& path, const TriangleMesh& mesh) {
            MaterialLooks looks = read_material_looks(path, mesh);
            if (!o->quiet)
                for (const std::string& p : looks.problems) fmt::print(stderr, "warning: {}: not drawn: {}\n", path, p);
            return std::move(looks.looks);
        };
        const ReadResult input = read(o->in);
        std::vector<TriangleMesh> meshes;
        meshes.reserve(bases.size());
        for (const std::string& path : bases) {
            ReadResult r = read(path);
            if (!r.mesh.has_normals()) {
                if (!o->quiet)
                    fmt::print(stderr, "warning: {}: no per-vertex normals: its PN surface is drawn with angle-weighted normals\n", path);
                r.mesh.normals = angle_weighted_normals(r.mesh);
            }
            meshes.push_back(std::move(r.mesh));
        }
        std::vector<ViewBase> named;
        for (std::size_t i = 0; i < bases.size(); ++i)
            named.push_back({std::filesystem::path(bases[i]).filename().string(), &meshes[i], looks_of(bases[i], meshes[i])});
        const TriangleMesh& A = input.mesh;
        const ViewBase in{std::filesystem::path(o->in).filename().string(), &A, looks_of(o->in, A)};
        const std::size_t bytes = write_view_page(in, named, o->out, o->crease, o->heat_factor, o->threads);
        if (!o->quiet)
            fmt::print("{}: the input ({} faces) and {} base{} in {:.1f} MB; open it in a browser with WebGL2\n", o->out,
                       A.num_faces(), bases.size(), bases.size() == 1 ? "" : "s", double(bytes) / 1e6);
        return 0;
    };
}

}  // namespace pnsimp::cli
