// GPU-ready PN data (docs/pn-export.md): the patches the tessellator evaluates, as a binary file.
#include "pnsimp/io.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "pnsimp/errors.h"
#include "util/whole_file.h"
#include "pnsimp/pn_surface.h"
#include "tessellation/pn_layout.h"

namespace pnsimp {
namespace {

constexpr char kMagic[8] = {'P', 'N', 'S', 'I', 'M', 'P', 'P', 'N'};

class LittleEndianWriter {
public:
    LittleEndianWriter(std::string& out, bool float64) : out_(out), float64_(float64) {}
    void u32(std::uint32_t x) {
        for (int i = 0; i < 4; ++i) out_.push_back(char((x >> (8 * i)) & 0xFF));
    }
    void u64(std::uint64_t x) {
        for (int i = 0; i < 8; ++i) out_.push_back(char((x >> (8 * i)) & 0xFF));
    }
    void scalar(double x) {
        if (float64_)
            u64(std::bit_cast<std::uint64_t>(x));
        else if (const float f = float(x); std::isfinite(f))
            u32(std::bit_cast<std::uint32_t>(f));
        else
            throw Error(ErrorKind::InvalidArgument, "PN export: a value (" + std::to_string(x) +
                                                        ") is outside the float32 range; export float64 instead");
    }
    void vec(const Vec3& v) {
        scalar(v.x);
        scalar(v.y);
        scalar(v.z);
    }

private:
    std::string& out_;
    bool float64_;
};

}  // namespace

std::string pn_export_bytes(const TriangleMesh& base, const PNExportOptions& options) {
    if (!base.has_normals()) throw Error(ErrorKind::InvalidArgument, "PN export needs a mesh with vertex normals");
    if (!(options.crease_angle_deg >= 0 && options.crease_angle_deg < 180))
        throw Error(ErrorKind::InvalidArgument, "PN export: crease angle must be in [0, 180) degrees");
    // The same faces, crease flags and corner normals the tessellator uses (one layout for both).
    const PNLayout layout = pn_layout(base, options.crease_angle_deg);
    const std::size_t nf = layout.faces.size(), nv = base.num_vertices();
    if (nf == 0) throw Error(ErrorKind::InvalidArgument, "PN export: the mesh has no non-degenerate face");

    const std::size_t s = options.float64 ? 8 : 4;
    // Vertex records: position and normal, then the attributes the base carries (uv, uv1, colour).
    const bool uv = !base.uvs.empty(), uv1 = !base.uvs1.empty(), color = !base.colors.empty(), mats = !base.face_materials.empty();
    const std::size_t vertex_stride = (6 + (uv ? 2 : 0) + (uv1 ? 2 : 0) + (color ? 4 : 0)) * s, face_stride = 16 + 16 * 3 * s;
    nlohmann::json vertex_fields = {"position[3]", "normal[3]"};
    if (uv) vertex_fields.push_back("uv[2] (v up: OpenGL's and OBJ's convention)");
    if (uv1) vertex_fields.push_back("uv1[2]");
    if (color) vertex_fields.push_back("color[4] (linear RGBA)");
    // The header's own length enters its offsets: settle them by iterating on the padded size.
    std::size_t body = 0;
    std::string header;
    for (int pass = 0; pass < 4; ++pass) {
        const std::size_t faces_offset = body + nv * vertex_stride;
        const std::size_t materials_offset = faces_offset + nf * face_stride;
        nlohmann::ordered_json h;
        h["format"] = "pnsimp-pn";
        h["version"] = 1;
        h["documentation"] = "docs/pn-export.md";
        h["byte_order"] = "little-endian";
        h["scalar"] = options.float64 ? "float64" : "float32";
        h["crease_angle_deg"] = options.crease_angle_deg;
        h["vertex_count"] = nv;
        h["face_count"] = nf;
        h["vertices"] = {{"offset", body}, {"stride", vertex_stride}, {"fields", vertex_fields}};
        h["faces"] = {{"offset", faces_offset},
                      {"stride", face_stride},
                      {"fields",
                       {"indices: uint32[3]", "flags: uint32 (bit k: edge k is a straight crease edge; bit 3+k: edge k is a boundary edge)", "b300[3]",
                        "b030[3]", "b003[3]", "b210[3]", "b120[3]", "b021[3]", "b012[3]", "b102[3]", "b201[3]",
                        "b111[3]", "n200[3]", "n020[3]", "n002[3]", "n110[3]", "n011[3]", "n101[3]"}}};
        h["parameters"] = "(u, v), w = 1 - u - v; (0,0) is corner 0, (1,0) corner 1, (0,1) corner 2";
        h["shared_edges"] =
            "evaluate an edge's points from the first face that lists it, with t from its lower vertex index, or on a crease or "
            "boundary edge (flag bit k or 3+k) from its end of lesser position";
        if (mats) {
            h["face_materials"] = {{"offset", materials_offset}, {"stride", 4}, {"fields", {"material: uint32"}}};
            h["materials"] = base.materials;
        }
        header = h.dump();
        const std::size_t need = 12 + header.size();
        const std::size_t padded = (need + 7) / 8 * 8;
        if (padded == body) break;
        body = padded;
    }
    header.resize(body - 12, ' ');

    std::string out;
    out.reserve(body + nv * vertex_stride + nf * face_stride);
    out.append(kMagic, 8);
    LittleEndianWriter w(out, options.float64);
    w.u32(std::uint32_t(header.size()));
    out += header;
    for (std::size_t v = 0; v < nv; ++v) {
        w.vec(base.positions[v]);
        w.vec(base.normals[v]);
        if (uv) w.scalar(base.uvs[v][0]), w.scalar(base.uvs[v][1]);
        if (uv1) w.scalar(base.uvs1[v][0]), w.scalar(base.uvs1[v][1]);
        if (color)
            for (float x : base.colors[v]) w.scalar(double(x));
    }
    const auto& P = base.positions;
    for (std::size_t fi = 0; fi < nf; ++fi) {
        const Triangle& t = base.triangles[layout.faces[fi]];
        const Vec3* cn = &layout.corner_normal[3 * fi];
        const std::array<bool, 3> straight = layout.straight(fi);
        const PNTriangle pn = PNTriangle::build(P[t[0]], P[t[1]], P[t[2]], cn[0], cn[1], cn[2], straight);
        for (auto v : t) w.u32(v);
        std::uint32_t flags = std::uint32_t(straight[0]) | std::uint32_t(straight[1]) << 1 | std::uint32_t(straight[2]) << 2;
        for (int k = 0; k < 3; ++k)
            if (layout.edge_uses[layout.edge_of[3 * fi + std::size_t(k)]] == 1) flags |= 1u << (3 + k);
        w.u32(flags);
        for (const Vec3* c : {&pn.b300, &pn.b030, &pn.b003, &pn.b210, &pn.b120, &pn.b021, &pn.b012, &pn.b102,
                              &pn.b201, &pn.b111, &pn.n200, &pn.n020, &pn.n002, &pn.n110, &pn.n011, &pn.n101})
            w.vec(*c);
    }
    if (mats)
        for (std::size_t fi = 0; fi < nf; ++fi) w.u32(base.face_materials[layout.faces[fi]]);
    return out;
}

void write_pn_export(const std::string& path, const TriangleMesh& base, const PNExportOptions& options) {
    write_file_atomically(path, pn_export_bytes(base, options));
}

}  // namespace pnsimp
