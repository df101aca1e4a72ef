// pnsimp tessellate: the PN surface of a base mesh as triangles.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "report.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/simplify.h"

namespace pnsimp::cli {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

Command add_tessellate(CLI::App& app, bool all) {
    auto* cmd = app.add_subcommand("tessellate", "Tessellate the curved PN surface of a base mesh");
    struct Opts {
        std::string in, out;
        int factor = 0, levels = -1, threads = 0;
        double crease = 0;
        bool file_normals = false, angle_weighted = false, ascii = false, quiet = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("IN", o->in, "Base mesh (its normals, which define its PN surface, are used if it has them)")->required();
    cmd->add_option("-o,--output", o->out, "Output mesh (format by extension)")->required();
    auto* f = cmd->add_option("--factor", o->factor, "N segments per edge, 1..1024 (F·N² triangles)")->check(CLI::Range(1, 1024));
    auto* l = cmd->add_option("--levels", o->levels, "K recursive 1-to-4 splits, i.e. N = 2^K, 0..10")->check(CLI::Range(0, 10));
    f->excludes(l);
    l->excludes(f);
    auto* fn = cmd->add_flag("--file-normals", o->file_normals,
                             "Require the file's normals (the default uses them when the file has them, else angle-weighted "
                             "normals of the faces)");
    auto* aw = cmd->add_flag("--angle-weighted-normals", o->angle_weighted,
                             "Ignore the file's normals: angle-weighted normals of the faces (a base's own PN surface is "
                             "the one with its normals)");
    fn->excludes(aw);
    aw->excludes(fn);
    fn->group(research_group(all));
    aw->group(research_group(all));
    cmd->add_flag("--ascii", o->ascii, "Write PLY/STL as ASCII (default: binary little-endian)");
    cmd->add_option("--crease-angle", o->crease,
                    "Crease rule: edges whose faces' normals differ by more than this many degrees get straight "
                    "boundary curves and per-sector normals; 0 = off (the paper's plain PN triangles). Creases stored as "
                    "split vertices (copies at one position with different normals, as pnsimp simplify --crease-angle "
                    "writes a pn base) are read as creases at any setting")
        ->check(CLI::Range(0.0, 180.0))
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads, 0 = all cores (output does not depend on it)")->check(CLI::Range(0, 1024))->capture_default_str();
    cmd->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
    return [=] {
        if (o->factor == 0 && o->levels < 0) throw Error(ErrorKind::InvalidArgument, "tessellate: give --factor N or --levels K");
        const int n = o->factor ? o->factor : (1 << o->levels);
        require_outputs({o->in}, {o->out});
        require_mesh_format(o->out);
        ReadResult r = read_input(o->in, !o->quiet);
        // A pnsimp base is its positions and normals together: by default they are used as read.
        const bool used_file = !o->angle_weighted && r.mesh.has_normals();
        if (o->file_normals && !r.mesh.has_normals())
            throw Error(ErrorKind::InvalidArgument, o->in + ": --file-normals given but the file has no per-vertex normals");
        if (!used_file) r.mesh.normals = angle_weighted_normals(r.mesh);
        // tessellate() skips faces with a repeated corner (they have no patch): say so.
        const auto skipped = std::count_if(r.mesh.triangles.begin(), r.mesh.triangles.end(),
                                           [](const Triangle& t) { return is_degenerate(t); });
        if (skipped > 0 && !o->quiet)
            fmt::print(stderr, "warning: {}: {} of {} faces have a repeated corner and are skipped (no patch to draw)\n",
                       o->in, skipped, r.mesh.num_faces());
        const auto t0 = Clock::now();
        ProgressLine progress(!o->quiet, "tessellating");
        const TriangleMesh out = tessellate(r.mesh, n, o->threads, o->crease, [&](double share) { return progress.update(share); });
        progress.finish();
        const double dt = seconds_since(t0);
        WriteOptions w;
        w.ascii = o->ascii;
        write_output(o->out, out, w);
        if (!o->quiet)
            fmt::print("tessellated {} triangles at N = {} ({} normals) into {} vertices, {} triangles in {:.3f} s -> {}\n",
                       r.mesh.num_faces(), n, used_file ? "file" : "angle-weighted", out.num_vertices(), out.num_faces(),
                       dt, o->out);
        return 0;
    };
}

}  // namespace pnsimp::cli
