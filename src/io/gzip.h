// gzip (zlib) for the readers and writers: whole byte strings in memory, and a .gz file read as a
// stream of its inflated bytes (internal).
#pragma once
#include <zlib.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <streambuf>
#include <string>

namespace pnsimp::io {

/// Largest inflated size a whole-file read accepts: a guard against gzip bombs, since those bytes
/// are held in memory (documented in the README).
inline constexpr std::size_t kMaxInflatedInMemory = std::size_t(8) << 30;
/// Largest inflated size a streamed read accepts. Nothing is held, so only time is at stake; a
/// 256 GiB text would take some 20 minutes to inflate alone.
inline constexpr std::size_t kMaxInflatedStreamed = std::size_t(256) << 30;

/// The inflated bytes of the gzip data `data` (concatenated members followed, other bytes after a
/// member ignored, as gzread does), with `progress` asked at 0 between slabs. Throws Error(Parse)
/// naming `path` for data that is not gzip, corrupt or truncated, or more than
/// kMaxInflatedInMemory.
std::string gunzip(const std::string& data, const std::string& path, const std::function<bool(double)>& progress = {});

/// `data` as one gzip member (level 6), with `progress` asked at 1 between slabs.
std::string gzip(const std::string& data, const std::function<bool(double)>& progress = {});

/// The inflated bytes of a .gz file as a stream buffer (for an std::istream), through zlib's
/// gzread a slab at a time, so the file is never held whole. Corrupt or truncated data throws
/// Error(Parse) naming the path from the read that meets it (give the istream
/// exceptions(badbit) to see it rather than an end of file).
class GzipFileBuffer : public std::streambuf {
public:
    /// Throws Error(Io) naming `path` if it cannot be opened, Error(Parse) if it is not gzip.
    explicit GzipFileBuffer(const std::string& path);
    ~GzipFileBuffer() override;
    GzipFileBuffer(const GzipFileBuffer&) = delete;
    GzipFileBuffer& operator=(const GzipFileBuffer&) = delete;

    /// The whole inflated size, found by inflating the rest of the file into a scratch slab and
    /// then coming back to where the stream was (zlib seeks by inflating again from the start,
    /// so call it near the start). Readers need the size before they allocate, to refuse a
    /// header that claims more than the file holds. It checks the whole stream on the way:
    /// corrupt data throws here, before any parsing. `progress` is asked before each slab with
    /// half the share of the compressed file read so far (the reading after it has the other half).
    std::size_t inflated_size(const std::function<bool(double)>& progress);

protected:
    int_type underflow() override;

private:
    // The next slab of inflated bytes into `to` (0 at the end); throws on a zlib error.
    std::size_t read_slab(char* to, std::size_t n);

    gzFile file_ = nullptr;
    std::string path_;
    double compressed_bytes_ = 1;  // the file's size, for the first pass's progress
    // Not cleared first: a small file touches only the pages it fills.
    std::unique_ptr<char[]> slab_;
};

}  // namespace pnsimp::io
