// pnsimp features: the paper's feature metric per vertex (its Fig. 6).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "commands.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/io.h"

namespace pnsimp::cli {

Command add_features(CLI::App& app, bool /*all*/) {
    auto* cmd = app.add_subcommand("features", "Write the paper's feature metric F and weight w per vertex (Fig. 6) as PLY");
    struct Opts {
        std::string in, out, rule = "step";
        double scale = 7, percentile = 70;
        bool file_normals = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Input mesh")->required();
    cmd->add_option("-o,--output", o->out, "Output PLY with properties H, F, w and a blue-to-red colour of F")->required();
    cmd->add_option("--feature-scale", o->scale, "l")->capture_default_str();
    cmd->add_option("--feature-percentile", o->percentile, "α percentile")->capture_default_str();
    cmd->add_option("--feature-rule", o->rule, "step or ramp")->check(CLI::IsMember({"step", "ramp"}))->capture_default_str();
    cmd->add_flag("--file-normals", o->file_normals, "Use the file's normals");
    return [=] {
        const std::string ext = o->out.size() >= 4 ? o->out.substr(o->out.size() - 4) : "";
        if (ext != ".ply") throw Error(ErrorKind::InvalidArgument, o->out + ": features are written as PLY (use a .ply name)");
        require_outputs({o->in}, {o->out});
        ReadResult r = read_input(o->in);
        if (!(o->file_normals && r.mesh.has_normals())) r.mesh.normals = angle_weighted_normals(r.mesh);
        FeatureOptions fo;
        fo.scale = o->scale;
        fo.percentile = o->percentile;
        fo.rule = o->rule == "ramp" ? WeightRule::Ramp : WeightRule::Step;
        const FeatureField f = compute_features(r.mesh, r.mesh.normals, fo);
        WriteOptions w;
        auto as_float = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
        w.vertex_properties = {{"H", as_float(f.mean_curvature)}, {"F", as_float(f.metric)}, {"w", as_float(f.weight)}};
        // Colour: F on a log scale around α, blue (low) to red (high), as in the paper's Fig. 6.
        w.vertex_colors.resize(r.mesh.num_vertices());
        for (std::size_t i = 0; i < r.mesh.num_vertices(); ++i) {
            const double x = f.alpha > 0 && f.metric[i] > 0 ? std::clamp(0.5 + 0.25 * std::log10(f.metric[i] / f.alpha), 0.0, 1.0)
                                                            : (f.metric[i] > 0 ? 1.0 : 0.0);
            w.vertex_colors[i] = {std::uint8_t(255 * x), std::uint8_t(255 * (1 - std::abs(2 * x - 1))), std::uint8_t(255 * (1 - x))};
        }
        write_output(o->out, r.mesh, w);
        std::size_t featured = 0;
        for (double x : f.weight) featured += x > 1;
        fmt::print("{}: alpha = {:.6g}; {} of {} vertices above alpha (weight > 1) -> {}\n", o->in, f.alpha, featured,
                   r.mesh.num_vertices(), o->out);
        return 0;
    };
}

}  // namespace pnsimp::cli
