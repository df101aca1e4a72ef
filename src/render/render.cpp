// Headless rendering through Mesa's OSMesa (OpenGL 1.x vertex arrays into a memory buffer).
// Vertices are projected on the CPU with the orthographic Camera (so tests can project points the
// same way) and shaded there (two-sided Blinn–Phong per vertex, Gouraud-interpolated by GL);
// GL does the rasterization, depth test and line drawing.
#define STB_EASY_FONT_IMPLEMENTATION
#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "pnsimp/errors.h"
#include "pnsimp/render.h"
#include "pnsimp/pn_surface.h"
#include "render/osmesa_library.h"

#ifdef PNSIMP_SANITIZE_BUILD
// Mesa's OSMesa keeps the framebuffer objects it makes in OSMesaMakeCurrent (about 100 bytes a
// call, never freed); LeakSanitizer must not count that against us. Any binary that links the
// renderer picks this up.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
#endif

namespace pnsimp {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct ContextDeleter {
    const OsMesaLibrary& gl;
    void operator()(osmesa_context* c) const { gl.DestroyContext(c); }
};

struct GLVertex {
    float x, y, z;
    std::uint8_t rgba[4];
};
static_assert(sizeof(GLVertex) == 16, "stb_easy_font's vertex layout");

// A point in the GL vertex: pixel coordinates as Camera::project gives them, depth along
// `to_viewer` (the camera's toward_viewer(), computed once by the caller).
void place(GLVertex& g, const Camera& cam, const Vec3& to_viewer, const Vec3& p) {
    const auto xy = cam.project(p);
    g.x = float(xy[0]);
    g.y = float(xy[1]);
    g.z = float(dot(p - cam.center, to_viewer));
}

int text_scale(int width) { return width >= 400 ? 2 : 1; }
int line_height(int width) { return 12 * text_scale(width); }
// Pixels kept free on the right for the colour bar and its numbers ("1.23e+04" fits).
int bar_strip(int width) { return 45 + 45 * text_scale(width); }

// Text through stb_easy_font: quads in pixel coordinates (y down), scaled about (x, y).
void draw_text(const OsMesaLibrary& gl, const std::string& text, float x, float y, int scale, std::array<std::uint8_t, 3> color) {
    std::vector<char> s(text.begin(), text.end());
    s.push_back('\0');
    std::vector<GLVertex> buf(4 * 4 * (text.size() + 1) * 16);  // generous: ≤ ~50 quads per glyph
    std::uint8_t c[4] = {color[0], color[1], color[2], 255};
    const int quads = stb_easy_font_print(0, 0, s.data(), c, buf.data(), int(buf.size() * sizeof(GLVertex)));
    for (int i = 0; i < 4 * quads; ++i) {
        buf[std::size_t(i)].x = x + float(scale) * buf[std::size_t(i)].x;
        buf[std::size_t(i)].y = y + float(scale) * buf[std::size_t(i)].y;
    }
    gl.VertexPointer(3, GL_FLOAT, sizeof(GLVertex), &buf[0].x);
    gl.ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(GLVertex), buf[0].rgba);
    gl.DrawArrays(GL_QUADS, 0, 4 * quads);
}

int text_width(const std::string& text) {
    std::vector<char> s(text.begin(), text.end());
    s.push_back('\0');
    return stb_easy_font_width(s.data());
}

std::string short_number(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", x);
    return b;
}


}  // namespace

std::array<double, 2> Camera::project(const Vec3& p) const {
    const Vec3 d = p - center;
    return {cx + scale * dot(d, right), cy - scale * dot(d, up)};
}

std::array<std::uint8_t, 3> heat_color(double t) {
    static constexpr double stops[5][3] = {{40, 60, 200}, {40, 170, 230}, {60, 200, 90}, {245, 210, 40}, {220, 40, 30}};
    if (!(t > 0)) t = 0;  // also NaN
    if (t > 1) t = 1;
    const double x = t * 4;
    const int i = std::min(3, int(x));
    const double f = x - i;
    std::array<std::uint8_t, 3> c{};
    for (int k = 0; k < 3; ++k) c[std::size_t(k)] = std::uint8_t(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
    return c;
}

namespace {

// Pixels kept for the caption (top), the colour bar (right) and its label (bottom).
struct Layout {
    int top = 0, right = 0, bottom = 0;
};
Layout layout_of(const RenderOptions& o) {
    const bool bar = o.color == ColorMode::Scalar;
    Layout l;
    l.top = o.caption.empty() ? 0 : int(o.caption.size()) * line_height(o.width) + 6;
    l.right = bar ? bar_strip(o.width) : 0;
    l.bottom = bar && !o.scalar_label.empty() ? line_height(o.width) + 4 : 0;
    return l;
}

Camera frame_view(const TriangleMesh& mesh, int width, int height, View view, int top, int right_strip, double margin) {
    Vec3 d{0, 0, 1}, up0{0, 1, 0};
    switch (view) {
        case View::Front: break;
        case View::Back: d = {0, 0, -1}; break;
        case View::Left: d = {-1, 0, 0}; break;
        case View::Right: d = {1, 0, 0}; break;
        case View::Top: d = {0, 1, 0}, up0 = {0, 0, -1}; break;
        case View::Bottom: d = {0, -1, 0}, up0 = {0, 0, 1}; break;
        case View::Iso: d = normalized(Vec3{1, 1, 1}); break;
        case View::Auto: {
            const double az = 30 * kPi / 180, el = 20 * kPi / 180;
            d = {std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
            break;
        }
    }
    Camera c;
    c.right = normalized(cross(up0, d));
    c.up = cross(d, c.right);
    // Extents over the vertices that faces use (stray vertices do not shrink the picture).
    std::vector<char> used(mesh.positions.size(), 0);
    for (const Triangle& t : mesh.triangles)
        for (std::uint32_t v : t)
            if (v < used.size()) used[v] = 1;
    if (mesh.triangles.empty()) std::fill(used.begin(), used.end(), 1);
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3& p = mesh.positions[i];
        if (!used[i] || !is_finite(p)) continue;
        const double q[3] = {dot(p, c.right), dot(p, c.up), dot(p, d)};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
    }
    if (!(lo[0] <= hi[0])) throw Error(ErrorKind::InvalidMesh, "render: the mesh has no finite vertex");
    const double W = std::max(1, width - right_strip), H = std::max(1, height - top);
    const double m = margin * std::min(W, H);
    const double ex = hi[0] - lo[0], ey = hi[1] - lo[1];
    const double extent = std::max({ex, ey, hi[2] - lo[2]});
    const double sx = ex > 0 ? (W - 2 * m) / ex : HUGE_VAL, sy = ey > 0 ? (H - 2 * m) / ey : HUGE_VAL;
    c.scale = std::min(sx, sy);
    if (!std::isfinite(c.scale)) c.scale = 1;  // a single point
    const Vec3 mid = 0.5 * (lo[0] + hi[0]) * c.right + 0.5 * (lo[1] + hi[1]) * c.up + 0.5 * (lo[2] + hi[2]) * d;
    c.center = mid;
    c.cx = W / 2;
    c.cy = top + H / 2;
    // Depth range with room for other meshes framed by this camera (a PN surface bulges).
    const double pad = 0.5 * extent + 1e-9 * (1 + std::abs(lo[2]) + std::abs(hi[2]));
    c.depth_min = -0.5 * (hi[2] - lo[2]) - pad;
    c.depth_max = 0.5 * (hi[2] - lo[2]) + pad;
    c.valid = true;
    return c;
}

}  // namespace

Camera frame_camera(const TriangleMesh& mesh, const RenderOptions& o) {
    const Layout l = layout_of(o);
    return frame_view(mesh, o.width, o.height - l.bottom, o.view, l.top, l.right, 0.04);
}

namespace {

// The surface's vertices as drawn: positions projected, colours shaded on the CPU, and the
// triangles' indices. Flat shading draws each face with its own three corners and its normal.
void draw_surface(const OsMesaLibrary& gl, const TriangleMesh& mesh, const RenderOptions& o, const Camera& cam) {
    const bool bar = o.color == ColorMode::Scalar;
    const std::size_t nv_in = mesh.positions.size();
    std::vector<Vec3> pos, nrm;
    std::vector<float> val;
    std::vector<GLuint> idx;
    idx.reserve(3 * mesh.triangles.size());
    auto face_ok = [&](const Triangle& t) {
        return t[0] < nv_in && t[1] < nv_in && t[2] < nv_in && is_finite(mesh.positions[t[0]]) &&
               is_finite(mesh.positions[t[1]]) && is_finite(mesh.positions[t[2]]);
    };
    if (o.flat_shading) {
        for (const Triangle& t : mesh.triangles) {
            if (!face_ok(t)) continue;
            const Vec3 n = normalized(cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]));
            for (std::uint32_t v : t) {
                idx.push_back(GLuint(pos.size()));
                pos.push_back(mesh.positions[v]);
                nrm.push_back(n);
                if (bar) val.push_back(o.scalar[v]);
            }
        }
    } else {
        pos = mesh.positions;
        nrm = mesh.has_normals() ? mesh.normals : angle_weighted_normals(mesh);
        if (bar) val = o.scalar;
        for (const Triangle& t : mesh.triangles)
            if (face_ok(t)) idx.insert(idx.end(), {t[0], t[1], t[2]});
    }
    const Vec3 to_viewer = cam.toward_viewer();
    const Vec3 light = normalized(-0.35 * cam.right + 0.5 * cam.up + 0.8 * to_viewer);  // upper left, in front
    const Vec3 half = normalized(light + to_viewer);
    const std::size_t nv = pos.size();
    std::vector<GLVertex> verts(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        GLVertex& g = verts[i];
        place(g, cam, to_viewer, pos[i]);
        double base[3] = {200, 200, 200};
        if (o.color == ColorMode::Normals) {
            for (int k = 0; k < 3; ++k) base[k] = 255 * 0.5 * (1 + (&nrm[i].x)[k]);
        } else if (bar) {
            const double span = o.scalar_max - o.scalar_min;
            const auto c = heat_color(span > 0 ? (val[i] - o.scalar_min) / span : 0.0);
            for (int k = 0; k < 3; ++k) base[k] = c[std::size_t(k)];
        }
        double shade = 1, spec = 0;
        if (o.lighting) {
            const double nl = std::abs(dot(nrm[i], light)), nh = std::abs(dot(nrm[i], half));
            shade = 0.3 + 0.7 * nl;
            spec = 40 * std::pow(nh, 40);
        }
        for (int k = 0; k < 3; ++k) g.rgba[k] = std::uint8_t(std::clamp(std::lround(base[k] * shade + spec), 0L, 255L));
        g.rgba[3] = 255;
    }
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.PolygonOffset(1.0f, 2.0f);
    if (!verts.empty() && !idx.empty()) {
        gl.VertexPointer(3, GL_FLOAT, sizeof(GLVertex), &verts[0].x);
        gl.ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(GLVertex), verts[0].rgba);
        gl.DrawElements(GL_TRIANGLES, GLsizei(idx.size()), GL_UNSIGNED_INT, idx.data());
    }
    gl.Disable(GL_POLYGON_OFFSET_FILL);
}

void draw_wire(const OsMesaLibrary& gl, const RenderOptions& o, const Camera& cam) {
    if (o.wire.empty()) return;
    const Vec3 to_viewer = cam.toward_viewer();
    std::vector<GLVertex> lines(2 * o.wire.size());
    for (std::size_t s = 0; s < o.wire.size(); ++s)
        for (int k = 0; k < 2; ++k) {
            GLVertex& g = lines[2 * s + std::size_t(k)];
            place(g, cam, to_viewer, o.wire[s][std::size_t(k)]);
            g.rgba[0] = o.wire_color[0], g.rgba[1] = o.wire_color[1], g.rgba[2] = o.wire_color[2], g.rgba[3] = 255;
        }
    gl.LineWidth(1.0f);
    gl.VertexPointer(3, GL_FLOAT, sizeof(GLVertex), &lines[0].x);
    gl.ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(GLVertex), lines[0].rgba);
    gl.DrawArrays(GL_LINES, 0, GLsizei(lines.size()));
}

// Overlays: caption, colour bar, its label.
void draw_overlays(const OsMesaLibrary& gl, const RenderOptions& o, const Layout& lay) {
    const int W = o.width, H = o.height;
    gl.Disable(GL_DEPTH_TEST);
    const int ts = text_scale(W);
    const std::array<std::uint8_t, 3> ink =
        (o.background[0] + o.background[1] + o.background[2]) > 3 * 128 ? std::array<std::uint8_t, 3>{0, 0, 0}
                                                                         : std::array<std::uint8_t, 3>{255, 255, 255};
    for (std::size_t l = 0; l < o.caption.size(); ++l) draw_text(gl, o.caption[l], 6, float(4 + l * std::size_t(line_height(W))), ts, ink);
    if (o.color != ColorMode::Scalar) return;
    const float x1 = float(W - 12), x0 = x1 - 22;  // the bar at the right edge, its numbers to its left
    const float y0 = float(lay.top + 10 + 4 * ts), y1 = float(H - lay.bottom - 10 - 4 * ts);
    std::vector<GLVertex> q;
    const int steps = 64;
    for (int s = 0; s < steps; ++s) {
        const auto c0 = heat_color(1 - double(s) / steps);
        const float ya = y0 + (y1 - y0) * float(s) / steps, yb = y0 + (y1 - y0) * float(s + 1) / steps;
        for (auto [x, y] : {std::pair{x0, ya}, std::pair{x1, ya}, std::pair{x1, yb}, std::pair{x0, yb}})
            q.push_back({x, y, 0, {c0[0], c0[1], c0[2], 255}});
    }
    gl.VertexPointer(3, GL_FLOAT, sizeof(GLVertex), &q[0].x);
    gl.ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(GLVertex), q[0].rgba);
    gl.DrawArrays(GL_QUADS, 0, GLsizei(q.size()));
    for (const auto& [value, y] : {std::pair{o.scalar_max, y0}, std::pair{o.scalar_min, y1}}) {
        const std::string t = short_number(value);
        draw_text(gl, t, x0 - 6 - float(text_width(t) * ts), y - 3 * float(ts), ts, ink);
    }
    if (!o.scalar_label.empty()) {
        const float w = float(text_width(o.scalar_label) * ts);
        draw_text(gl, o.scalar_label, std::max(6.f, float(W) - w - 6), float(H - lay.bottom + 2), ts, ink);
    }
}

}  // namespace

RenderResult render(const TriangleMesh& mesh, const RenderOptions& o) {
    if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
        throw Error(ErrorKind::InvalidArgument,
                    "render: image size must be between 16 and 8192 pixels a side, got " + std::to_string(o.width) + "x" +
                        std::to_string(o.height));
    if (o.color == ColorMode::Scalar && o.scalar.size() != mesh.positions.size())
        throw Error(ErrorKind::InvalidArgument, "render: " + std::to_string(o.scalar.size()) + " scalar values for " +
                                                    std::to_string(mesh.positions.size()) + " vertices");
    const int W = o.width, H = o.height;
    RenderResult result;
    result.camera = o.camera.valid ? o.camera : frame_camera(mesh, o);
    const Camera& cam = result.camera;

    const OsMesaLibrary gl;
    std::unique_ptr<osmesa_context, ContextDeleter> ctx(gl.CreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr), ContextDeleter{gl});
    if (!ctx) throw Error(ErrorKind::InvalidArgument, "render: cannot create an OSMesa (off-screen OpenGL) context");
    std::vector<std::uint8_t> fb(std::size_t(W) * std::size_t(H) * 4);
    if (!gl.MakeCurrent(ctx.get(), fb.data(), GL_UNSIGNED_BYTE, W, H))
        throw Error(ErrorKind::InvalidArgument, "render: cannot bind the OSMesa buffer");

    gl.Viewport(0, 0, W, H);
    gl.MatrixMode(GL_PROJECTION);
    gl.LoadIdentity();
    gl.Ortho(0, W, H, 0, -cam.depth_max, -cam.depth_min);  // pixel coordinates, y down; z toward the viewer
    gl.MatrixMode(GL_MODELVIEW);
    gl.LoadIdentity();
    gl.ClearColor(o.background[0] / 255.f, o.background[1] / 255.f, o.background[2] / 255.f, 1.f);
    gl.ClearDepth(1.0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Disable(GL_LIGHTING);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_DITHER);
    gl.ShadeModel(GL_SMOOTH);
    gl.EnableClientState(GL_VERTEX_ARRAY);
    gl.EnableClientState(GL_COLOR_ARRAY);
    draw_surface(gl, mesh, o, cam);
    draw_wire(gl, o, cam);
    draw_overlays(gl, o, layout_of(o));
    gl.Finish();

    // OSMesa's buffer has its bottom row first; the image has the top row first.
    result.image.width = W;
    result.image.height = H;
    result.image.rgb.resize(std::size_t(W) * std::size_t(H) * 3);
    for (int y = 0; y < H; ++y) {
        const std::uint8_t* src = fb.data() + std::size_t(H - 1 - y) * std::size_t(W) * 4;
        std::uint8_t* dst = result.image.rgb.data() + std::size_t(y) * std::size_t(W) * 3;
        for (int x = 0; x < W; ++x) std::memcpy(dst + 3 * x, src + 4 * x, 3);
    }
    gl.MakeCurrent(nullptr, nullptr, 0, 0, 0);
    return result;
}

std::vector<std::array<Vec3, 2>> wire_segments(const TriangleMesh& base, int pn_factor, double crease_angle_deg) {
    const int N = std::max(1, pn_factor);
    return wire_segments(base, N, N > 1 ? tessellate(base, N, 0, crease_angle_deg) : base);
}

std::vector<std::array<Vec3, 2>> wire_segments(const TriangleMesh& base, int pn_factor, const TriangleMesh& tessellation) {
    const std::size_t N = std::size_t(std::max(1, pn_factor));
    const std::vector<Vec3>& P = tessellation.positions;
    const std::vector<std::uint32_t> paths = tessellation_edge_paths(base, int(N));
    std::vector<std::array<Vec3, 2>> seg;
    seg.reserve(paths.size());
    for (std::size_t e = 0; e + N < paths.size(); e += N + 1)
        for (std::size_t k = 0; k < N; ++k) seg.push_back({P[paths[e + k]], P[paths[e + k + 1]]});
    return seg;
}

Image compose_grid(const std::vector<Image>& images, int columns, std::array<std::uint8_t, 3> background) {
    Image out;
    if (images.empty() || columns < 1) return out;
    int cw = 0, ch = 0;
    for (const Image& im : images) cw = std::max(cw, im.width), ch = std::max(ch, im.height);
    const int cols = std::min<int>(columns, int(images.size()));
    const int rows = (int(images.size()) + cols - 1) / cols;
    out.width = cw * cols;
    out.height = ch * rows;
    out.rgb.resize(std::size_t(out.width) * std::size_t(out.height) * 3);
    for (std::size_t i = 0; i < out.rgb.size(); i += 3) std::memcpy(&out.rgb[i], background.data(), 3);
    for (std::size_t n = 0; n < images.size(); ++n) {
        const Image& im = images[n];
        const int ox = int(n % std::size_t(cols)) * cw, oy = int(n / std::size_t(cols)) * ch;
        for (int y = 0; y < im.height; ++y)
            std::memcpy(&out.rgb[3 * (std::size_t(oy + y) * std::size_t(out.width) + std::size_t(ox))],
                        &im.rgb[3 * std::size_t(y) * std::size_t(im.width)], 3 * std::size_t(im.width));
    }
    return out;
}

}  // namespace pnsimp
