// Bounding box, validation and angle-weighted vertex normals of TriangleMesh.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "pnsimp/errors.h"
#include "pnsimp/mesh.h"

namespace pnsimp {

double BoundingBox::diagonal() const { return norm(max - min); }

BoundingBox bounding_box(const std::vector<Vec3>& positions) {
    if (positions.empty()) return {};
    constexpr double inf = std::numeric_limits<double>::infinity();
    BoundingBox b{{inf, inf, inf}, {-inf, -inf, -inf}};
    for (const Vec3& p : positions) {
        for (int k = 0; k < 3; ++k) {
            b.min[k] = std::min(b.min[k], p[k]);
            b.max[k] = std::max(b.max[k], p[k]);
        }
    }
    return b;
}

void validate(const TriangleMesh& mesh, const std::string& source) {
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
        if (!is_finite(mesh.positions[i]))
            throw Error(ErrorKind::InvalidMesh,
                        source + ": vertex " + std::to_string(i + 1) + ": coordinate is NaN or infinite");
    const std::size_t nv = mesh.positions.size();
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        for (std::uint32_t v : mesh.triangles[f])
            if (v >= nv)
                throw Error(ErrorKind::InvalidMesh, source + ": face " + std::to_string(f + 1) +
                                                        ": vertex index " + std::to_string(v) +
                                                        " out of range (" + std::to_string(nv) +
                                                        " vertices)");
    if (!mesh.normals.empty()) {
        if (mesh.normals.size() != nv)
            throw Error(ErrorKind::InvalidMesh, source + ": " + std::to_string(mesh.normals.size()) +
                                                    " normals for " + std::to_string(nv) + " vertices");
        for (std::size_t i = 0; i < nv; ++i)
            if (!is_finite(mesh.normals[i]))
                throw Error(ErrorKind::InvalidMesh,
                            source + ": normal " + std::to_string(i + 1) + " is NaN or infinite");
    }
    auto per_vertex = [&](std::size_t count, const char* what) {
        if (count != 0 && count != nv)
            throw Error(ErrorKind::InvalidMesh, source + ": " + std::to_string(count) + " " + what + " for " +
                                                    std::to_string(nv) + " vertices");
    };
    per_vertex(mesh.uvs.size(), "texture coordinates");
    per_vertex(mesh.uvs1.size(), "second texture coordinates");
    per_vertex(mesh.colors.size(), "colours");
    for (const auto* uv : {&mesh.uvs, &mesh.uvs1})
        for (std::size_t i = 0; i < uv->size(); ++i)
            if (!std::isfinite((*uv)[i][0]) || !std::isfinite((*uv)[i][1]))
                throw Error(ErrorKind::InvalidMesh,
                            source + ": texture coordinate " + std::to_string(i + 1) + " is NaN or infinite");
    for (std::size_t i = 0; i < mesh.colors.size(); ++i)
        for (float x : mesh.colors[i])
            if (!std::isfinite(x))
                throw Error(ErrorKind::InvalidMesh, source + ": colour " + std::to_string(i + 1) + " is NaN or infinite");
    auto per_face = [&](const std::vector<std::uint32_t>& index, std::size_t names, const char* what) {
        if (index.empty()) return;
        if (index.size() != mesh.triangles.size())
            throw Error(ErrorKind::InvalidMesh, source + ": " + std::to_string(index.size()) + " face " + what + "s for " +
                                                    std::to_string(mesh.triangles.size()) + " faces");
        for (std::size_t f = 0; f < index.size(); ++f)
            if (index[f] >= names)
                throw Error(ErrorKind::InvalidMesh, source + ": face " + std::to_string(f + 1) + ": " + what + " " +
                                                        std::to_string(index[f]) + " out of range (" + std::to_string(names) +
                                                        " " + what + "s)");
    };
    per_face(mesh.face_materials, mesh.materials.size(), "material");
    per_face(mesh.face_groups, mesh.groups.size(), "group");
}

std::string describe_attributes(const TriangleMesh& m) {
    std::string s;
    auto add = [&](const std::string& w) {
        if (!s.empty()) s += ", ";
        s += w;
    };
    if (m.has_normals()) add("normals");
    if (!m.uvs.empty()) add("uv");
    if (!m.uvs1.empty()) add("uv1");
    if (!m.colors.empty()) add("colour");
    if (!m.materials.empty())
        add(std::to_string(m.materials.size()) + (m.materials.size() == 1 ? " material" : " materials"));
    if (!m.groups.empty()) add(std::to_string(m.groups.size()) + (m.groups.size() == 1 ? " group" : " groups"));
    return s.empty() ? "none" : s;
}

std::vector<Vec3> angle_weighted_normals(const TriangleMesh& mesh) {
    std::vector<Vec3> n(mesh.positions.size(), Vec3{});
    for (const Triangle& t : mesh.triangles) {
        if (is_degenerate(t)) continue;
        const Vec3& a = mesh.positions[t[0]];
        const Vec3& b = mesh.positions[t[1]];
        const Vec3& c = mesh.positions[t[2]];
        const Vec3 fn = normalized(cross(b - a, c - a));
        if (squared_norm(fn) == 0) continue;
        const Vec3* p[3] = {&a, &b, &c};
        for (int k = 0; k < 3; ++k) {
            const Vec3 e1 = normalized(*p[(k + 1) % 3] - *p[k]);
            const Vec3 e2 = normalized(*p[(k + 2) % 3] - *p[k]);
            const double angle = std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
            n[t[k]] += fn * angle;
        }
    }
    for (Vec3& v : n) {
        v = normalized(v);
        if (squared_norm(v) == 0) v = {0, 0, 1};
    }
    return n;
}

}  // namespace pnsimp
