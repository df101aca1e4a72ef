// Stanford PLY reader (ASCII, binary little- and big-endian) and writer. Own parser: no PLY
// library is packaged in Debian 12 except through Assimp, which reorders and merges vertices
// (so `info` could not report what the file holds) and is several times slower on binary files.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "io/formats.h"
#include "io/text_cursor.h"
#include "util/huge_page_allocator.h"
#include "util/whole_file.h"

namespace pnsimp::io {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64, Invalid };

Type parse_type(std::string_view t) {
    if (t == "char" || t == "int8") return Type::I8;
    if (t == "uchar" || t == "uint8") return Type::U8;
    if (t == "short" || t == "int16") return Type::I16;
    if (t == "ushort" || t == "uint16") return Type::U16;
    if (t == "int" || t == "int32") return Type::I32;
    if (t == "uint" || t == "uint32") return Type::U32;
    if (t == "float" || t == "float32") return Type::F32;
    if (t == "double" || t == "float64") return Type::F64;
    return Type::Invalid;
}

std::size_t type_size(Type t) {
    switch (t) {
        case Type::I8: case Type::U8: return 1;
        case Type::I16: case Type::U16: return 2;
        case Type::I32: case Type::U32: case Type::F32: return 4;
        case Type::F64: return 8;
        default: return 0;
    }
}

struct Property {
    std::string name;
    Type type = Type::Invalid;
    bool is_list = false;
    Type count_type = Type::Invalid;
};

struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<Property> props;
    std::size_t header_line = 0;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

// Binary values in order, from bytes in memory or streamed from a file a slab at a time (so that
// a large file is never held whole beside the mesh it becomes).
class BinaryReader {
public:
    BinaryReader(std::string_view d, std::size_t pos, bool swap, const std::string& src)
        : d_(d), pos_(pos), swap_(swap), src_(src) {}
    /// From `in`, positioned at file offset `pos`.
    BinaryReader(std::istream& in, std::size_t pos, bool swap, const std::string& src)
        : in_(&in), base_(pos), pos_(0), swap_(swap), src_(src) {}
    std::size_t offset() const { return base_ + pos_; }
    double read(Type t, const Element& e, std::size_t index) {
        const std::size_t n = type_size(t);
        if (pos_ + n > d_.size() && !refill(n))
            throw Error(ErrorKind::Parse, src_ + ": element '" + e.name + "' " + std::to_string(index + 1) + " of " +
                                              std::to_string(e.count) + ": file is truncated");
        unsigned char b[8];
        std::memcpy(b, d_.data() + pos_, n);
        pos_ += n;
        if (swap_)
            for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
        switch (t) {
            case Type::I8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
            case Type::U8: return b[0];
            case Type::I16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
            case Type::U16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
            case Type::I32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
            case Type::U32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
            case Type::F32: { float v; std::memcpy(&v, b, 4); return v; }
            case Type::F64: { double v; std::memcpy(&v, b, 8); return v; }
            default: return 0;
        }
    }

private:
    // The next slab after the unread bytes; whether `n` bytes are then there.
    bool refill(std::size_t n) {
        if (!in_) return false;
        const std::size_t keep = d_.size() - pos_;
        if (buf_.size() != kStreamSlab) buf_.resize(kStreamSlab);
        if (keep) std::memmove(buf_.data(), d_.data() + pos_, keep);  // (d_ is empty, and null, at first)
        in_->read(buf_.data() + keep, std::streamsize(kStreamSlab - keep));
        base_ += pos_;
        pos_ = 0;
        d_ = std::string_view(buf_.data(), keep + std::size_t(in_->gcount()));
        return d_.size() >= n;
    }

    std::istream* in_ = nullptr;
    std::string buf_;
    std::size_t base_ = 0;  // the file offset of d_'s first byte
    std::string_view d_;
    std::size_t pos_;
    bool swap_;
    const std::string& src_;
};

// The header: the format and the elements with their properties, the cursor left at the body.
struct Header {
    Format format = Format::Ascii;
    std::vector<Element> elements;
};

Header read_header(TextCursor& c) {
    if (c.token() != "ply") c.fail("not a PLY file (missing 'ply' magic)");
    c.skip_line();
    Header h;
    Format& format = h.format;
    bool have_format = false;
    std::vector<Element>& elements = h.elements;
    for (;;) {
        if (c.at_end()) c.fail("header has no end_header");
        const std::string_view kw = c.token();
        if (kw == "format") {
            const std::string_view f = c.token();
            if (f == "ascii") format = Format::Ascii;
            else if (f == "binary_little_endian") format = Format::BinaryLE;
            else if (f == "binary_big_endian") format = Format::BinaryBE;
            else c.fail("unknown PLY format '" + std::string(f) + "'");
            have_format = true;
        } else if (kw == "element") {
            Element e;
            e.name = std::string(c.token());
            const long long n = c.integer("element count");
            if (n < 0) c.fail("negative element count");
            e.count = std::size_t(n);
            e.header_line = c.line();
            elements.push_back(std::move(e));
        } else if (kw == "property") {
            if (elements.empty()) c.fail("property before any element");
            Property p;
            std::string_view t = c.token();
            if (t == "list") {
                p.is_list = true;
                p.count_type = parse_type(c.token());
                t = c.token();
                if (p.count_type == Type::Invalid || p.count_type == Type::F32 || p.count_type == Type::F64)
                    c.fail("bad list count type");
            }
            p.type = parse_type(t);
            if (p.type == Type::Invalid) c.fail("unknown property type '" + std::string(t) + "'");
            p.name = std::string(c.token());
            elements.back().props.push_back(p);
        } else if (kw == "end_header") {
            c.skip_line();
            break;
        }
        // "comment", "obj_info" and stray text lines (some exporters write them) are skipped.
        c.skip_line();
    }
    if (!have_format) c.fail("header has no format line");
    return h;
}

bool swapped(Format f) {
    return f == Format::BinaryBE ? std::endian::native == std::endian::little : std::endian::native == std::endian::big;
}

// The elements after the header, of a file of `total` bytes whose body starts at `body`: from the
// text cursor `c` (ASCII) or from `bin`.
ReadResult read_elements(const Header& header, TextCursor& c, BinaryReader& bin, std::size_t total, std::size_t body,
                         const std::string& source, const ReadProgress& progress) {
    ReadResult r;
    const Format format = header.format;
    const std::vector<Element>& elements = header.elements;
    r.report.format = format == Format::Ascii ? "ply-ascii" : format == Format::BinaryLE ? "ply-binary-le" : "ply-binary-be";

    const std::size_t body_bytes = total - body;
    // Refuse headers that claim more elements than the body could hold, before allocating.
    for (const Element& e : elements) {
        std::size_t min_size = 0;
        for (const Property& p : e.props) min_size += p.is_list ? type_size(p.count_type) : type_size(p.type);
        if (format == Format::Ascii) min_size = 2 * e.props.size();  // "0 " per value at least
        if (e.props.empty() && e.count > 0)
            throw Error(ErrorKind::Parse, source + ": element '" + e.name + "' has entries but no properties");
        if (min_size && e.count > body_bytes / min_size)
            throw Error(ErrorKind::Parse, source + ": element '" + e.name + "' claims " + std::to_string(e.count) +
                                              " entries, more than the file's " + std::to_string(body_bytes) +
                                              " data bytes can hold (truncated?)");
    }

    std::vector<double> values;
    std::vector<std::uint32_t> corners;
    bool seen_vertex = false, seen_face = false;
    for (const Element& e : elements) {
        const bool is_vertex = e.name == "vertex" && !seen_vertex;
        const bool is_face = e.name == "face" && !seen_face;
        int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iidx = -1, iu = -1, iv = -1;
        int icol[4] = {-1, -1, -1, -1};
        std::string unused;
        for (int k = 0; k < int(e.props.size()); ++k) {
            const std::string& n = e.props[std::size_t(k)].name;
            const bool list = e.props[std::size_t(k)].is_list;
            bool used = false;
            if (is_vertex && !list) {
                used = true;
                if (n == "x") ix = k; else if (n == "y") iy = k; else if (n == "z") iz = k;
                else if (n == "nx") inx = k; else if (n == "ny") iny = k; else if (n == "nz") inz = k;
                else if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") iu = k;
                else if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") iv = k;
                else if (n == "red" || n == "diffuse_red") icol[0] = k;
                else if (n == "green" || n == "diffuse_green") icol[1] = k;
                else if (n == "blue" || n == "diffuse_blue") icol[2] = k;
                else if (n == "alpha") icol[3] = k;
                else used = false;
            }
            if (is_face && list && (n == "vertex_indices" || n == "vertex_index") && iidx < 0) used = true, iidx = k;
            if (!used && (is_vertex || is_face)) {
                if (!unused.empty()) unused += ", ";
                unused += n;
            }
        }
        if (!unused.empty()) r.report.dropped.push_back(e.name + " properties " + unused);
        if (!is_vertex && !is_face && e.count)
            r.report.dropped.push_back(std::to_string(e.count) + " '" + e.name + "' elements");
        // A colour channel in [0, 1]: integer types scaled by their largest value.
        auto channel = [&](int k, double x) {
            switch (e.props[std::size_t(k)].type) {
                case Type::U8: return float(x / 255.0);
                case Type::U16: return float(x / 65535.0);
                default: return float(x);
            }
        };
        const bool has_uv = is_vertex && iu >= 0 && iv >= 0;
        const bool has_color = is_vertex && icol[0] >= 0 && icol[1] >= 0 && icol[2] >= 0;
        if (is_vertex && (iu >= 0) != (iv >= 0)) r.report.dropped.push_back("a texture coordinate without its other half");
        if (is_vertex) {
            seen_vertex = true;
            if (ix < 0 || iy < 0 || iz < 0)
                throw Error(ErrorKind::Parse, source + ": element 'vertex' has no x, y, z properties");
            // Arrays of millions: on huge pages (their first touch is most of a binary read).
            resize_on_huge_pages(r.mesh.positions, e.count);
            if (inx >= 0 && iny >= 0 && inz >= 0) resize_on_huge_pages(r.mesh.normals, e.count);
            if (has_uv) resize_on_huge_pages(r.mesh.uvs, e.count);
            if (has_color) resize_on_huge_pages(r.mesh.colors, e.count);
        }
        if (is_face) {
            seen_face = true;
            if (iidx < 0) throw Error(ErrorKind::Parse, source + ": element 'face' has no vertex_indices list");
            reserve_on_huge_pages(r.mesh.triangles, e.count);
        }
        values.resize(e.props.size());
        const std::size_t nv = r.mesh.positions.size();
        for (std::size_t i = 0; i < e.count; ++i) {
            if (is_checkpoint_item(i))  // a cancel point of a long read (ASCII lines have their own)
                report_progress(progress, double(format == Format::Ascii ? c.offset() : bin.offset()) / double(total),
                                "reading");
            if (format == Format::Ascii) c.skip_space(false);
            if (format == Format::Ascii && c.at_end())
                throw Error(ErrorKind::Parse, source + ": element '" + e.name + "' " + std::to_string(i + 1) + " of " +
                                                  std::to_string(e.count) + ": file is truncated");
            for (std::size_t k = 0; k < e.props.size(); ++k) {
                const Property& p = e.props[k];
                auto read_one = [&](Type t) -> double {
                    if (format != Format::Ascii) return bin.read(t, e, i);
                    const std::string_view tok = c.any_token(false);
                    double d;
                    if (tok.empty())
                        throw Error(ErrorKind::Parse, source + ": element '" + e.name + "' " + std::to_string(i + 1) +
                                                          ": file is truncated");
                    if (!TextCursor::parse_double(tok, d)) c.fail("bad number '" + std::string(tok.substr(0, 40)) + "'");
                    return d;
                };
                if (!p.is_list) {
                    values[k] = read_one(p.type);
                    continue;
                }
                const double cnt = read_one(p.count_type);
                if (!(cnt >= 0) || cnt != std::floor(cnt))
                    throw Error(ErrorKind::Parse, source + ": element '" + e.name + "' " + std::to_string(i + 1) +
                                                      ": bad list length");
                if (cnt > double(total))  // each entry takes at least a byte: refused before allocating
                    throw Error(ErrorKind::Parse, source + ": element '" + e.name + "' " + std::to_string(i + 1) +
                                                      ": list length " + number_text(cnt) + " exceeds the file");
                const auto n = std::size_t(cnt);
                const bool wanted = is_face && int(k) == iidx;
                if (wanted) corners.resize(n);
                for (std::size_t j = 0; j < n; ++j) {
                    const double v = read_one(p.type);
                    if (!wanted) continue;
                    if (!(v >= 0 && v < double(nv)) || v != std::floor(v))
                        throw Error(ErrorKind::InvalidMesh, source + ": face " + std::to_string(i + 1) +
                                                                ": vertex index " + number_text(v) +
                                                                " out of range (" + std::to_string(nv) + " vertices)");
                    corners[j] = std::uint32_t(v);
                }
                if (wanted) {
                    if (n < 3)
                        throw Error(ErrorKind::InvalidMesh, source + ": face " + std::to_string(i + 1) + ": " +
                                                                std::to_string(n) +
                                                                " corner(s); a face needs at least 3");
                    add_polygon(r.mesh, corners.data(), n, r.report);
                }
            }
            if (is_vertex) {
                r.mesh.positions[i] = {values[std::size_t(ix)], values[std::size_t(iy)], values[std::size_t(iz)]};
                if (!r.mesh.normals.empty()) {
                    Vec3 n = normalized({values[std::size_t(inx)], values[std::size_t(iny)], values[std::size_t(inz)]});
                    r.mesh.normals[i] = squared_norm(n) == 0 ? Vec3{0, 0, 1} : n;
                }
                if (has_uv) r.mesh.uvs[i] = {values[std::size_t(iu)], values[std::size_t(iv)]};
                if (has_color)
                    for (int k = 0; k < 4; ++k)
                        r.mesh.colors[i][std::size_t(k)] = icol[k] < 0 ? 1.0f : channel(icol[k], values[std::size_t(icol[k])]);
            }
        }
    }
    if (!seen_vertex) throw Error(ErrorKind::Parse, source + ": no 'vertex' element");
    return r;
}

}  // namespace

ReadResult read_ply(std::string_view data, const std::string& source, const ReadProgress& progress) {
    TextCursor c(data, source, &progress);
    const Header header = read_header(c);
    BinaryReader bin(data, c.offset(), swapped(header.format), source);
    return read_elements(header, c, bin, data.size(), c.offset(), source, progress);
}

std::optional<ReadResult> read_binary_ply_stream(std::istream& in, const std::function<std::size_t()>& size,
                                                 const std::string& path, const ReadProgress& progress) {
    // The header: the first lines, up to and with "end_header" (a header is text of a few
    // hundred bytes; beyond 1 MiB, or if this prefix does not parse, the whole file is read).
    std::string head;
    constexpr std::size_t kHeadLimit = std::size_t(1) << 20;
    for (std::string line; head.size() < kHeadLimit && std::getline(in, line);) {
        head.append(line).push_back('\n');
        if (line.rfind("end_header", 0) == 0) break;
    }
    Header header;
    std::size_t body = 0;
    try {
        TextCursor c(head, path, &progress);
        header = read_header(c);
        body = c.offset();
    } catch (const Error&) {
        return std::nullopt;  // the whole file's reading says what is wrong, as it would have
    }
    if (header.format == Format::Ascii || body != head.size()) return std::nullopt;
    // The stream stands at the body: the header's lines were read up to it, and no further.
    in.clear();
    const std::size_t total = size();
    TextCursor c(head, path, &progress);  // (not read from: the body is binary)
    BinaryReader bin(in, body, swapped(header.format), path);
    return read_elements(header, c, bin, total, body, path, progress);
}

std::string write_ply(const TriangleMesh& mesh, const WriteOptions& o) {
    const bool normals = o.write_normals && mesh.has_normals();
    // Colours: the options' (a heat map) over the mesh's own.
    const bool colors = o.vertex_colors.size() == mesh.positions.size() && !mesh.positions.empty();
    const bool own_colors = !colors && !mesh.colors.empty();
    const bool alpha = own_colors && std::any_of(mesh.colors.begin(), mesh.colors.end(), [](const Rgba& c) { return c[3] != 1.0f; });
    const bool uvs = !mesh.uvs.empty();
    std::string out = "ply\nformat ";
    out += o.ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
    out += "comment written by pnsimp\n";
    out += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
    out += "property float x\nproperty float y\nproperty float z\n";
    if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
    if (uvs) out += "property float u\nproperty float v\n";
    for (const VertexProperty& p : o.vertex_properties) out += "property float " + p.name + "\n";
    if (colors || own_colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (alpha) out += "property uchar alpha\n";
    out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
    out += "property list uchar int vertex_indices\nend_header\n";
    auto put_f = [&](float f) {
        if (f == 0) f = 0;  // one zero: a re-write of what was read gives the same bytes
        if (o.ascii) {
            append_number(out, f);  // float → double is exact, so the text reads back to f
            out += ' ';
        } else {
            char b[4];
            std::memcpy(b, &f, 4);
            if constexpr (std::endian::native == std::endian::big) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
            out.append(b, 4);
        }
    };
    WriteCheckpoints check(o, mesh.positions.size() + mesh.triangles.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        check.item();
        for (int k = 0; k < 3; ++k) put_f(float(mesh.positions[i][k]));
        if (normals)
            for (int k = 0; k < 3; ++k) put_f(float(mesh.normals[i][k]));
        if (uvs) put_f(float(mesh.uvs[i][0])), put_f(float(mesh.uvs[i][1]));
        for (const VertexProperty& p : o.vertex_properties) put_f(i < p.values.size() ? p.values[i] : 0.f);
        auto put_u8 = [&](int x) {
            if (o.ascii) out += std::to_string(x) + ' ';
            else out += char(x);
        };
        if (colors)
            for (int k = 0; k < 3; ++k) put_u8(int(o.vertex_colors[i][std::size_t(k)]));
        if (own_colors)
            for (int k = 0; k < (alpha ? 4 : 3); ++k)
                put_u8(int(std::lround(std::clamp(mesh.colors[i][std::size_t(k)], 0.0f, 1.0f) * 255.0f)));
        if (o.ascii) out.back() = '\n';
    }
    for (const Triangle& t : mesh.triangles) {
        check.item();
        if (o.ascii) {
            out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
        } else {
            out += char(3);
            for (auto v : t) {
                std::int32_t x = std::int32_t(v);
                char b[4];
                std::memcpy(b, &x, 4);
                if constexpr (std::endian::native == std::endian::big) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
                out.append(b, 4);
            }
        }
    }
    return out;
}

}  // namespace pnsimp::io
