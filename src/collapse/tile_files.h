// Tiles and their results as files, for a TileRunner (internal; pnsimp/tile_runner.h,
// docs/method.md#tiles-in-other-processes). A file holds raw arrays (in this machine's byte order, checked) behind a magic
// line, a format version and the run's key; a reader checks every size and index before it
// uses one, so a truncated, foreign or stale file is an Error(Parse) naming it, never a crash.
#pragma once
#include <cstdint>
#include <string>

#include "collapse/tile.h"

namespace pnsimp {

/// Which run and which of its tiles a file belongs to: a result is accepted only for the tile
/// file it was made from.
struct TileKey {
    std::uint64_t run = 0;
    std::uint32_t index = 0;
};

/// A new folder for one run's tile files inside `parent` (which must exist), with a random key
/// for the run; removed with everything in it when this goes. Throws Error(Io).
class TileFolder {
public:
    explicit TileFolder(const std::string& parent);
    ~TileFolder();
    TileFolder(const TileFolder&) = delete;
    TileFolder& operator=(const TileFolder&) = delete;
    /// "<folder>/tile-<index><suffix>".
    std::string path(std::size_t index, const char* suffix) const;
    std::uint64_t key() const { return key_; }

private:
    std::string path_;
    std::uint64_t key_ = 0;
};

/// A tile file's bytes, and the file (written whole or not at all).
std::string tile_bytes(const Tile& tile, const TileSettings& settings, TileKey key);
void write_tile_file(const std::string& path, const Tile& tile, const TileSettings& settings, TileKey key);

/// The tile, its settings and its key, checked; `name` is the file's, for the errors.
struct TileFile {
    Tile tile;
    TileSettings settings;
    TileKey key;
};
TileFile parse_tile(std::string bytes, const std::string& name);
TileFile read_tile_file(const std::string& path);

std::string result_bytes(const TileResult& result, TileKey key);
void write_result_file(const std::string& path, const TileResult& result, TileKey key);

/// The result of tile `key`, checked against the input it came from (its indices within
/// `input_vertices` and `input_faces`, its faces' corners among its own vertices).
TileResult parse_result(std::string bytes, const std::string& name, TileKey key, std::size_t input_vertices, std::size_t input_faces);
TileResult read_result_file(const std::string& path, TileKey key, std::size_t input_vertices, std::size_t input_faces);

}  // namespace pnsimp
