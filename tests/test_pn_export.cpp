// GPU-ready PN data (docs/pn-export.md): a reference reader written from the documented layout
// and evaluation rule only, in the scalar type of a shader; its points must be pnsimp tessellate's.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

namespace pnsimp {
namespace {

// ---- the reference reader -----------------------------------------------------------------

struct Patch {
    std::array<std::uint32_t, 3> v{};
    std::uint32_t flags = 0;
    std::array<std::array<double, 3>, 16> c{};  // b300 b030 b003 b210 b120 b021 b012 b102 b201 b111 n200 … n101
};

struct PNData {
    nlohmann::json header;
    bool float64 = false;
    std::vector<std::array<double, 6>> vertices;  // position, normal
    std::vector<Patch> patches;
};

PNData parse(const std::string& bytes) {
    auto need = [&](std::size_t end) {
        if (end > bytes.size()) throw std::runtime_error("truncated");
    };
    auto u32 = [&](std::size_t at) {
        need(at + 4);
        std::uint32_t x = 0;
        for (int i = 0; i < 4; ++i) x |= std::uint32_t(std::uint8_t(bytes[at + std::size_t(i)])) << (8 * i);
        return x;
    };
    auto u64 = [&](std::size_t at) { return std::uint64_t(u32(at)) | std::uint64_t(u32(at + 4)) << 32; };
    need(12);
    if (bytes.compare(0, 8, "PNSIMPPN") != 0) throw std::runtime_error("bad magic");
    PNData d;
    const std::uint32_t hl = u32(8);
    need(12 + hl);
    d.header = nlohmann::json::parse(bytes.substr(12, hl));
    d.float64 = d.header.at("scalar") == "float64";
    const std::size_t s = d.float64 ? 8 : 4;
    auto scalar = [&](std::size_t at) {
        return d.float64 ? std::bit_cast<double>(u64(at)) : double(std::bit_cast<float>(u32(at)));
    };
    const std::size_t nv = d.header.at("vertex_count"), nf = d.header.at("face_count");
    const std::size_t vo = d.header["vertices"].at("offset"), vs = d.header["vertices"].at("stride");
    const std::size_t fo = d.header["faces"].at("offset"), fs = d.header["faces"].at("stride");
    EXPECT_EQ(vs, 6 * s);
    EXPECT_EQ(fs, 16 + 48 * s);
    EXPECT_EQ(vo % 8, 0u);
    EXPECT_EQ(fo, vo + nv * vs);
    EXPECT_EQ(bytes.size(), fo + nf * fs);  // nothing after the faces
    for (std::size_t i = 0; i < nv; ++i) {
        std::array<double, 6> r{};
        for (std::size_t k = 0; k < 6; ++k) r[k] = scalar(vo + i * vs + k * s);
        d.vertices.push_back(r);
    }
    for (std::size_t i = 0; i < nf; ++i) {
        Patch p;
        const std::size_t at = fo + i * fs;
        for (std::size_t k = 0; k < 3; ++k) p.v[k] = u32(at + 4 * k);
        p.flags = u32(at + 12);
        for (std::size_t c = 0; c < 16; ++c)
            for (std::size_t k = 0; k < 3; ++k) p.c[c][k] = scalar(at + 16 + (3 * c + k) * s);
        d.patches.push_back(p);
    }
    return d;
}

// The documented rule, in scalar type S (double for float64 data, float as a shader would).
template <class S>
struct Eval {
    using V = std::array<S, 3>;
    static V vec(const std::array<double, 3>& a) { return {S(a[0]), S(a[1]), S(a[2])}; }
    static V axpy(V acc, S w, const V& x) {  // acc + w·x, component by component
        for (int k = 0; k < 3; ++k) acc[std::size_t(k)] = acc[std::size_t(k)] + w * x[std::size_t(k)];
        return acc;
    }
    static V scale(S w, const V& x) { return {w * x[0], w * x[1], w * x[2]}; }
    static V normalize(V n) {
        const S l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l > 0) {
            const S inv = S(1) / l;  // the rule: n · (1/|n|)
            return {n[0] * inv, n[1] * inv, n[2] * inv};
        }
        return {S(0), S(0), S(1)};  // a vanishing patch normal
    }
    // Interior: the cubic patch, terms in the documented order.
    static V position(const Patch& p, S u, S v) {
        const S w = S(1) - u - v;
        V r = scale(w * w * w, vec(p.c[0]));
        r = axpy(r, u * u * u, vec(p.c[1]));
        r = axpy(r, v * v * v, vec(p.c[2]));
        r = axpy(r, S(3) * w * w * u, vec(p.c[3]));
        r = axpy(r, S(3) * w * u * u, vec(p.c[4]));
        r = axpy(r, S(3) * w * w * v, vec(p.c[8]));
        r = axpy(r, S(3) * u * u * v, vec(p.c[5]));
        r = axpy(r, S(3) * w * v * v, vec(p.c[7]));
        r = axpy(r, S(3) * u * v * v, vec(p.c[6]));
        return axpy(r, S(6) * w * u * v, vec(p.c[9]));
    }
    static V normal(const Patch& p, S u, S v) {
        const S w = S(1) - u - v;
        V r = scale(w * w, vec(p.c[10]));
        r = axpy(r, u * u, vec(p.c[11]));
        r = axpy(r, v * v, vec(p.c[12]));
        r = axpy(r, w * u, vec(p.c[13]));
        r = axpy(r, u * v, vec(p.c[14]));
        return normalize(axpy(r, w * v, vec(p.c[15])));
    }
    // Does edge k of patch p (corner k → k+1) run from its `lo` end: the lower vertex index, or
    // on a straight or boundary edge the lesser position (x, then y, then z)?
    static bool from_corner_k(const Patch& p, int k) {
        const int a = k, b = (k + 1) % 3;
        if (!(p.flags >> k & 1u) && !(p.flags >> (3 + k) & 1u)) return p.v[std::size_t(a)] < p.v[std::size_t(b)];
        const auto &pa = p.c[std::size_t(a)], &pb = p.c[std::size_t(b)];
        return pa[0] != pb[0] ? pa[0] < pb[0] : pa[1] != pb[1] ? pa[1] < pb[1] : pa[2] < pb[2];
    }
    // Edge k of patch p at t from its `lo` end.
    static std::pair<V, V> edge(const Patch& p, int k, S t) {
        static constexpr int inner[3][2] = {{3, 4}, {5, 6}, {7, 8}};  // control next to corner k, next to k+1
        static constexpr int mid[3] = {13, 14, 15};
        const int a = k, b = (k + 1) % 3;
        const bool from_a = from_corner_k(p, k);
        const V p0 = vec(p.c[std::size_t(from_a ? a : b)]), p1 = vec(p.c[std::size_t(from_a ? b : a)]);
        const V b0 = vec(p.c[std::size_t(inner[k][from_a ? 0 : 1])]), b1 = vec(p.c[std::size_t(inner[k][from_a ? 1 : 0])]);
        const V n0 = vec(p.c[std::size_t(10 + (from_a ? a : b))]), n1 = vec(p.c[std::size_t(10 + (from_a ? b : a))]);
        const V nm = vec(p.c[std::size_t(mid[k])]);
        const S s = S(1) - t;
        V q = scale(s * s * s, p0);
        q = axpy(q, S(3) * s * s * t, b0);
        q = axpy(q, S(3) * s * t * t, b1);
        q = axpy(q, t * t * t, p1);
        V n = scale(s * s, n0);
        n = axpy(n, s * t, nm);
        n = axpy(n, t * t, n1);
        return {q, normalize(n)};
    }
};

// Every grid point (i, j) of every patch at factor N, position and normal, as the reader
// evaluates them: corners from the vertex records, edge points from the first patch that
// lists the edge, interior points from the patch itself.
template <class S>
std::vector<std::vector<std::array<S, 6>>> evaluate(const PNData& d, int factor) {
    using E = Eval<S>;
    const auto N = std::size_t(factor);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<std::size_t, int>> first;  // edge → (patch, k)
    for (std::size_t f = 0; f < d.patches.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const auto a = d.patches[f].v[std::size_t(k)], b = d.patches[f].v[std::size_t((k + 1) % 3)];
            first.emplace(std::minmax(a, b), std::make_pair(f, k));
        }
    auto pack = [](const typename E::V& p, const typename E::V& n) {
        return std::array<S, 6>{p[0], p[1], p[2], n[0], n[1], n[2]};
    };
    std::vector<std::vector<std::array<S, 6>>> out(d.patches.size());
    for (std::size_t f = 0; f < d.patches.size(); ++f) {
        const Patch& p = d.patches[f];
        for (std::size_t j = 0; j <= N; ++j)
            for (std::size_t i = 0; i + j <= N; ++i) {
                int corner = -1, k = -1;
                std::size_t step = 0;  // along edge k from corner k
                if (i == 0 && j == 0) corner = 0;
                else if (i == N) corner = 1;
                else if (j == N) corner = 2;
                else if (j == 0) k = 0, step = i;
                else if (i + j == N) k = 1, step = j;
                else if (i == 0) k = 2, step = N - j;
                if (corner >= 0) {
                    const auto& r = d.vertices[p.v[std::size_t(corner)]];
                    out[f].push_back({S(r[0]), S(r[1]), S(r[2]), S(r[3]), S(r[4]), S(r[5])});
                } else if (k >= 0) {
                    const auto a = p.v[std::size_t(k)], b = p.v[std::size_t((k + 1) % 3)];
                    const auto [g, gk] = first.at(std::minmax(a, b));
                    // The first patch's direction: the same edge, maybe listed the other way.
                    const bool same_way = d.patches[g].v[std::size_t(gk)] == a;
                    const std::size_t from_lo = E::from_corner_k(d.patches[g], gk) == same_way ? step : N - step;
                    const auto [q, n] = E::edge(d.patches[g], gk, S(from_lo) / S(N));
                    out[f].push_back(pack(q, n));
                } else {
                    const S u = S(i) / S(N), v = S(j) / S(N);
                    out[f].push_back(pack(E::position(p, u, v), E::normal(p, u, v)));
                }
            }
    }
    return out;
}

// The tessellation's point at grid (i, j) of face f, read through its triangles (the first
// triangle of cell (i, j) is (i, j), (i+1, j), (i, j+1)), in the reader's grid order.
std::vector<std::vector<std::uint32_t>> tessellation_grid(const TriangleMesh& tess, std::size_t faces, int factor) {
    const auto N = std::size_t(factor);
    std::vector<std::vector<std::uint32_t>> grid(faces, std::vector<std::uint32_t>((N + 1) * (N + 2) / 2));
    auto at = [&](std::size_t i, std::size_t j) { return j * (N + 1) - j * (j - 1) / 2 + i; };
    for (std::size_t f = 0; f < faces; ++f) {
        const Triangle* t = tess.triangles.data() + f * N * N;
        for (std::size_t j = 0; j < N; ++j)
            for (std::size_t i = 0; i + j < N; ++i) {
                grid[f][at(i, j)] = (*t)[0];
                grid[f][at(i + 1, j)] = (*t)[1];
                grid[f][at(i, j + 1)] = (*t)[2];
                t += i + j + 1 < N ? 2 : 1;
            }
    }
    return grid;
}

TriangleMesh base_with_normals(const TriangleMesh& in, std::size_t faces, double crease) {
    test::TestOptions o;
    o.target_faces = faces;
    o.crease_angle_deg = crease;
    o.measure = false;
    return simplify(in, o).mesh;
}

struct Case {
    const char* name;
    TriangleMesh base;
    double crease;
};

std::vector<Case> cases() {
    std::vector<Case> c;
    c.push_back({"torus", base_with_normals(shapes::torus(48, 24), 300, 0), 0});
    c.push_back({"cube_grid with creases", base_with_normals(shapes::cube_grid(10), 200, 40), 40});
    TriangleMesh sphere = shapes::icosphere(2);  // with a degenerate face, which both leave out
    sphere.normals = angle_weighted_normals(sphere);
    sphere.triangles.push_back({0, 0, 1});
    c.push_back({"icosphere with a degenerate face", sphere, 0});
    return c;
}

// ---- tests ------------------------------------------------------------------------------------

TEST(PNExport, Float64DataReEvaluatesToTheTessellationBitForBit) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        PNExportOptions o;
        o.float64 = true;
        o.crease_angle_deg = c.crease;
        const PNData d = parse(pn_export_bytes(c.base, o));
        const std::size_t nondegenerate = std::size_t(std::count_if(
            c.base.triangles.begin(), c.base.triangles.end(), [](const Triangle& t) { return !is_degenerate(t); }));
        ASSERT_EQ(d.patches.size(), nondegenerate);
        ASSERT_EQ(d.vertices.size(), c.base.num_vertices());
        if (c.crease > 0) {
            std::size_t flagged = 0;
            for (const Patch& p : d.patches) flagged += std::popcount(p.flags);
            EXPECT_GT(flagged, 0u) << "a cube keeps its crease edges";
        }
        for (int N : {1, 2, 3, 5, 8}) {
            const TriangleMesh tess = tessellate(c.base, N, 1, c.crease);
            const auto mine = evaluate<double>(d, N);
            const auto grid = tessellation_grid(tess, d.patches.size(), N);
            std::size_t points = 0, differ = 0, differ32 = 0;
            for (std::size_t f = 0; f < grid.size(); ++f)
                for (std::size_t g = 0; g < grid[f].size(); ++g, ++points) {
                    const Vec3 p = tess.positions[grid[f][g]], n = tess.normals[grid[f][g]];
                    const std::array<double, 6> ref{p.x, p.y, p.z, n.x, n.y, n.z};
                    for (int k = 0; k < 6; ++k) {
                        differ += std::bit_cast<std::uint64_t>(mine[f][g][std::size_t(k)]) != std::bit_cast<std::uint64_t>(ref[std::size_t(k)]);
                        differ32 += std::bit_cast<std::uint32_t>(float(mine[f][g][std::size_t(k)])) !=
                                    std::bit_cast<std::uint32_t>(float(ref[std::size_t(k)]));
                    }
                }
            EXPECT_EQ(points, d.patches.size() * std::size_t((N + 1) * (N + 2) / 2));
            EXPECT_EQ(differ, 0u) << "N = " << N << ": scalars differing in any bit of the float64";
            EXPECT_EQ(differ32, 0u) << "N = " << N << ": scalars differing as float32";
        }
    }
}

TEST(PNExport, Float32DataEvaluatedInFloatIsTheTessellationWithinFloatRounding) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        PNExportOptions o;
        o.crease_angle_deg = c.crease;
        const std::string bytes = pn_export_bytes(c.base, o);
        const PNData d = parse(bytes);
        EXPECT_FALSE(d.float64);
        const double diag = bounding_box(c.base.positions).diagonal();
        const int N = 6;
        const TriangleMesh tess = tessellate(c.base, N, 1, c.crease);
        const auto mine = evaluate<float>(d, N);
        const auto grid = tessellation_grid(tess, d.patches.size(), N);
        double worst_p = 0, worst_n = 0;
        for (std::size_t f = 0; f < grid.size(); ++f)
            for (std::size_t g = 0; g < grid[f].size(); ++g) {
                const auto& m = mine[f][g];
                const Vec3 p = tess.positions[grid[f][g]], n = tess.normals[grid[f][g]];
                worst_p = std::max(worst_p, norm(Vec3{m[0], m[1], m[2]} - p));
                worst_n = std::max(worst_n, norm(Vec3{m[3], m[4], m[5]} - n));
            }
        // float32 carries 24 bits: a few roundings of coordinates of the size of the mesh.
        EXPECT_LT(worst_p, 1e-6 * diag);
        EXPECT_LT(worst_n, 1e-5);
        EXPECT_GT(worst_p, 0.0) << "float data that matched doubles exactly would mean the export kept no float32";
    }
}

TEST(PNExport, HeaderDescribesTheBodyAndBadInputIsRefused) {
    TriangleMesh m = shapes::icosphere(1);
    m.normals = angle_weighted_normals(m);
    const std::string bytes = pn_export_bytes(m);
    const PNData d = parse(bytes);
    EXPECT_EQ(d.header["format"], "pnsimp-pn");
    EXPECT_EQ(d.header["version"], 1);
    EXPECT_EQ(d.header["byte_order"], "little-endian");
    EXPECT_EQ(d.header["vertex_count"].get<std::size_t>(), m.num_vertices());
    EXPECT_EQ(d.header["face_count"].get<std::size_t>(), m.num_faces());
    EXPECT_EQ(bytes.size(), d.header["faces"]["offset"].get<std::size_t>() + m.num_faces() * (16 + 48 * 4));
    for (std::size_t f = 0; f < m.num_faces(); ++f) {
        EXPECT_EQ(d.patches[f].v, m.triangles[f]);
        EXPECT_EQ(d.patches[f].flags, 0u);
    }

    TriangleMesh no_normals = m;
    no_normals.normals.clear();
    EXPECT_THROW(pn_export_bytes(no_normals), Error);
    TriangleMesh huge = m;
    huge.positions[0].x = 1e300;  // beyond float32
    EXPECT_THROW(pn_export_bytes(huge), Error);
    PNExportOptions o64;
    o64.float64 = true;
    EXPECT_NO_THROW(pn_export_bytes(huge, o64));
    TriangleMesh all_degenerate = m;
    for (Triangle& t : all_degenerate.triangles) t[1] = t[0];
    EXPECT_THROW(pn_export_bytes(all_degenerate), Error);
}

TEST(PNExport, CliWritesTheExportAndRefusesWithoutLeavingFiles) {
    test::TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::torus(40, 20));
    const std::string base = "simplify '" + tmp.file("in.ply") + "' --faces 200 --no-measure -o '" + tmp.file("b.ply") + "' ";
    auto r = test::run_cli(base + "--pn-export '" + tmp.file("b.pn") + "' --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["pn_export"]["patches"].get<std::size_t>(), j["output_faces"].get<std::size_t>());
    const std::string bytes = test::read_text(tmp.file("b.pn"));
    EXPECT_EQ(j["pn_export"]["bytes"].get<std::size_t>(), bytes.size());
    const PNData d = parse(bytes);
    EXPECT_EQ(d.patches.size(), j["output_faces"].get<std::size_t>());
    // The exported patches are those of the written base mesh (read back: float32 positions).
    const TriangleMesh written = read_mesh(tmp.file("b.ply")).mesh;
    ASSERT_EQ(written.num_vertices(), d.vertices.size());
    for (std::size_t v = 0; v < written.num_vertices(); ++v)
        EXPECT_EQ(float(d.vertices[v][0]), float(written.positions[v].x));

    // Refusals leave nothing behind and touch nothing: an export into a missing folder is refused
    // before the work (the base mesh is not written either), and so is a malformed input.
    test::write_text(tmp.file("old.pn"), "keep");
    r = test::run_cli(base.substr(0, base.find(" -o ")) + " -o '" + tmp.file("c.ply") + "' --pn-export '" +
                      tmp.file("missing/c.pn") + "'");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("c.ply")));
    test::write_text(tmp.file("bad.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n");
    r = test::run_cli("simplify '" + tmp.file("bad.off") + "' --faces 1 -o '" + tmp.file("d.ply") + "' --pn-export '" +
                      tmp.file("old.pn") + "'");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(test::read_text(tmp.file("old.pn")), "keep");
    EXPECT_FALSE(std::filesystem::exists(tmp.file("d.ply")));
}

}  // namespace
}  // namespace pnsimp
