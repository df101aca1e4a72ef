// libFuzzer target for one reader: the bytes are a file of format PNSIMP_FUZZ_FORMAT (obj, ply,
// off, stl, gltf — a GLB when the bytes start with its magic — or gz, where the first byte picks
// the format inside the gzip stream). A reader must return a valid mesh or throw pnsimp::Error.
// OBJ, PLY, STL and their .gz are also streamed from a file, a reader of their own: it must give
// the same mesh as the bytes in memory, or throw as they do.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

#include "check_mesh.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string_view bytes(reinterpret_cast<const char*>(data), size);
    std::string name = "fuzz." PNSIMP_FUZZ_FORMAT;
    const std::string_view format = PNSIMP_FUZZ_FORMAT;
    if (format == "gltf" && bytes.substr(0, 4) == "glTF") name = "fuzz.glb";
    if (format == "gz") {
        if (bytes.empty()) return 0;
        static const char* inner[] = {"fuzz.obj.gz", "fuzz.off.gz", "fuzz.ply.gz", "fuzz.stl.gz"};
        name = inner[std::uint8_t(bytes[0]) % 4];
        bytes.remove_prefix(1);
    }
    std::optional<pnsimp::ReadResult> from_memory;
    try {
        from_memory = pnsimp::read_mesh_from_memory(bytes, name);
        pnsimp::fuzz::check_mesh(from_memory->mesh, false);
        pnsimp::fuzz::require(!from_memory->mesh.triangles.empty());
    } catch (const pnsimp::Error&) {
    }
    const bool streamed = name.find(".obj") != std::string::npos || name.find(".ply") != std::string::npos ||
                          name.find(".stl") != std::string::npos;
    if (!streamed) return 0;
    // In a folder of this process's own: the name decides the format, and an OBJ's mtllib lines
    // resolve from it.
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() / ("pnsimp-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    const std::string path = (dir / name).string();
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
    std::optional<pnsimp::ReadResult> from_file;
    try {
        from_file = pnsimp::read_mesh(path);
    } catch (const pnsimp::Error&) {
    }
    pnsimp::fuzz::require(from_memory.has_value() == from_file.has_value());
    if (from_file) {
        const pnsimp::TriangleMesh &a = from_memory->mesh, &b = from_file->mesh;
        pnsimp::fuzz::require(a.positions == b.positions && a.normals == b.normals && a.uvs == b.uvs &&
                              a.colors == b.colors && a.triangles == b.triangles && a.face_materials == b.face_materials);
    }
    return 0;
}
