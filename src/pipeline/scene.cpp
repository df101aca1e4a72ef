// A glTF scene simplified into the same scene, primitive by primitive (pnsimp/scene.h).
#include "pnsimp/scene.h"

#include <algorithm>
#include <cmath>

namespace pnsimp {
namespace {

template <class Simplify>
std::vector<ScenePrimitiveReport> each_primitive(GltfScene& scene, const SimplifyOptions& options, Simplify&& run) {
    std::size_t total = 0;
    for (const auto& p : scene.primitives) total += p.geometry.num_faces();
    std::vector<ScenePrimitiveReport> reports;
    std::size_t done = 0;  // faces of the primitives before this one
    for (GltfScene::Primitive& p : scene.primitives) {
        const std::size_t n = p.geometry.num_faces();
        ScenePrimitiveReport r;
        r.name = p.name;
        r.input_faces = r.output_faces = n;
        r.instances = p.instances;
        // Its share of a count target (by its faces); a ratio or an error bound as it is.
        SimplifyOptions ps = options;
        const auto share = [&](std::size_t target) { return total ? std::llround(double(target) * double(n) / double(total)) : 0; };
        if (options.target_faces) ps.target_faces = std::max<std::size_t>(1, std::size_t(share(options.target_faces)));
        if (options.target_vertices) ps.target_vertices = std::max<std::size_t>(3, std::size_t(share(options.target_vertices)));
        r.kept_as_is = (ps.target_faces && ps.target_faces >= n) || (ps.target_vertices && ps.target_vertices >= p.geometry.num_vertices());
        if (!r.kept_as_is) {
            if (options.progress && total)  // the scene's fraction of faces done
                ps.progress = [&, n](double f) { return options.progress((double(done) + f * double(n)) / double(total)); };
            SimplifyResult s = run(p.geometry, ps);
            p.geometry = std::move(s.mesh);
            r.output_faces = p.geometry.num_faces();
            r.report = std::move(s.report);
        }
        done += n;
        reports.push_back(std::move(r));
    }
    if (options.progress) options.progress(1.0);  // every primitive done: nothing is left to cancel
    return reports;
}

}  // namespace

std::vector<ScenePrimitiveReport> simplify_scene(GltfScene& scene, const SimplifyOptions& options) {
    return each_primitive(scene, options, [](const TriangleMesh& m, const SimplifyOptions& o) { return simplify(m, o); });
}

std::vector<ScenePrimitiveReport> simplify_scene(GltfScene& scene, const SimplifyOptions& options, const ExpertOptions& expert) {
    return each_primitive(scene, options,
                          [&expert](const TriangleMesh& m, const SimplifyOptions& o) { return simplify(m, o, expert); });
}

}  // namespace pnsimp
