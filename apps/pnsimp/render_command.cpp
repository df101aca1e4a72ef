// pnsimp render: a picture of a mesh or its PN surface, headless.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/render.h"
#include "pnsimp/simplify.h"
#include "render_util.h"

namespace pnsimp::cli {

Command add_render(CLI::App& app, bool /*all*/) {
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
        require_outputs({o->in}, {o->out});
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
        ReadResult r = read_input(o->in);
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
            const TriangleMesh ref = read_input(ref_path).mesh;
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

}  // namespace pnsimp::cli
