// pnsimp render and pnsimp figure: pictures of meshes, their PN surfaces and their errors.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/features.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/render.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

namespace pnsimp::cli {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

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

}  // namespace

Command add_render(CLI::App& app) {
    auto* cmd = app.add_subcommand("render", "Render a mesh (or its PN surface) to PNG, headless");
    struct Opts {
        std::string in, out, size = "1024x768", view = "auto", color = "none", background = "white";
        std::vector<std::string> caption;
        bool wireframe = false, flat = false, no_lighting = false;
        int pn_factor = 1;
        double crease = 0, error_max = 0;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Mesh to render (a base mesh with normals for --pn-factor)")->required();
    cmd->add_option("-o,--output", o->out, "PNG to write")->required();
    cmd->add_option("--size", o->size, "Image size WxH")->capture_default_str();
    cmd->add_option("--view", o->view,
                    "front (+Z), back, left, right, top, bottom, iso, or auto (front turned 30° and raised 20°); "
                    "orthographic, +Y up")
        ->check(CLI::IsMember({"auto", "front", "back", "left", "right", "top", "bottom", "iso"}))
        ->capture_default_str();
    cmd->add_option("--color", o->color,
                    "none; normals (RGB = (n+1)/2); features (the paper's feature metric F, Fig. 6); "
                    "error:REF (each point's distance to mesh REF, % of REF's diagonal, with a colour bar)")
        ->capture_default_str();
    cmd->add_flag("--wireframe", o->wireframe, "Draw IN's edges over the surface (over the PN surface with --pn-factor)");
    cmd->add_option("--pn-factor", o->pn_factor, "Render IN's PN surface tessellated at this factor (IN needs normals)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    cmd->add_option("--crease-angle", o->crease, "With --pn-factor: the crease rule's angle in degrees (0 = off)")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--background", o->background, "white, black, grey or #rrggbb")->capture_default_str();
    cmd->add_option("--caption", o->caption, "A line of text at the top left (repeat for more lines)");
    cmd->add_flag("--flat-shading", o->flat, "One normal per face (shows the facets)");
    cmd->add_flag("--no-lighting", o->no_lighting, "Colours exactly as mapped, unshaded");
    cmd->add_option("--error-max", o->error_max, "With --color error: the top of the colour scale, % of diagonal (0 = the largest)")
        ->check(non_negative_number());
    return [=] {
        require_png(o->out);
        const auto [w, h] = parse_size(o->size);
        RenderOptions ro;
        ro.width = w;
        ro.height = h;
        ro.view = parse_view(o->view);
        ro.background = parse_color(o->background);
        ro.caption = o->caption;
        ro.flat_shading = o->flat;
        ro.lighting = !o->no_lighting;
        const auto t0 = Clock::now();
        ReadResult r = read_mesh(o->in);
        if (o->pn_factor > 1 && !r.mesh.has_normals())
            throw Error(ErrorKind::InvalidArgument, o->in + ": --pn-factor needs per-vertex normals in the file (they define the PN surface)");
        if (!r.mesh.has_normals()) r.mesh.normals = angle_weighted_normals(r.mesh);
        const TriangleMesh tessellated = o->pn_factor > 1 ? tessellate(r.mesh, o->pn_factor, 0, o->crease) : TriangleMesh{};
        const TriangleMesh& shown = o->pn_factor > 1 ? tessellated : r.mesh;
        if (o->wireframe) ro.wire = wire_segments(r.mesh, o->pn_factor, shown);
        if (o->color == "normals") {
            ro.color = ColorMode::Normals;
        } else if (o->color == "features") {
            const FeatureField f = compute_features(shown, shown.normals);
            ro.color = ColorMode::Scalar;
            ro.scalar.assign(f.metric.begin(), f.metric.end());
            std::vector<double> sorted(f.metric);
            std::sort(sorted.begin(), sorted.end());
            ro.scalar_min = 0;
            ro.scalar_max = sorted.empty() ? 1 : sorted[std::size_t(0.98 * double(sorted.size() - 1))];  // robust top
            if (!(ro.scalar_max > 0)) ro.scalar_max = 1;
            ro.scalar_label = "feature metric F (top 2 % clamped)";
        } else if (o->color.rfind("error:", 0) == 0) {
            const std::string ref_path = o->color.substr(6);
            if (ref_path.empty()) throw Error(ErrorKind::InvalidArgument, "--color error:REF needs a reference mesh path");
            const TriangleMesh ref = read_mesh(ref_path).mesh;
            const double diag = bounding_box(ref.positions).diagonal();
            const SurfaceIndex index(ref);
            ro.color = ColorMode::Scalar;
            ro.scalar = vertex_error_percent(shown, index, diag > 0 ? diag : 1.0);
            ro.scalar_min = 0;
            ro.scalar_max = o->error_max > 0 ? o->error_max : max_of(ro.scalar);
            ro.scalar_label = "distance to " + std::filesystem::path(ref_path).filename().string() + ", % of its diagonal";
        } else if (o->color != "none") {
            throw Error(ErrorKind::InvalidArgument, "--color: expected none, normals, features or error:REF, got '" + o->color + "'");
        }
        const RenderResult res = render(shown, ro);
        write_png(o->out, res.image);
        fmt::print(stderr, "render: {} ({} triangles) -> {} ({}x{}) in {:.2f} s\n", o->in, shown.num_faces(), o->out, w, h,
                   seconds_since(t0));
        return 0;
    };
}

Command add_figure(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "figure", "The paper's comparison in one PNG: original, QEM flat, PN base over its PN surface, PN tessellated, "
                  "and the two error heat maps, captioned with face counts and measured errors");
    struct Opts {
        std::string in, out, panel = "640x480", view = "auto", normals = "auto";
        std::size_t faces = 0, samples = 0;
        int pn_factor = 4, threads = 0;
        double crease = 0;
        bool quiet = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Original mesh")->required();
    cmd->add_option("-o,--output", o->out, "PNG to write")->required();
    cmd->add_option("--faces", o->faces, "Base face count of both simplifications")->required()->check(positive_number());
    cmd->add_option("--pn-factor", o->pn_factor, "Tessellation factor of the PN panels")->check(CLI::Range(2, 16))->capture_default_str();
    cmd->add_option("--panel-size", o->panel, "Size of each of the six panels, WxH")->capture_default_str();
    cmd->add_option("--view", o->view, "As for render")
        ->check(CLI::IsMember({"auto", "front", "back", "left", "right", "top", "bottom", "iso"}))
        ->capture_default_str();
    cmd->add_option("--normals", o->normals, "PN base normals, as for simplify: auto, carried or surface")
        ->check(CLI::IsMember({"auto", "carried", "surface"}))
        ->capture_default_str();
    cmd->add_option("--crease-angle", o->crease, "Creases for the PN simplification and tessellation, degrees (0 = off)")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--samples", o->samples, "Measurement samples per direction (0 = as pnsimp measure)")->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores")->capture_default_str();
    cmd->add_flag("-q,--quiet", o->quiet, "No progress messages");
    return [=] {
        require_png(o->out);
        const auto [w, h] = parse_size(o->panel);
        auto say = [&](const std::string& s) {
            if (!o->quiet) fmt::print(stderr, "figure: {}\n", s);
        };
        const auto t0 = Clock::now();
        const TriangleMesh original = load(o->in);
        if (o->faces >= original.num_faces())
            throw Error(ErrorKind::InvalidArgument, fmt::format("--faces {} is not below the input's {} faces", o->faces, original.num_faces()));
        SimplifyOptions so;
        so.target_faces = o->faces;
        so.threads = o->threads;
        so.crease_angle_deg = o->crease;
        so.metric = Metric::QEM;
        say(fmt::format("simplifying {} ({} faces) to {} faces with qem", o->in, original.num_faces(), o->faces));
        const TriangleMesh qem = simplify(original, so).mesh;
        so.metric = Metric::PN;
        so.base_normals = o->normals == "surface" ? BaseNormals::Surface : o->normals == "carried" ? BaseNormals::Carried : BaseNormals::Auto;
        say("simplifying with pn");
        const TriangleMesh pn = simplify(original, so).mesh;
        const TriangleMesh pn_tess = tessellate(pn, o->pn_factor, o->threads, 0.0);  // its creases are its split vertices

        say("measuring");
        MeasureOptions mo;
        mo.samples = o->samples;
        mo.threads = o->threads;
        const DistanceReport dq = measure_distance(original, qem, mo), dp = measure_distance(original, pn_tess, mo);
        const double diag = dq.diagonal > 0 ? dq.diagonal : 1.0;
        const SurfaceIndex index(original);
        // Heat maps at the same density for both: about 8 × 8 points per base face.
        TriangleMesh qem_fine = subdivide_flat(qem, 8), pn_fine = subdivide_flat(pn_tess, std::max(1, 8 / o->pn_factor));
        const std::vector<float> eq = vertex_error_percent(qem_fine, index, diag), ep = vertex_error_percent(pn_fine, index, diag);
        const double emax = std::max({max_of(eq), max_of(ep), 1e-12f});

        say("rendering");
        RenderOptions ro;
        ro.width = w;
        ro.height = h;
        ro.view = parse_view(o->view);
        auto err = [&](const DistanceReport& d) {
            return fmt::format("Hausdorff {:.3f} %, RMS {:.4f} % of diag.", 100 * d.max / diag, 100 * d.rms / diag);
        };
        // One camera for all panels: framed on the original as a heat-map panel is laid out.
        {
            RenderOptions layout = ro;
            layout.caption = {"", ""};
            layout.color = ColorMode::Scalar;
            layout.scalar_label = "distance";
            ro.camera = frame_camera(original, layout);
        }
        std::vector<Image> panels;
        auto panel = [&](const TriangleMesh& m, std::vector<std::string> caption, bool flat, bool wire, const std::vector<float>* e) {
            RenderOptions p = ro;
            p.caption = std::move(caption);
            p.flat_shading = flat;
            if (wire) p.wire = wire_segments(pn, o->pn_factor, pn_tess);
            if (e) {
                p.color = ColorMode::Scalar;
                p.scalar = *e;
                p.scalar_min = 0;
                p.scalar_max = emax;
                p.scalar_label = "distance to the original, % of diagonal";
            }
            panels.push_back(render(m, p).image);
        };
        const std::string name = std::filesystem::path(o->in).filename().string();
        panel(original, {fmt::format("original: {}", name), fmt::format("{} faces (the reference)", original.num_faces())}, false, false, nullptr);
        panel(qem, {fmt::format("QEM flat: {} faces", qem.num_faces()), err(dq)}, true, false, nullptr);
        panel(pn_tess, {fmt::format("PN base: {} faces, edges over its N = {} surface", pn.num_faces(), o->pn_factor), err(dp)},
              false, true, nullptr);
        panel(pn_tess, {fmt::format("PN tessellated, N = {}: {} triangles", o->pn_factor, pn_tess.num_faces()), err(dp)}, false,
              false, nullptr);
        panel(qem_fine, {"QEM flat: distance to the original", err(dq)}, true, false, &eq);
        panel(pn_fine, {fmt::format("PN, N = {}: distance to the original", o->pn_factor), err(dp)}, false, false, &ep);
        write_png(o->out, compose_grid(panels, 3, {255, 255, 255}));
        fmt::print("{}: qem {} faces: hausdorff {:.4f} % rms {:.5f} %; pn {} faces (N = {}): hausdorff {:.4f} % rms {:.5f} % "
                   "({:.1f} s)\n",
                   o->out, qem.num_faces(), 100 * dq.max / diag, 100 * dq.rms / diag, pn.num_faces(), o->pn_factor,
                   100 * dp.max / diag, 100 * dp.rms / diag, seconds_since(t0));
        return 0;
    };
}

}  // namespace pnsimp::cli
