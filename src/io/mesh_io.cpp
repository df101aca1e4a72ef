// read_mesh / write_mesh: extension dispatch, gzip (zlib), and atomic writes.
#include <algorithm>
#include <cmath>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <optional>

#include "io/formats.h"
#include "io/gzip.h"
#include "util/whole_file.h"
#include "util/huge_page_allocator.h"
#include "util/progress_check.h"
#include "pnsimp/errors.h"

namespace pnsimp {
namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Strips ".gz"; returns the inner extension (".obj", ...).
std::string inner_extension(const std::string& path, bool& compressed) {
    std::string name = lower(fs::path(path).filename().string());
    compressed = ends_with(name, ".gz");
    if (compressed) name.resize(name.size() - 3);
    const auto dot = name.rfind('.');
    return dot == std::string::npos ? std::string() : name.substr(dot);
}

}  // namespace

namespace {

// The extension read_mesh dispatches on (".obj", ...), with `compressed` set for a ".gz" suffix.
std::string known_extension(const std::string& name, bool& compressed) {
    const std::string ext = inner_extension(name, compressed);
    static const char* known[] = {".obj", ".off", ".ply", ".stl", ".gltf", ".glb"};
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return ext == k; }) == std::end(known))
        throw Error(ErrorKind::Unsupported,
                    name + ": unknown mesh format '" + ext + "' (known: .obj .off .ply .stl .gltf .glb, each optionally .gz)");
    return ext;
}

// What every reader's result goes through: a mesh with faces, valid, its report filled in.
ReadResult finished(ReadResult r, const std::string& name, bool compressed) {
    r.report.compressed = compressed;
    if (r.mesh.triangles.empty()) throw Error(ErrorKind::InvalidMesh, name + ": the file contains no faces");
    validate(r.mesh, name);
    r.report.file_normals = r.mesh.has_normals();
    r.report.attributes = describe_attributes(r.mesh);
    return r;
}

ReadResult parse(std::string data, const std::string& name, const std::string& ext, bool compressed,
                 const io::ReadProgress& progress) {
    if (compressed) data = io::gunzip(data, name, progress);
    report_progress(progress, 0, "reading");
    ReadResult r;
    const std::string dir = fs::absolute(fs::path(name)).parent_path().string();
    if (ext == ".obj") r = io::read_obj(data, name, dir, progress);
    else if (ext == ".off") r = io::read_off(data, name, progress);
    else if (ext == ".ply") r = io::read_ply(data, name, progress);
    else if (ext == ".stl") r = io::read_stl(data, name, progress);
    else r = io::read_gltf(data, name, dir, ext == ".glb");
    return finished(std::move(r), name, compressed);
}

}  // namespace

namespace io {

std::string read_file_contents(const std::string& path, std::string& extension) {
    bool compressed = false;
    extension = known_extension(path, compressed);
    std::string data = read_whole_file(path);
    return compressed ? io::gunzip(data, path) : data;
}

}  // namespace io

namespace {

// The formats large scans come in are streamed, not held whole beside the mesh, and so are their
// .gz: the readers take the plain file, or the .gz's inflated bytes, as one stream, with its
// length. A .gz's length takes a pass over its inflated bytes (the readers refuse a header that
// claims more than the file holds before they allocate), which reports the first half of the
// progress; the reading reports the second. nullopt: a file the streamed readers leave to a
// whole read (ASCII PLY or STL, or what does not parse as their binary header).
std::optional<ReadResult> read_streamed(const std::string& path, const std::string& ext, bool compressed,
                                        const io::ReadProgress& progress) {
    std::ifstream file;
    std::optional<io::GzipFileBuffer> inflated;
    std::optional<std::istream> inflated_bytes;
    std::size_t file_bytes = 0;
    std::function<std::size_t()> size = [&] { return file_bytes; };
    io::ReadProgress reading = progress;
    if (compressed) {
        inflated.emplace(path);
        inflated_bytes.emplace(&*inflated);
        inflated_bytes->exceptions(std::ios::badbit);  // the buffer's Error, not an early end of file
        size = [&] { return inflated->inflated_size(progress); };
        if (progress) reading = [&progress](double f) { return progress(0.5 + 0.5 * f); };
    } else {
        file = open_for_reading(path, file_bytes);
    }
    std::istream& in = compressed ? *inflated_bytes : file;
    std::optional<ReadResult> r;
    if (ext == ".obj") r = io::read_obj_stream(in, size(), path, fs::absolute(fs::path(path)).parent_path().string(), reading);
    else if (ext == ".ply") r = io::read_binary_ply_stream(in, size, path, reading);
    else r = io::read_binary_stl_stream(in, size, path, reading);
    if (r) *r = finished(std::move(*r), path, compressed);
    return r;
}

}  // namespace

ReadResult read_mesh(const std::string& path, const std::function<bool(double)>& progress) {
    bool compressed = false;
    const std::string ext = known_extension(path, compressed);
    if (ext == ".ply" || ext == ".obj" || ext == ".stl") {
        report_progress(progress, 0, "reading");
        if (std::optional<ReadResult> r = read_streamed(path, ext, compressed, progress)) return std::move(*r);
    }
    return parse(read_whole_file(path, progress), path, ext, compressed, progress);
}

ReadResult read_mesh_from_memory(std::string_view data, const std::string& name, const std::function<bool(double)>& progress) {
    bool compressed = false;
    const std::string ext = known_extension(name, compressed);
    return parse(std::string(data), name, ext, compressed, progress);
}

void require_mesh_format(const std::string& path) {
    bool compressed = false;
    known_extension(path, compressed);
}

WriteReport write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options) {
    bool compressed = false;
    const std::string ext = inner_extension(path, compressed);
    validate(mesh, path);
    WriteReport report;
    // What the format cannot hold is named, never dropped in silence.
    const bool obj = ext == ".obj", ply = ext == ".ply", gltf = ext == ".gltf" || ext == ".glb";
    if (mesh.has_normals() && options.write_normals && ext == ".stl")
        report.not_written.push_back("vertex normals (.stl has none; a PN base's curved surface is defined by them)");
    if (!mesh.uvs.empty() && !(obj || ply || gltf)) report.not_written.push_back("texture coordinates (" + ext + " has none)");
    if (!mesh.uvs1.empty() && !gltf) report.not_written.push_back("second texture coordinates (only glTF has them)");
    if (!mesh.colors.empty() && !(obj || ply || gltf)) report.not_written.push_back("vertex colours (" + ext + " has none)");
    if (!mesh.colors.empty() && obj) {
        if (std::any_of(mesh.colors.begin(), mesh.colors.end(), [](const Rgba& c) { return c[3] != 1.0f; }))
            report.not_written.push_back("colour alpha (OBJ's \"v x y z r g b\" has none)");
    }
    if (!mesh.face_materials.empty() && !(obj || gltf)) report.not_written.push_back("materials (" + ext + " has none)");
    if (!mesh.face_groups.empty() && !obj) report.not_written.push_back("face groups (only OBJ has them)");
    if (!mesh.materials.empty() && obj && mesh.material_libraries.empty())
        report.not_written.push_back("material definitions: the OBJ names its materials, but no .mtl was read to name");
    std::string bytes;
    if (ext == ".obj") bytes = io::write_obj(mesh, options, fs::absolute(fs::path(path)).parent_path().string());
    else if (ext == ".off") bytes = io::write_off(mesh, options);
    else if (ext == ".ply") bytes = io::write_ply(mesh, options);
    else if (ext == ".stl") bytes = io::write_stl(mesh, options);
    else if (ext == ".gltf" || ext == ".glb")
        bytes = io::write_gltf(mesh, options, ext == ".glb", fs::absolute(fs::path(path)).parent_path().string(), report.not_written);
    else
        throw Error(ErrorKind::Unsupported,
                    path + ": cannot write format '" + ext + "' (known: .obj .off .ply .stl .gltf .glb, each optionally .gz)");
    if (compressed) bytes = io::gzip(bytes, options.progress);
    write_file_atomically(path, bytes, options.progress);
    return report;
}

void write_gltf_meshes(const std::string& path, const std::vector<std::pair<std::string, const TriangleMesh*>>& meshes,
                       const WriteOptions& options) {
    bool compressed = false;
    const std::string ext = inner_extension(path, compressed);
    if (ext != ".gltf" && ext != ".glb")
        throw Error(ErrorKind::Unsupported, path + ": several meshes in one file need .gltf or .glb, not '" + ext + "'");
    for (const auto& m : meshes) validate(*m.second, path + " (" + m.first + ")");
    std::vector<std::string> not_written;  // the levels of `lod` carry what one mesh does
    std::string bytes = io::write_gltf_meshes(meshes, options, ext == ".glb", fs::absolute(fs::path(path)).parent_path().string(), not_written);
    if (compressed) bytes = io::gzip(bytes, options.progress);
    write_file_atomically(path, bytes, options.progress);
}

namespace io {

std::string number_text(double v) {
    if (v == std::floor(v) && std::abs(v) < 9e15) return std::to_string((long long)v);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

void append_number(std::string& out, double v) {
    char buf[32];
    if (v == 0) v = 0;  // no "-0"
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
}

void add_polygon(TriangleMesh& mesh, const std::uint32_t* c, std::size_t n, ReadReport& report) {
    ++report.source_faces;
    if (n > 3) ++report.polygons_split;
    for (std::size_t k = 1; k + 1 < n; ++k) mesh.triangles.push_back({c[0], c[k], c[k + 1]});
}

}  // namespace io
}  // namespace pnsimp
