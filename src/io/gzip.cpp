// gzip through zlib: whole byte strings, and .gz files as streams (io/gzip.h).
#include "io/gzip.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "pnsimp/errors.h"
#include "util/huge_page_allocator.h"
#include "util/progress_check.h"
#include "util/whole_file.h"  // kIoSlab, kStreamSlab

namespace pnsimp::io {

std::string gunzip(const std::string& data, const std::string& path, const std::function<bool(double)>& progress) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 16) != Z_OK) throw Error(ErrorKind::Io, path + ": zlib init failed");
    std::string out;
    // Reserved, and grown a slab at a time (each with a cancel point) rather than cleared whole.
    reserve_on_huge_pages(out, std::max<std::size_t>(data.size() * 4, 1 << 16));
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    zs.avail_in = uInt(data.size());
    int rc = Z_OK;
    std::size_t produced = 0;
    while (rc != Z_STREAM_END) {
        if (produced == out.size()) {
            if (out.size() >= kMaxInflatedInMemory) {
                inflateEnd(&zs);
                throw Error(ErrorKind::Parse, path + ": decompresses to more than 8 GiB; refused");
            }
            // Up to what was reserved first, then doubling, at most a slab at a time: a small
            // file never clears a whole slab it does not fill.
            const std::size_t grown = std::max({out.capacity(), 2 * out.size(), std::size_t(1) << 16});
            out.resize(std::min({grown, out.size() + kIoSlab, kMaxInflatedInMemory}));
        }
        zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
        zs.avail_out = uInt(std::min<std::size_t>(out.size() - produced, kIoSlab));
        const uInt before = zs.avail_out;
        try {
            report_progress(progress, 0, "reading");
        } catch (...) {
            inflateEnd(&zs);
            throw;
        }
        rc = inflate(&zs, Z_NO_FLUSH);
        produced += before - zs.avail_out;
        if (rc == Z_STREAM_END) {
            // Concatenated gzip members go on; other bytes after a member are ignored, as gzread
            // (and gzip) ignore them, so that a file reads the same streamed and from memory.
            if (zs.avail_in >= 2 && zs.next_in[0] == 0x1f && zs.next_in[1] == 0x8b) {
                inflateReset(&zs);
                rc = Z_OK;
            }
            continue;
        }
        if (rc == Z_BUF_ERROR && zs.avail_in == 0) {
            inflateEnd(&zs);
            throw Error(ErrorKind::Parse, path + ": gzip stream is truncated");
        }
        if (rc != Z_OK && rc != Z_BUF_ERROR) {
            const std::string msg = zs.msg ? zs.msg : "corrupt data";
            inflateEnd(&zs);
            throw Error(ErrorKind::Parse, path + ": gzip: " + msg);
        }
    }
    inflateEnd(&zs);
    out.resize(produced);
    return out;
}

// The input goes in in slabs (deflate's output is the same however its input is cut), each with a
// cancel point; the output buffer holds the whole of deflateBound, so no call runs out of room.
std::string gzip(const std::string& data, const std::function<bool(double)>& progress) {
    z_stream zs{};
    deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    std::string out;
    out.resize(deflateBound(&zs, uLong(data.size())) + 64);
    zs.next_out = reinterpret_cast<Bytef*>(out.data());
    zs.avail_out = uInt(out.size());
    const std::size_t slab = kIoSlab / 8;  // deflate is about 8 times slower than a copy
    for (std::size_t done = 0;;) {
        try {
            report_progress(progress, 1, "writing");
        } catch (...) {
            deflateEnd(&zs);
            throw;
        }
        const std::size_t n = std::min(slab, data.size() - done);
        zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + done));
        zs.avail_in = uInt(n);
        done += n;
        const bool last = done == data.size();
        deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
        if (last) break;
    }
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

GzipFileBuffer::GzipFileBuffer(const std::string& path) : path_(path), slab_(new char[kStreamSlab]) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error(ErrorKind::Io, path + ": is a directory, not a file");
    file_ = gzopen(path.c_str(), "rb");
    if (!file_) throw Error(ErrorKind::Io, path + ": cannot open for reading (" + std::strerror(errno) + ")");
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (!ec) compressed_bytes_ = std::max(1.0, double(bytes));
    gzbuffer(file_, unsigned(kStreamSlab));
    // gzread would pass bytes without a gzip header through as they are; a .gz must have one.
    if (gzdirect(file_)) {
        gzclose(file_);
        throw Error(ErrorKind::Parse, path + ": not gzip data (no gzip header)");
    }
    setg(slab_.get(), slab_.get(), slab_.get());
}

GzipFileBuffer::~GzipFileBuffer() { gzclose(file_); }

std::size_t GzipFileBuffer::read_slab(char* to, std::size_t n) {
    const int got = gzread(file_, to, unsigned(n));
    int err = Z_OK;
    const char* msg = gzerror(file_, &err);
    // A file cut short reads as an early end with Z_BUF_ERROR set, not as a failed read.
    if (err == Z_BUF_ERROR) throw Error(ErrorKind::Parse, path_ + ": gzip stream is truncated");
    if (err == Z_ERRNO) throw Error(ErrorKind::Io, path_ + ": read failed (" + std::strerror(errno) + ")");
    if (err != Z_OK || got < 0) {
        std::string what = msg && *msg ? msg : "corrupt data";
        if (what.rfind(path_ + ": ", 0) == 0) what.erase(0, path_.size() + 2);  // zlib names the path first
        throw Error(ErrorKind::Parse, path_ + ": gzip: " + what);
    }
    return std::size_t(got);
}

GzipFileBuffer::int_type GzipFileBuffer::underflow() {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const std::size_t n = read_slab(slab_.get(), kStreamSlab);
    if (n == 0) return traits_type::eof();
    setg(slab_.get(), slab_.get(), slab_.get() + n);
    return traits_type::to_int_type(*gptr());
}

std::size_t GzipFileBuffer::inflated_size(const std::function<bool(double)>& progress) {
    const z_off64_t at = gztell64(file_);  // the inflated offset just past the slab held
    const std::unique_ptr<char[]> scratch(new char[kStreamSlab]);
    std::size_t total = std::size_t(at);
    for (;;) {
        // (About 5 ms of inflating a slab between the questions.)
        report_progress(progress, 0.5 * std::min(1.0, double(gzoffset64(file_)) / compressed_bytes_), "reading");
        const std::size_t n = read_slab(scratch.get(), kStreamSlab);
        if (n == 0) break;
        total += n;
        if (total > kMaxInflatedStreamed) throw Error(ErrorKind::Parse, path_ + ": decompresses to more than 256 GiB; refused");
    }
    if (gzseek64(file_, at, SEEK_SET) != at) throw Error(ErrorKind::Io, path_ + ": cannot go back in the gzip stream");
    return total;
}

}  // namespace pnsimp::io
