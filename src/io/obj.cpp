// Wavefront OBJ reader and writer. Own parser (not tinyobjloader) because that library reads a
// malformed number as 0 without a word and only warns (still returning success) on an index out
// of range; pnsimp must refuse both, naming the line (README, "Formats").
#include <algorithm>
#include <filesystem>
#include <istream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "io/formats.h"
#include "io/text_cursor.h"
#include "util/whole_file.h"

namespace pnsimp::io {

namespace {

// The reader over the text piece by piece: next_piece(piece) gives the next whole lines (false
// at the end), and `total` is the text's size. Every statement is one line, so the state kept
// between pieces is the mesh so far.
template <class NextPiece>
ReadResult read_obj_pieces(std::size_t total, const std::string& source, const std::string& base_dir,
                           const ReadProgress& progress, NextPiece&& next_piece) {
    ReadResult r;
    r.report.format = "obj";
    std::vector<Vec3> file_normals;
    std::vector<Vec2> file_uvs;
    std::vector<Rgba> file_colors;  // "v x y z r g b": per position, or none
    bool any_color = false;
    // Every polygon's corners (0-based; −1: none), resolved once the whole file is read
    // (forward references are checked at the end).
    struct Corner {
        std::uint32_t v;
        long long vt, vn;
    };
    std::vector<Corner> corners;
    std::vector<std::uint32_t> polygon_size, polygon_material, polygon_group;
    std::vector<std::pair<std::size_t, long long>> pending;  // (line, positive index) to check at end
    std::uint32_t material = UINT32_MAX, group = UINT32_MAX;
    std::size_t lines = 0, points = 0;
    // The rest of the line as one name (names may hold spaces).
    auto rest_of_line = [&](TextCursor& c) {
        std::string name;
        while (!c.at_line_end()) {
            const std::string_view t = c.token();
            if (t.empty()) break;
            if (!name.empty()) name += ' ';
            name += t;
        }
        return name;
    };
    // The index of a material or group name, added at its first use ("default" for none).
    auto named_index = [&](TextCursor& c, std::vector<std::string>& names) {
        std::string name = rest_of_line(c);
        if (name.empty()) name = "default";
        const auto it = std::find(names.begin(), names.end(), name);
        if (it != names.end()) return std::uint32_t(it - names.begin());
        names.push_back(name);
        return std::uint32_t(names.size() - 1);
    };

    std::size_t first_line = 1, before = 0;
    std::string_view piece;
    while (next_piece(piece)) {
        TextCursor c(piece, source, &progress, first_line, before, total);
        while (!c.at_end()) {
            c.skip_blanks();
            const std::string_view kw = c.token();
            if (kw == "v") {
                Vec3 p;
                p.x = c.number("x coordinate");
                p.y = c.number("y coordinate");
                p.z = c.number("z coordinate");
                r.mesh.positions.push_back(p);
                // The common extension "v x y z r g b": a vertex colour in [0, 1].
                if (!c.at_line_end()) {
                    const std::string_view t = c.token();
                    double red = 0;
                    if (!t.empty() && t[0] != '#' && TextCursor::parse_double(t, red)) {
                        const double green = c.number("colour green"), blue = c.number("colour blue");
                        file_colors.resize(r.mesh.positions.size(), Rgba{1, 1, 1, 1});
                        file_colors.back() = {float(red), float(green), float(blue), 1.0f};
                        any_color = true;
                    }
                }
            } else if (kw == "vn") {
                Vec3 n;
                n.x = c.number("normal x");
                n.y = c.number("normal y");
                n.z = c.number("normal z");
                file_normals.push_back(n);
            } else if (kw == "vt") {
                Vec2 t{c.number("texture u"), 0};
                const std::string_view tv = c.at_line_end() ? std::string_view{} : c.token();
                if (!tv.empty() && tv[0] != '#' && !TextCursor::parse_double(tv, t[1]))
                    c.fail("expected texture v, found '" + std::string(tv.substr(0, 40)) + "'");
                file_uvs.push_back(t);
            } else if (kw == "usemtl") {
                material = named_index(c, r.mesh.materials);
            } else if (kw == "mtllib") {
                // File names may hold spaces only when there is one: the rest of the line.
                const std::string name = rest_of_line(c);
                if (!name.empty()) {
                    const std::filesystem::path lib = std::filesystem::path(base_dir.empty() ? "." : base_dir) / name;
                    r.mesh.material_libraries.push_back(std::filesystem::absolute(lib).lexically_normal().string());
                }
            } else if (kw == "g" || kw == "o") {
                // Groups and objects alike name the faces that follow (the part they belong to).
                group = named_index(c, r.mesh.groups);
            } else if (kw == "l") {
                ++lines;
            } else if (kw == "p") {
                ++points;
            } else if (kw == "f" || kw == "fo") {
                std::size_t n = 0;
                for (;;) {
                    const std::string_view t = c.token();
                    if (t.empty()) break;
                    // v, v/vt, v//vn, v/vt/vn
                    const auto s1 = t.find('/');
                    long long vi, ti = 0, ni = 0;
                    bool has_t = false;
                    if (!TextCursor::parse_int(t.substr(0, s1), vi))
                        c.fail("bad face corner '" + std::string(t.substr(0, 40)) + "'");
                    if (s1 != std::string_view::npos) {
                        const auto s2 = t.find('/', s1 + 1);
                        const std::string_view tt = t.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
                        has_t = !tt.empty();
                        if (has_t && !TextCursor::parse_int(tt, ti))
                            c.fail("bad texture index in '" + std::string(t.substr(0, 40)) + "'");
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
                        if (vi > 0xffffffffll || vi > (long long)(total / 8) + nv)
                            c.fail("vertex index " + std::to_string(vi) + " out of range");
                        if (vi > nv) pending.emplace_back(c.line(), vi);
                        vi -= 1;
                    }
                    if (ti < 0) ti = (long long)file_uvs.size() + ti;
                    else ti -= 1;
                    if (has_t && (ti < 0 || ti >= (long long)file_uvs.size()))
                        c.fail("texture index in '" + std::string(t.substr(0, 40)) + "' out of range (" +
                               std::to_string(file_uvs.size()) + " texture coordinates so far)");
                    if (ni < 0) ni = (long long)file_normals.size() + ni;
                    else ni -= 1;
                    corners.push_back({std::uint32_t(vi), ti, ni});
                    ++n;
                }
                if (n < 3) c.fail("face with " + std::to_string(n) + " corner(s); a face needs at least 3");
                polygon_size.push_back(std::uint32_t(n));
                polygon_material.push_back(material);
                polygon_group.push_back(group);
            }
            // Every other statement (s, comments, ...) holds nothing a mesh keeps.
            c.skip_line();
        }
        first_line = c.line();
        before += piece.size();
    }
    for (const auto& [line, vi] : pending)
        if (vi > (long long)r.mesh.positions.size())
            throw Error(ErrorKind::InvalidMesh, source + ": line " + std::to_string(line) + ": vertex index " +
                                                    std::to_string(vi) + " out of range (" +
                                                    std::to_string(r.mesh.positions.size()) + " vertices)");
    if (lines) r.report.dropped.push_back(std::to_string(lines) + " polylines (l)");
    if (points) r.report.dropped.push_back(std::to_string(points) + " point statements (p)");

    // Texture coordinates are per corner in OBJ and per vertex here: a position used with several
    // of them (a seam) becomes one vertex per pair. Normals are not split that way: a normal per
    // corner that differs at a vertex (flat or hard-edged shading) is geometry the simplifier
    // decides itself, so such normals are left out, with a line saying so.
    const bool uvs = std::any_of(corners.begin(), corners.end(), [](const Corner& k) { return k.vt >= 0; });
    std::vector<std::uint32_t> vertex_of(corners.size());
    if (any_color) file_colors.resize(r.mesh.positions.size(), Rgba{1, 1, 1, 1});
    if (!uvs) {
        // One vertex per position, in the file's order (unreferenced ones too).
        for (std::size_t k = 0; k < corners.size(); ++k) vertex_of[k] = corners[k].v;
        if (any_color) r.mesh.colors = std::move(file_colors);
    } else {
        const std::vector<Vec3> positions = std::move(r.mesh.positions);
        r.mesh.positions.clear();
        std::unordered_map<std::uint64_t, std::uint32_t> made;
        for (std::size_t k = 0; k < corners.size(); ++k) {
            const Corner& at = corners[k];
            const std::uint64_t key = std::uint64_t(at.v) << 32 | std::uint64_t(std::uint32_t(at.vt + 1));
            const auto [it, fresh] = made.emplace(key, std::uint32_t(r.mesh.positions.size()));
            if (fresh) {
                r.mesh.positions.push_back(positions[at.v]);
                r.mesh.uvs.push_back(at.vt >= 0 ? file_uvs[std::size_t(at.vt)] : Vec2{0, 0});
                if (any_color) r.mesh.colors.push_back(file_colors[at.v]);
            }
            vertex_of[k] = it->second;
        }
    }
    // Per-corner normals become per-vertex normals when they agree at every vertex.
    const std::size_t nv = r.mesh.positions.size();
    if (!file_normals.empty()) {
        std::vector<long long> normal_of(nv, -1);
        bool all = true, agree = true;
        for (std::size_t k = 0; k < corners.size(); ++k) {
            const long long ni = corners[k].vn;
            if (ni < 0 || ni >= (long long)file_normals.size()) {
                all = false;
                break;
            }
            long long& slot = normal_of[vertex_of[k]];
            if (slot == -1) slot = ni;
            else if (slot != ni && !(file_normals[std::size_t(slot)] == file_normals[std::size_t(ni)])) agree = false;
        }
        if (!all) {
            r.report.dropped.push_back("normals (vn): not every face corner names one");
        } else if (!agree) {
            r.report.dropped.push_back("normals (vn): they differ between faces at a vertex (hard edges; simplify finds its own)");
        } else {
            r.mesh.normals.assign(nv, Vec3{0, 0, 1});  // unreferenced vertex or zero normal: +z
            for (std::size_t v = 0; v < nv; ++v)
                if (normal_of[v] >= 0) {
                    const Vec3 n = normalized(file_normals[std::size_t(normal_of[v])]);
                    if (squared_norm(n) > 0) r.mesh.normals[v] = n;
                }
        }
    }
    // Faces, fan-triangulated, each with its polygon's material.
    // The faces before the first usemtl (or g/o) get a "default" of their own.
    auto name_the_unnamed = [](std::vector<std::string>& names, std::vector<std::uint32_t>& index) {
        if (names.empty() || std::find(index.begin(), index.end(), UINT32_MAX) == index.end()) return;
        names.push_back("default");
        for (auto& i : index)
            if (i == UINT32_MAX) i = std::uint32_t(names.size() - 1);
    };
    const bool materials = !r.mesh.materials.empty(), groups = !r.mesh.groups.empty();
    name_the_unnamed(r.mesh.materials, polygon_material);
    name_the_unnamed(r.mesh.groups, polygon_group);
    std::vector<std::uint32_t> ids;
    for (std::size_t p = 0, k = 0; p < polygon_size.size(); k += polygon_size[p], ++p) {
        ids.assign(vertex_of.begin() + std::ptrdiff_t(k), vertex_of.begin() + std::ptrdiff_t(k + polygon_size[p]));
        add_polygon(r.mesh, ids.data(), ids.size(), r.report);
        if (materials) r.mesh.face_materials.resize(r.mesh.triangles.size(), polygon_material[p]);
        if (groups) r.mesh.face_groups.resize(r.mesh.triangles.size(), polygon_group[p]);
    }
    return r;
}

}  // namespace

ReadResult read_obj(std::string_view data, const std::string& source, const std::string& base_dir,
                    const ReadProgress& progress) {
    bool given = false;
    return read_obj_pieces(data.size(), source, base_dir, progress, [&](std::string_view& piece) {
        piece = data;
        return !std::exchange(given, true);
    });
}

ReadResult read_obj_stream(std::istream& in, std::size_t total, const std::string& path, const std::string& base_dir,
                           const ReadProgress& progress) {
    std::string lines, rest;  // the piece's whole lines, and the start of the line after them
    std::size_t left = total;  // (what is cleared for a read is at most what is left: a small file clears little)
    return read_obj_pieces(total, path, base_dir, progress, [&](std::string_view& piece) {
        lines.swap(rest);
        rest.clear();
        while (in) {
            const std::size_t had = lines.size(), slab = std::clamp<std::size_t>(left, 1, kStreamSlab);
            lines.resize(had + slab);
            in.read(lines.data() + had, std::streamsize(slab));
            const std::size_t got = std::size_t(in.gcount());
            lines.resize(had + got);
            left -= std::min(left, got);
            if (const std::size_t nl = lines.rfind('\n'); nl != std::string::npos) {
                rest.assign(lines, nl + 1);
                lines.resize(nl + 1);
                break;
            }
        }
        piece = lines;
        return !lines.empty();
    });
}

std::string write_obj(const TriangleMesh& mesh, const WriteOptions& options, const std::string& output_dir) {
    std::string out;
    out.reserve(mesh.positions.size() * 40 + mesh.triangles.size() * 30);
    out += "# written by pnsimp\n";
    // Material libraries named from the output's folder, so that they (and the textures they
    // name, relative to themselves) resolve from where the file is.
    for (const std::string& lib : mesh.material_libraries) {
        std::error_code ec;
        const std::filesystem::path rel = std::filesystem::relative(lib, output_dir.empty() ? "." : output_dir, ec);
        out += "mtllib " + (ec || rel.empty() ? lib : rel.generic_string()) + "\n";
    }
    const bool normals = options.write_normals && mesh.has_normals();
    const bool uvs = !mesh.uvs.empty(), colors = !mesh.colors.empty();
    auto vec = [&](const char* kw, const Vec3& p) {
        out += kw;
        for (int k = 0; k < 3; ++k) {
            out += ' ';
            append_number(out, p[k]);
        }
    };
    WriteCheckpoints check(options, mesh.positions.size() + mesh.uvs.size() + (normals ? mesh.normals.size() : 0) +
                                             mesh.triangles.size());
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        check.item();
        vec("v", mesh.positions[v]);
        if (colors)
            for (int k = 0; k < 3; ++k) {
                out += ' ';
                append_number(out, double(mesh.colors[v][std::size_t(k)]));
            }
        out += '\n';
    }
    for (const Vec2& t : mesh.uvs) {
        check.item();
        out += "vt ";
        append_number(out, t[0]);
        out += ' ';
        append_number(out, t[1]);
        out += '\n';
    }
    if (normals)
        for (const Vec3& n : mesh.normals) {
            check.item();
            vec("vn", n);
            out += '\n';
        }
    std::uint32_t material = UINT32_MAX, group = UINT32_MAX;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        check.item();
        if (!mesh.face_groups.empty() && mesh.face_groups[f] != group) {
            group = mesh.face_groups[f];
            out += "g " + mesh.groups[group] + "\n";
        }
        if (!mesh.face_materials.empty() && mesh.face_materials[f] != material) {
            material = mesh.face_materials[f];
            out += "usemtl " + mesh.materials[material] + "\n";
        }
        out += 'f';
        for (auto v : mesh.triangles[f]) {
            const std::string i = std::to_string(v + 1);
            out += ' ';
            out += i;
            if (uvs || normals) {
                out += '/';
                if (uvs) out += i;
                if (normals) {
                    out += '/';
                    out += i;
                }
            }
        }
        out += '\n';
    }
    return out;
}

}  // namespace pnsimp::io
