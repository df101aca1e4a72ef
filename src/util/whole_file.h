// Files as whole byte strings: read at once, written whole or not at all (internal; the CLI's
// interrupt handler uses the temporary files' prefix).
#pragma once
#include <cstddef>
#include <fstream>
#include <functional>
#include <string>

namespace pnsimp {

/// Long reads, writes and (de)compressions go in slabs of this size with a cancel point between
/// them: about 0.1 s each on this project's machine.
inline constexpr std::size_t kIoSlab = std::size_t(32) << 20;
/// Files read as a stream (binary PLY, OBJ) are read this much at a time.
inline constexpr std::size_t kStreamSlab = std::size_t(1) << 20;

/// The file at `path` opened for reading, and its size in bytes. Throws Error(Io) naming the path
/// (a folder, a file that cannot be opened).
std::ifstream open_for_reading(const std::string& path, std::size_t& size);

/// The bytes of the file at `path`, read a slab at a time on huge pages, with `progress` (at 0)
/// asked between slabs. Throws Error(Io) naming the path.
std::string read_whole_file(const std::string& path, const std::function<bool(double)>& progress = {});

/// Writes bytes to `path` through a temporary file in the same folder and a rename, so that a
/// failure never leaves a partial file nor touches an existing one. Every writer uses it.
/// `progress`, if set, is called with 1 between slabs of 32 MiB: a cancel point (what it throws
/// removes the temporary file). Throws Error(Io) naming the path.
void write_file_atomically(const std::string& path, const std::string& bytes, const std::function<bool(double)>& progress = {});

/// Every temporary file this process makes for `path` starts with this (same folder, hidden,
/// with the process id): an interrupted program removes them by this prefix.
std::string temporary_path_prefix(const std::string& path);

}  // namespace pnsimp
