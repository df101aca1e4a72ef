// libFuzzer target for one reader: the bytes are a file of format PNSIMP_FUZZ_FORMAT (obj, ply,
// off, stl, gltf — a GLB when the bytes start with its magic — or gz, where the first byte picks
// the format inside the gzip stream). A reader must return a valid mesh or throw pnsimp::Error.
#include <cstdint>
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
    try {
        const pnsimp::ReadResult r = pnsimp::read_mesh_from_memory(bytes, name);
        pnsimp::fuzz::check_mesh(r.mesh, false);
        pnsimp::fuzz::require(!r.mesh.triangles.empty());
    } catch (const pnsimp::Error&) {
    }
    return 0;
}
