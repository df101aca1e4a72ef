// Wavefront OBJ reader and writer. Own parser (not tinyobjloader) because that library reads a
// malformed number as 0 without a word and only warns (still returning success) on an index out
// of range; pnsimp must refuse both, naming the line (README, "Formats").
#include <string>
#include <vector>

#include "io/formats.h"
#include "io/text_cursor.h"

namespace pnsimp::io {

ReadResult read_obj(std::string_view data, const std::string& source) {
    ReadResult r;
    r.report.format = "obj";
    TextCursor c(data, source);
    std::vector<Vec3> file_normals;
    std::vector<long long> normal_of_vertex;  // index into file_normals, −1 none, −2 conflicting
    bool every_corner_has_normal = true;
    std::vector<std::uint32_t> corners;
    std::vector<long long> corner_normals;
    std::vector<std::size_t> face_lines;  // line of each polygon, for range errors
    std::vector<std::pair<std::size_t, long long>> pending;  // (line, positive index) to check at end

    while (!c.at_end()) {
        c.skip_blanks();
        const std::string_view kw = c.token();
        if (kw == "v") {
            Vec3 p;
            p.x = c.number("x coordinate");
            p.y = c.number("y coordinate");
            p.z = c.number("z coordinate");
            r.mesh.positions.push_back(p);
        } else if (kw == "vn") {
            Vec3 n;
            n.x = c.number("normal x");
            n.y = c.number("normal y");
            n.z = c.number("normal z");
            file_normals.push_back(n);
        } else if (kw == "f" || kw == "fo") {
            corners.clear();
            corner_normals.clear();
            for (;;) {
                const std::string_view t = c.token();
                if (t.empty()) break;
                // v, v/vt, v//vn, v/vt/vn
                const auto s1 = t.find('/');
                long long vi, ni = 0;
                if (!TextCursor::parse_int(t.substr(0, s1), vi))
                    c.fail("bad face corner '" + std::string(t.substr(0, 40)) + "'");
                if (s1 != std::string_view::npos) {
                    const auto s2 = t.find('/', s1 + 1);
                    if (s2 != std::string_view::npos && s2 + 1 < t.size() &&
                        !TextCursor::parse_int(t.substr(s2 + 1), ni))
                        c.fail("bad normal index in '" + std::string(t.substr(0, 40)) + "'");
                }
                const long long nv = (long long)r.mesh.positions.size();
                if (vi == 0) c.fail("vertex index 0 (OBJ indices start at 1)");
                if (vi < 0) {
                    if (-vi > nv) c.fail("relative vertex index " + std::to_string(vi) + " reaches before the first vertex");
                    vi = nv + vi;
                } else {
                    // A forward reference is checked at the end, but no file of this size can
                    // hold that many vertices (each takes at least "v 0 0 0\n").
                    if (vi > 0xffffffffll || vi > (long long)(data.size() / 8) + nv)
                        c.fail("vertex index " + std::to_string(vi) + " out of range");
                    if (vi > nv) pending.emplace_back(c.line(), vi);
                    vi -= 1;
                }
                if (ni < 0) ni = (long long)file_normals.size() + ni;
                else ni -= 1;
                corners.push_back(std::uint32_t(vi));
                corner_normals.push_back(ni);
            }
            if (corners.size() < 3)
                c.fail("face with " + std::to_string(corners.size()) + " corner(s); a face needs at least 3");
            for (std::size_t k = 0; k < corners.size(); ++k) {
                const long long ni = corner_normals[k];
                if (ni < 0 || ni >= (long long)file_normals.size() || corners[k] >= r.mesh.positions.size()) {
                    // no normal, or a vertex not read yet (forward reference): no per-vertex normals
                    every_corner_has_normal = false;
                    continue;
                }
                if (normal_of_vertex.size() <= corners[k]) normal_of_vertex.resize(corners[k] + 1, -1);
                long long& slot = normal_of_vertex[corners[k]];
                if (slot == -1) slot = ni;
                else if (slot >= 0 && slot != ni && !(file_normals[std::size_t(slot)] == file_normals[std::size_t(ni)])) slot = -2;
            }
            add_polygon(r.mesh, corners.data(), corners.size(), r.report);
        }
        // Every other statement (vt, o, g, s, usemtl, mtllib, l, p, comments) is not geometry.
        c.skip_line();
    }
    for (const auto& [line, vi] : pending)
        if (vi > (long long)r.mesh.positions.size())
            throw Error(ErrorKind::InvalidMesh, source + ": line " + std::to_string(line) + ": vertex index " +
                                                    std::to_string(vi) + " out of range (" +
                                                    std::to_string(r.mesh.positions.size()) + " vertices)");
    // Per-corner normals become per-vertex normals only when they agree at every vertex.
    if (!file_normals.empty() && every_corner_has_normal) {
        bool ok = normal_of_vertex.size() <= r.mesh.positions.size();
        std::vector<Vec3> n(r.mesh.positions.size(), Vec3{0, 0, 0});
        for (std::size_t v = 0; ok && v < normal_of_vertex.size(); ++v) {
            if (normal_of_vertex[v] == -2) ok = false;
            else if (normal_of_vertex[v] >= 0) n[v] = normalized(file_normals[std::size_t(normal_of_vertex[v])]);
        }
        if (ok) {
            for (Vec3& x : n)
                if (squared_norm(x) == 0) x = {0, 0, 1};  // unreferenced vertex or zero normal
            r.mesh.normals = std::move(n);
        }
    }
    return r;
}

std::string write_obj(const TriangleMesh& mesh, const WriteOptions& options) {
    std::string out;
    out.reserve(mesh.positions.size() * 40 + mesh.triangles.size() * 30);
    out += "# written by pnsimp\n";
    const bool normals = options.write_normals && mesh.has_normals();
    auto vec = [&](const char* kw, const Vec3& p) {
        out += kw;
        for (int k = 0; k < 3; ++k) {
            out += ' ';
            append_number(out, p[k]);
        }
        out += '\n';
    };
    for (const Vec3& p : mesh.positions) vec("v", p);
    if (normals)
        for (const Vec3& n : mesh.normals) vec("vn", n);
    for (const Triangle& t : mesh.triangles) {
        out += 'f';
        for (auto v : t) {
            const std::string i = std::to_string(v + 1);
            out += ' ';
            out += i;
            if (normals) {
                out += "//";
                out += i;
            }
        }
        out += '\n';
    }
    return out;
}

}  // namespace pnsimp::io
