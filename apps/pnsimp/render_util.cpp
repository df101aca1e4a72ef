// Helpers shared by pnsimp render and pnsimp figure.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/render.h"
#include "pnsimp/simplify.h"
#include "render_util.h"

namespace pnsimp::cli {


void require_png(const std::string& path) {
    const std::string ext = std::filesystem::path(path).extension().string();
    std::string lower(ext);
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (lower != ".png") throw Error(ErrorKind::InvalidArgument, path + ": the output must be a .png file");
}

std::array<int, 2> parse_size(const std::string& s) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
        w > 8192 || h > 8192)
        throw Error(ErrorKind::InvalidArgument, "--size/--panel-size: expected WxH with 16..8192 pixels a side, got '" + s + "'");
    return {w, h};
}

std::array<std::uint8_t, 3> parse_color(const std::string& s) {
    if (s == "white") return {255, 255, 255};
    if (s == "black") return {0, 0, 0};
    if (s == "grey" || s == "gray") return {128, 128, 128};
    unsigned r = 0, g = 0, b = 0;
    char extra = 0;
    if (s.size() == 7 && s[0] == '#' && std::sscanf(s.c_str() + 1, "%2x%2x%2x%c", &r, &g, &b, &extra) == 3)
        return {std::uint8_t(r), std::uint8_t(g), std::uint8_t(b)};
    throw Error(ErrorKind::InvalidArgument, "--background: expected white, black, grey or #rrggbb, got '" + s + "'");
}

View parse_view(const std::string& s) {
    if (s == "front") return View::Front;
    if (s == "back") return View::Back;
    if (s == "left") return View::Left;
    if (s == "right") return View::Right;
    if (s == "top") return View::Top;
    if (s == "bottom") return View::Bottom;
    if (s == "iso") return View::Iso;
    return View::Auto;
}

// The mesh as read, with normals: the file's, or angle-weighted ones.
TriangleMesh load(const std::string& path) {
    ReadResult r = read_mesh(path);
    if (!r.mesh.has_normals()) r.mesh.normals = angle_weighted_normals(r.mesh);
    return std::move(r.mesh);
}

// Each face split linearly into s² triangles (unindexed; normals interpolated if any): points to colour a flat mesh's
// face interiors by their own distance, not only at its vertices.
TriangleMesh subdivide_flat(const TriangleMesh& m, int s) {
    TriangleMesh out;
    const std::size_t S = std::size_t(std::max(1, s)), per = (S + 1) * (S + 2) / 2;
    const bool normals = m.has_normals();
    out.positions.reserve(m.triangles.size() * per);
    out.triangles.reserve(m.triangles.size() * S * S);
    for (const Triangle& t : m.triangles) {
        const Vec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
        const auto base = std::uint32_t(out.positions.size());
        auto id = [&](std::size_t i, std::size_t j) { return base + std::uint32_t(j * (S + 1) - j * (j - 1) / 2 + i); };
        for (std::size_t j = 0; j <= S; ++j)
            for (std::size_t i = 0; i + j <= S; ++i) {
                const double u = double(i) / double(S), v = double(j) / double(S);
                out.positions.push_back((1 - u - v) * a + u * b + v * c);
                if (normals)
                    out.normals.push_back(normalized((1 - u - v) * m.normals[t[0]] + u * m.normals[t[1]] + v * m.normals[t[2]]));
            }
        for (std::size_t j = 0; j < S; ++j)
            for (std::size_t i = 0; i + j < S; ++i) {
                out.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
                if (i + j + 1 < S) out.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
            }
    }
    return out;
}

// Distance of every vertex of `m` to the reference surface, in % of `diagonal`.
std::vector<float> vertex_error_percent(const TriangleMesh& m, const SurfaceIndex& ref, double diagonal) {
    std::vector<float> d(m.positions.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = float(100 * ref.closest(m.positions[i]).distance / diagonal);
    return d;
}

float max_of(const std::vector<float>& v) { return v.empty() ? 0.f : *std::max_element(v.begin(), v.end()); }

}  // namespace pnsimp::cli
