// libFuzzer target for tile files and their results (collapse/tile_files.h), which cross from
// one process to another: a tile decoded from the bytes is written as a file, then edited by the
// rest of the bytes, parsed and, if it parses, run; its result is written, edited alike and
// parsed. A parse either succeeds or throws Error(Parse); an unedited file always parses; a run
// ends in a valid result.
//
// Layout: [flags][nv] then nv × 3 signed bytes (coordinates), [nf] then nf × 3 bytes (indices
// modulo nv; a face that repeats a vertex is skipped), then edits of 3 bytes each (offset high,
// offset low, value) to the end, each overwriting one byte at offset modulo the file's size; a
// last edit of 1 or 2 bytes truncates the file by that many bytes instead. Flags: bit 0 the PN
// metric, bits 1–7 which vertices are frozen (vertex i if bit 1 + i % 7 is set).
#include <cstdint>
#include <string>
#include <vector>

#include "check_mesh.h"
#include "collapse/tile_files.h"
#include "pnsimp/errors.h"

namespace {

// Applies the edits; false if there were none.
bool edit(std::string& bytes, const std::uint8_t* e, std::size_t n) {
    if (n == 0 || bytes.empty()) return false;
    for (; n >= 3; e += 3, n -= 3) bytes[(std::size_t(e[0]) << 8 | e[1]) % bytes.size()] = char(e[2]);
    if (n > 0) bytes.resize(bytes.size() - std::min(bytes.size(), n));
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace pnsimp;
    if (size < 3) return 0;
    const std::uint8_t flags = data[0];
    const std::size_t nv = std::size_t(data[1] % 48) + 3;
    std::size_t at = 2;
    if (size < at + 3 * nv + 1) return 0;
    Tile tile;
    for (std::size_t i = 0; i < nv; ++i, at += 3) {
        tile.mesh.positions.push_back({double(std::int8_t(data[at])), double(std::int8_t(data[at + 1])), double(std::int8_t(data[at + 2])) / 4});
        tile.vertex.push_back(std::uint32_t(2 * i + 1));
        tile.frozen.push_back(char((flags >> (1 + i % 7)) & 1));
    }
    const std::size_t nf = data[at++] % 96;
    for (std::size_t f = 0; f < nf && at + 3 <= size; ++f, at += 3) {
        const Triangle t{std::uint32_t(data[at] % nv), std::uint32_t(data[at + 1] % nv), std::uint32_t(data[at + 2] % nv)};
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
        tile.mesh.triangles.push_back(t);
        tile.face.push_back(std::uint32_t(3 * f));
        tile.band += int(tile.frozen[t[0]] != 0) + int(tile.frozen[t[1]] != 0) + int(tile.frozen[t[2]] != 0) >= 2;
    }
    if (tile.mesh.triangles.empty()) return 0;
    tile.normals = angle_weighted_normals(tile.mesh);
    TileSettings settings;
    settings.pn = flags & 1;
    settings.face_target = tile.band + 2;
    const TileKey key{0x1234, 7};
    std::string bytes = tile_bytes(tile, settings, key);
    const bool edited = edit(bytes, data + at, size - at);
    TileFile file;
    try {
        file = parse_tile(bytes, "tile");
    } catch (const Error& e) {
        fuzz::require(edited && e.kind() == ErrorKind::Parse);
        return 0;
    }
    TileResult result;
    try {
        result = run_tile(file.tile, file.settings);
    } catch (const Error&) {  // an edited tile may be an invalid mesh
        fuzz::require(edited);
        return 0;
    }
    fuzz::require(result.tri.size() <= file.tile.mesh.triangles.size());
    std::string out = result_bytes(result, file.key);
    edit(out, data + at, size - at);
    try {
        const TileResult back = parse_result(out, "result", file.key, 2 * nv + 1 + 512, 3 * 96 + 1 + 512);
        fuzz::require(edited || back.vertex == result.vertex);
    } catch (const Error& e) {
        fuzz::require(edited && e.kind() == ErrorKind::Parse);
    }
    return 0;
}
