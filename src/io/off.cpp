// Object File Format (OFF, and NOFF/COFF/CNOFF headers) reader and writer, ASCII.
#include <string>

#include "io/formats.h"
#include "io/text_cursor.h"
#include "util/huge_page_allocator.h"

namespace pnsimp::io {

ReadResult read_off(std::string_view data, const std::string& source, const ReadProgress& progress) {
    ReadResult r;
    r.report.format = "off";
    TextCursor c(data, source, &progress);
    std::string_view head = c.any_token(true);
    if (head.size() < 3 || head.substr(head.size() - 3) != "OFF")
        c.fail("not an OFF file (first word is '" + std::string(head.substr(0, 20)) + "', expected OFF)");
    const std::string_view prefix = head.substr(0, head.size() - 3);
    bool has_normals = false, has_color = false;
    for (char ch : prefix) {
        if (ch == 'N') has_normals = true;
        else if (ch == 'C') has_color = true;
        else if (ch == 'S' || ch == 'T') c.fail("texture-coordinate OFF variants (" + std::string(head) + ") are not supported");
        else c.fail("unknown OFF variant '" + std::string(head) + "'");
    }
    (void)has_color;  // colour fields are skipped with the rest of the vertex line
    const long long nv = c.integer("vertex count", true, true);
    const long long nf = c.integer("face count", true, true);
    c.integer("edge count", true, true);
    if (nv < 0 || nf < 0) c.fail("negative element count");
    // Each vertex needs at least 6 bytes ("0 0 0\n"), each face 8: refuse impossible headers
    // before allocating for them.
    if ((unsigned long long)nv > c.remaining() / 6 + 1 || (unsigned long long)nf > c.remaining() / 8 + 1)
        c.fail("header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
               " faces, more than the file can hold (truncated?)");
    resize_on_huge_pages(r.mesh.positions, std::size_t(nv));  // on huge pages: see ply.cpp
    if (has_normals) resize_on_huge_pages(r.mesh.normals, std::size_t(nv));
    c.skip_line();
    for (long long i = 0; i < nv; ++i) {
        c.skip_space(true);
        if (c.at_end()) c.fail("file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices (truncated)");
        Vec3& p = r.mesh.positions[std::size_t(i)];
        p.x = c.number("x coordinate");
        p.y = c.number("y coordinate");
        p.z = c.number("z coordinate");
        if (has_normals) {
            Vec3& n = r.mesh.normals[std::size_t(i)];
            n.x = c.number("normal x");
            n.y = c.number("normal y");
            n.z = c.number("normal z");
            n = normalized(n);
            if (squared_norm(n) == 0) n = {0, 0, 1};
        }
        c.skip_line();
    }
    std::vector<std::uint32_t> corners;
    for (long long f = 0; f < nf; ++f) {
        c.skip_space(true);
        if (c.at_end()) c.fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces (truncated)");
        const long long n = c.integer("face corner count");
        if (n < 3) c.fail("face with " + std::to_string(n) + " corner(s); a face needs at least 3");
        if ((unsigned long long)n > c.remaining()) c.fail("face claims " + std::to_string(n) + " corners");
        corners.resize(std::size_t(n));
        for (long long k = 0; k < n; ++k) {
            const long long v = c.integer("vertex index");
            if (v < 0 || v >= nv)
                throw Error(ErrorKind::InvalidMesh, source + ": line " + std::to_string(c.line()) + ": vertex index " +
                                                        std::to_string(v) + " out of range (" + std::to_string(nv) +
                                                        " vertices)");
            corners[std::size_t(k)] = std::uint32_t(v);
        }
        add_polygon(r.mesh, corners.data(), corners.size(), r.report);
        c.skip_line();  // optional face colour
    }
    return r;
}

std::string write_off(const TriangleMesh& mesh, const WriteOptions& options) {
    const bool normals = options.write_normals && mesh.has_normals();
    std::string out = normals ? "NOFF\n" : "OFF\n";
    out += std::to_string(mesh.positions.size()) + " " + std::to_string(mesh.triangles.size()) + " 0\n";
    WriteCheckpoints check(options, mesh.positions.size() + mesh.triangles.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        check.item();
        for (int k = 0; k < 3; ++k) {
            if (k) out += ' ';
            append_number(out, mesh.positions[i][k]);
        }
        if (normals)
            for (int k = 0; k < 3; ++k) {
                out += ' ';
                append_number(out, mesh.normals[i][k]);
            }
        out += '\n';
    }
    for (const Triangle& t : mesh.triangles) {
        check.item();
        out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
    }
    return out;
}

}  // namespace pnsimp::io
