// STL reader (ASCII and binary) and writer. STL stores three corners per facet; corners with
// bit-identical positions are welded into one vertex, as every STL consumer expects.
#include <cstring>
#include <memory>
#include <string>
#include <unordered_map>

#include "io/formats.h"
#include "io/text_cursor.h"
#include "util/whole_file.h"  // kStreamSlab

namespace pnsimp::io {
namespace {

struct Key {
    std::uint64_t a, b, c;
    bool operator==(const Key&) const = default;
};
struct KeyHash {
    std::size_t operator()(const Key& k) const {
        std::uint64_t h = k.a * 0x9E3779B97F4A7C15ull;
        h ^= (k.b + 0x7f4a7c15ull + (h << 6) + (h >> 2)) * 0xBF58476D1CE4E5B9ull;
        h ^= (k.c + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
        return std::size_t(h ^ (h >> 31));
    }
};

class Welder {
public:
    explicit Welder(TriangleMesh& m, std::size_t expected) : m_(m) { map_.reserve(expected); }
    std::uint32_t add(const Vec3& p, ReadReport& report) {
        Key k{bits(p.x), bits(p.y), bits(p.z)};
        auto [it, inserted] = map_.emplace(k, std::uint32_t(m_.positions.size()));
        if (inserted) m_.positions.push_back(p);
        else ++report.welded;
        return it->second;
    }

private:
    static std::uint64_t bits(double d) {
        if (d == 0) d = 0;  // +0 and −0 weld
        std::uint64_t u;
        std::memcpy(&u, &d, 8);
        return u;
    }
    TriangleMesh& m_;
    std::unordered_map<Key, std::uint32_t, KeyHash> map_;
};

// The n facets of a binary STL, record(i) giving the 50 bytes of facet i (asked in order).
template <class Record>
ReadResult read_binary_facets(std::uint32_t n, const std::string& source, const ReadProgress& progress, Record&& record) {
    ReadResult r;
    r.report.format = "stl-binary";
    Welder w(r.mesh, n);
    r.mesh.triangles.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        if (is_checkpoint_item(i)) report_progress(progress, double(i) / double(n), "reading");  // a cancel point
        const char* f = record(i) + 12;
        std::uint32_t c[3];
        for (int k = 0; k < 3; ++k) {
            float xyz[3];
            std::memcpy(xyz, f + 12 * k, 12);
            const Vec3 p{xyz[0], xyz[1], xyz[2]};
            if (!is_finite(p))
                throw Error(ErrorKind::InvalidMesh, source + ": triangle " + std::to_string(i + 1) + ": coordinate is NaN or infinite");
            c[k] = w.add(p, r.report);
        }
        add_polygon(r.mesh, c, 3, r.report);
    }
    return r;
}

ReadResult read_binary(std::string_view d, const std::string& source, const ReadProgress& progress) {
    std::uint32_t n;
    std::memcpy(&n, d.data() + 80, 4);
    if (84 + 50ull * n > d.size())
        throw Error(ErrorKind::Parse, source + ": binary STL header claims " + std::to_string(n) + " triangles but the file holds " +
                                          std::to_string((d.size() - 84) / 50) + " (truncated)");
    return read_binary_facets(n, source, progress, [&](std::uint32_t i) { return d.data() + 84 + 50ull * i; });
}

ReadResult read_ascii(std::string_view d, const std::string& source, const ReadProgress& progress) {
    ReadResult r;
    r.report.format = "stl-ascii";
    TextCursor c(d, source, &progress);
    c.any_token(false);  // "solid"
    c.skip_line();       // its name
    Welder w(r.mesh, d.size() / 200);
    for (;;) {
        const std::string_view t = c.any_token(false);
        if (t.empty()) c.fail("file ends without 'endsolid' (truncated?)");
        if (t == "endsolid") break;
        if (t != "facet") c.fail("expected 'facet' or 'endsolid', found '" + std::string(t.substr(0, 40)) + "'");
        c.skip_line();  // normal: recomputed from the corners
        if (c.any_token(false) != "outer" || c.token() != "loop") c.fail("expected 'outer loop'");
        std::uint32_t corners[3];
        int n = 0;
        for (;;) {
            const std::string_view v = c.any_token(false);
            if (v == "endloop") break;
            if (v != "vertex") c.fail("expected 'vertex' or 'endloop', found '" + std::string(v.substr(0, 40)) + "'");
            if (n == 3) c.fail("facet with more than 3 vertices");
            Vec3 p;
            p.x = c.number("x coordinate");
            p.y = c.number("y coordinate");
            p.z = c.number("z coordinate");
            if (!is_finite(p)) c.fail("coordinate is NaN or infinite");
            corners[n++] = w.add(p, r.report);
        }
        if (n != 3) c.fail("facet with " + std::to_string(n) + " vertices; STL facets have 3");
        if (c.any_token(false) != "endfacet") c.fail("expected 'endfacet'");
        add_polygon(r.mesh, corners, 3, r.report);
    }
    return r;
}

}  // namespace

ReadResult read_stl(std::string_view d, const std::string& source, const ReadProgress& progress) {
    if (d.size() >= 84) {
        std::uint32_t n;
        std::memcpy(&n, d.data() + 80, 4);
        if (84 + 50ull * n == d.size()) return read_binary(d, source, progress);
    }
    std::size_t i = 0;
    while (i < d.size() && std::isspace((unsigned char)d[i])) ++i;
    if (d.substr(i, 5) == "solid" && d.find("facet", i) != std::string_view::npos) return read_ascii(d, source, progress);
    if (d.size() < 84) throw Error(ErrorKind::Parse, source + ": too short for a binary STL (" + std::to_string(d.size()) + " bytes) and not ASCII STL");
    return read_binary(d, source, progress);  // reports the size mismatch
}

std::optional<ReadResult> read_binary_stl_stream(std::istream& in, const std::function<std::size_t()>& size,
                                                 const std::string& source, const ReadProgress& progress) {
    char head[84];
    in.read(head, 84);
    if (in.gcount() != 84) return std::nullopt;
    std::uint32_t n;
    std::memcpy(&n, head + 80, 4);
    // A binary STL's length is its count's: anything else (ASCII, or a count that does not match)
    // is read whole, as from memory, to be told apart or refused in the same words.
    if (84 + 50ull * n != size()) return std::nullopt;
    constexpr std::size_t kFacetsPerSlab = kStreamSlab / 50;
    const std::unique_ptr<char[]> slab(new char[kFacetsPerSlab * 50]);
    std::size_t first = 0, held = 0;  // the facets [first, first + held) are in the slab
    return read_binary_facets(n, source, progress, [&](std::uint32_t i) {
        if (i >= first + held) {
            first = i;
            const std::size_t want = std::min<std::size_t>(kFacetsPerSlab, n - i);
            in.read(slab.get(), std::streamsize(want * 50));
            held = std::size_t(in.gcount()) / 50;
            if (held == 0)
                throw Error(ErrorKind::Parse, source + ": facet " + std::to_string(i + 1) + " of " + std::to_string(n) +
                                                  ": file is truncated");
        }
        return slab.get() + 50 * (i - first);
    });
}

std::string write_stl(const TriangleMesh& mesh, const WriteOptions& o) {
    std::string out;
    auto face_normal = [&](const Triangle& t) {
        return normalized(cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]));
    };
    WriteCheckpoints check(o, mesh.triangles.size());
    if (o.ascii) {
        out = "solid pnsimp\n";
        for (const Triangle& t : mesh.triangles) {
            check.item();
            const Vec3 n = face_normal(t);
            out += "facet normal ";
            for (int k = 0; k < 3; ++k) append_number(out, float(n[k])), out += k < 2 ? " " : "\n";
            out += " outer loop\n";
            for (auto v : t) {
                out += "  vertex ";
                for (int k = 0; k < 3; ++k) append_number(out, float(mesh.positions[v][k])), out += k < 2 ? " " : "\n";
            }
            out += " endloop\nendfacet\n";
        }
        out += "endsolid pnsimp\n";
        return out;
    }
    out.assign(80, '\0');
    std::memcpy(out.data(), "binary STL written by pnsimp", 28);
    const auto n = std::uint32_t(mesh.triangles.size());
    out.append(reinterpret_cast<const char*>(&n), 4);
    for (const Triangle& t : mesh.triangles) {
        check.item();
        float buf[12];
        const Vec3 fn = face_normal(t);
        for (int k = 0; k < 3; ++k) buf[k] = float(fn[k]);
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) buf[3 + 3 * c + k] = float(mesh.positions[t[std::size_t(c)]][k]);
        out.append(reinterpret_cast<const char*>(buf), 48);
        out.append(2, '\0');
    }
    return out;
}

}  // namespace pnsimp::io
