// Tiles and their results as files (collapse/tile_files.h), and run_tile_file (pnsimp/tile_runner.h).
#include "collapse/tile_files.h"

#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <thread>
#include <type_traits>

#include "pnsimp/errors.h"
#include "pnsimp/tile_runner.h"
#include "util/whole_file.h"

namespace pnsimp {

namespace {

namespace fs = std::filesystem;

constexpr char kTileMagic[] = "pnsimp tile\n";
constexpr char kResultMagic[] = "pnsimp tile result\n";
// Raised whenever what a file holds changes: a worker of another version refuses the file
// instead of misreading it.
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::uint32_t kByteOrder = 0x01020304;  // read back in another order: another machine

// Appends values and arrays of trivially copyable values, each array after its length.
class Writer {
public:
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    template <class V>
    void array(const V& v) {
        using T = typename V::value_type;
        static_assert(std::is_trivially_copyable_v<T>);
        value(std::uint64_t(v.size()));
        bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    std::string bytes;
};

// Reads them back; each read checks that the bytes are there.
class Reader {
public:
    Reader(std::string bytes, std::string path) : bytes_(std::move(bytes)), path_(std::move(path)) {}
    template <class T>
    T value() {
        T v;
        take(&v, sizeof(T));
        return v;
    }
    template <class V>
    void array(V& v) {
        using T = typename V::value_type;
        const auto n = value<std::uint64_t>();
        if (n > (bytes_.size() - at_) / sizeof(T)) fail("truncated");
        v.resize(std::size_t(n));
        take(v.data(), std::size_t(n) * sizeof(T));
    }
    void magic(const char* m) {
        const std::size_t n = std::strlen(m);
        if (bytes_.compare(0, n, m) != 0) fail("not a pnsimp tile file");
        at_ = n;
        if (value<std::uint32_t>() != kByteOrder) fail("written on a machine of another byte order");
        const auto version = value<std::uint32_t>();
        if (version != kFormatVersion)
            fail("tile format " + std::to_string(version) + ", this pnsimp reads format " + std::to_string(kFormatVersion) +
                 " (every process must run the same pnsimp)");
    }
    void end() const {
        if (at_ != bytes_.size()) fail("bytes after its end");
    }
    [[noreturn]] void fail(const std::string& why) const { throw Error(ErrorKind::Parse, path_ + ": " + why); }

private:
    void take(void* out, std::size_t n) {
        if (n > bytes_.size() - at_) fail("truncated");
        if (n) std::memcpy(out, bytes_.data() + at_, n);
        at_ += n;
    }
    std::string bytes_;
    std::string path_;
    std::size_t at_ = 0;
};

// The arrays of a tile and of a result, in file order: one list for the writer (const) and the
// reader, so that the two cannot disagree.
template <class IO, class T>
void tile_arrays(IO& io, T& tile) {
    io.array(tile.mesh.positions);
    io.array(tile.mesh.triangles);
    io.array(tile.normals);
    io.array(tile.vertex);
    io.array(tile.face);
    io.array(tile.frozen);
}
template <class IO, class R>
void result_arrays(IO& io, R& res) {
    io.array(res.vertex);
    io.array(res.pos);
    io.array(res.normal);
    io.array(res.region);
    io.array(res.quadric);
    io.array(res.locked);
    io.array(res.face);
    io.array(res.tri);
    io.array(res.edge);
    io.array(res.edge_quadric);
}

void header(Writer& w, const char* magic, TileKey key) {
    w.bytes.append(magic);
    w.value(kByteOrder);
    w.value(kFormatVersion);
    w.value(key.run);
    w.value(key.index);
}

template <class V>
bool strictly_increasing(const V& v) {
    return std::adjacent_find(v.begin(), v.end(), [](auto a, auto b) { return a >= b; }) == v.end();
}

bool finite(const Vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

void write_stats(Writer& w, const EngineStats& s) {
    w.value(std::uint64_t(s.collapses));
    w.value(std::uint64_t(s.rejected_link));
    w.value(std::uint64_t(s.rejected_flip));
    w.value(std::uint64_t(s.rejected_boundary));
    w.value(std::uint64_t(s.rejected_locked));
    w.value(s.max_cost);
    w.value(s.time_queue);
    w.value(s.time_collapse);
    w.value(std::uint8_t(s.stop == EngineStop::Target ? 0 : 1));
}

EngineStats read_stats(Reader& r) {
    EngineStats s;
    s.collapses = std::size_t(r.value<std::uint64_t>());
    s.rejected_link = std::size_t(r.value<std::uint64_t>());
    s.rejected_flip = std::size_t(r.value<std::uint64_t>());
    s.rejected_boundary = std::size_t(r.value<std::uint64_t>());
    s.rejected_locked = std::size_t(r.value<std::uint64_t>());
    s.max_cost = r.value<double>();
    s.time_queue = r.value<double>();
    s.time_collapse = r.value<double>();
    s.stop = r.value<std::uint8_t>() == 0 ? EngineStop::Target : EngineStop::NoLegalCollapse;
    return s;
}

}  // namespace

TileFolder::TileFolder(const std::string& parent) {
    std::error_code ec;
    if (!fs::is_directory(parent, ec))
        throw Error(ErrorKind::Io, "tile folder " + parent + ": does not exist or is not a folder");
    std::string name = (fs::path(parent) / "pnsimp-tiles-XXXXXX").string();
    if (!::mkdtemp(name.data()))
        throw Error(ErrorKind::Io, "tile folder " + parent + ": cannot make a folder in it (" + std::strerror(errno) + ")");
    path_ = name;
    std::random_device random;
    key_ = (std::uint64_t(random()) << 32) ^ std::uint64_t(random());
}

TileFolder::~TileFolder() {
    // A runner's task that was cancelled may still be writing its result (a Dask task runs on
    // once started): a file it makes while the folder is being removed leaves the folder there,
    // so the removal is tried again until the folder is gone, for up to 2 s. Once it is gone, no
    // writer can put anything back (write_file_atomically needs the folder).
    std::error_code ec;
    for (int attempt = 0; attempt < 200; ++attempt) {
        fs::remove_all(path_, ec);  // nothing to report to: the run's own error, if any, is on its way
        if (!fs::exists(path_, ec)) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

std::string TileFolder::path(std::size_t index, const char* suffix) const {
    std::string n = std::to_string(index);
    if (n.size() < 5) n.insert(0, 5 - n.size(), '0');
    return (fs::path(path_) / ("tile-" + n + suffix)).string();
}

std::string tile_bytes(const Tile& tile, const TileSettings& s, TileKey key) {
    Writer w;
    header(w, kTileMagic, key);
    w.value(std::uint8_t(s.pn));
    w.value(s.qem.boundary_weight);
    w.value(s.pn_cost.lambda);
    w.value(std::uint8_t(s.pn_cost.normalized));
    w.value(s.pn_cost.boundary_weight);
    w.value(std::uint8_t(s.pn_cost.inherit_sum));
    w.value(std::uint8_t(s.pn_cost.cache_midpoints));
    w.value(std::uint64_t(s.face_target));
    w.value(s.max_normal_change_deg);
    w.value(std::uint64_t(tile.band));
    tile_arrays(w, tile);
    return std::move(w.bytes);
}

void write_tile_file(const std::string& path, const Tile& tile, const TileSettings& settings, TileKey key) {
    write_file_atomically(path, tile_bytes(tile, settings, key));
}

TileFile read_tile_file(const std::string& path) { return parse_tile(read_whole_file(path), path); }

TileFile parse_tile(std::string bytes, const std::string& name) {
    Reader r(std::move(bytes), name);
    r.magic(kTileMagic);
    TileFile f;
    f.key.run = r.value<std::uint64_t>();
    f.key.index = r.value<std::uint32_t>();
    TileSettings& s = f.settings;
    s.pn = r.value<std::uint8_t>() != 0;
    s.qem.boundary_weight = r.value<double>();
    s.pn_cost.lambda = r.value<std::array<double, 3>>();
    s.pn_cost.normalized = r.value<std::uint8_t>() != 0;
    s.pn_cost.boundary_weight = r.value<double>();
    s.pn_cost.inherit_sum = r.value<std::uint8_t>() != 0;
    s.pn_cost.cache_midpoints = r.value<std::uint8_t>() != 0;
    s.face_target = std::size_t(r.value<std::uint64_t>());
    s.max_normal_change_deg = r.value<double>();
    s.qem.threads = s.pn_cost.threads = 1;
    Tile& t = f.tile;
    t.band = std::size_t(r.value<std::uint64_t>());
    tile_arrays(r, t);
    r.end();
    const std::size_t nv = t.mesh.positions.size();
    const auto weight_ok = [](double w) { return std::isfinite(w) && w >= 0; };
    bool ok = weight_ok(s.qem.boundary_weight) && weight_ok(s.pn_cost.boundary_weight) && s.max_normal_change_deg > 0 &&
              s.max_normal_change_deg <= 180 && t.vertex.size() == nv && t.frozen.size() == nv &&
              (t.normals.empty() || t.normals.size() == nv) && t.face.size() == t.mesh.triangles.size() &&
              t.band <= t.face.size() && strictly_increasing(t.vertex) &&
              std::all_of(s.pn_cost.lambda.begin(), s.pn_cost.lambda.end(), weight_ok) &&
              std::all_of(t.mesh.positions.begin(), t.mesh.positions.end(), finite) &&
              std::all_of(t.normals.begin(), t.normals.end(), finite);
    // Indices in range, and no face that repeats a vertex: the pipeline drops those before the
    // engine, which assumes it.
    for (const Triangle& tri : t.mesh.triangles)
        ok = ok && tri[0] < nv && tri[1] < nv && tri[2] < nv && tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2];
    if (!ok) r.fail("inconsistent tile (sizes, indices or settings out of range)");
    if (s.pn && t.normals.empty()) r.fail("a PN tile without normals");
    return f;
}

std::string result_bytes(const TileResult& res, TileKey key) {
    Writer w;
    header(w, kResultMagic, key);
    write_stats(w, res.stats);
    result_arrays(w, res);
    return std::move(w.bytes);
}

void write_result_file(const std::string& path, const TileResult& result, TileKey key) {
    write_file_atomically(path, result_bytes(result, key));
}

TileResult read_result_file(const std::string& path, TileKey key, std::size_t input_vertices, std::size_t input_faces) {
    return parse_result(read_whole_file(path), path, key, input_vertices, input_faces);
}

TileResult parse_result(std::string bytes, const std::string& name, TileKey key, std::size_t input_vertices, std::size_t input_faces) {
    Reader r(std::move(bytes), name);
    r.magic(kResultMagic);
    const auto run = r.value<std::uint64_t>();
    const auto index = r.value<std::uint32_t>();
    if (run != key.run || index != key.index)
        r.fail("the result of another tile (tile " + std::to_string(index) + " of another run?), not of tile " +
               std::to_string(key.index) + " of this one");
    TileResult res;
    res.stats = read_stats(r);
    result_arrays(r, res);
    r.end();
    const std::size_t nv = res.vertex.size();
    const auto has = [&](std::uint32_t v) { return std::binary_search(res.vertex.begin(), res.vertex.end(), v); };
    bool ok = res.pos.size() == nv && res.region.size() == nv && res.quadric.size() == nv && res.locked.size() == nv &&
              (res.normal.empty() || res.normal.size() == nv) && res.tri.size() == res.face.size() &&
              res.edge_quadric.size() == res.edge.size() && strictly_increasing(res.vertex) &&
              strictly_increasing(res.face) && (nv == 0 || res.vertex.back() < input_vertices) &&
              (res.face.empty() || res.face.back() < input_faces) && std::all_of(res.pos.begin(), res.pos.end(), finite);
    for (const Triangle& t : res.tri) ok = ok && has(t[0]) && has(t[1]) && has(t[2]);
    for (const EdgePair& e : res.edge) ok = ok && has(e[0]) && has(e[1]);
    if (!ok) r.fail("inconsistent tile result (sizes or indices out of range)");
    return res;
}

void run_tile_file(const std::string& input, const std::string& output) {
    TileFile f = read_tile_file(input);
    const TileResult result = run_tile(std::move(f.tile), f.settings);
    write_result_file(output, result, f.key);
}

}  // namespace pnsimp
