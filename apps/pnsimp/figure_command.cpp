// pnsimp figure: the paper's comparison in one picture.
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

Command add_figure(CLI::App& app, bool all) {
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
        ->capture_default_str()
        ->group(research_group(all));
    cmd->add_option("--crease-angle", o->crease, "Creases for the PN simplification and tessellation, degrees (0 = off)")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--samples", o->samples, "Measurement samples per direction (0 = as pnsimp measure)")->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores")->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_flag("-q,--quiet", o->quiet, "No progress messages");
    return [=] {
        require_png(o->out);
        require_outputs({o->in}, {o->out});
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
        so.repair.reset();  // the picture shows the input as given
        so.measure = false;  // measured below, both the same way
        say(fmt::format("simplifying {} ({} faces) to {} faces with qem", o->in, original.num_faces(), o->faces));
        const TriangleMesh qem = simplify(original, so).mesh;
        so.metric = Metric::PN;
        ExpertOptions ex = expert_options(so);
        ex.base_normals = o->normals == "surface" ? BaseNormals::Surface : o->normals == "carried" ? BaseNormals::Carried : BaseNormals::Auto;
        say("simplifying with pn");
        const TriangleMesh pn = simplify(original, so, ex).mesh;
        const TriangleMesh pn_tess = tessellate(pn, o->pn_factor, o->threads);  // the base carries its creases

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
