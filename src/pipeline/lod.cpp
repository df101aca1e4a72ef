// Levels of detail: a chain of simplifications, each from the level before, each measured
// against the input (docs/method.md#levels-of-detail).
#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline/run.h"
#include "pnsimp/errors.h"

namespace pnsimp {

std::vector<LodLevel> lod(const TriangleMesh& input_mesh, const LodOptions& options) {
    const bool by_error = !options.error_bounds.empty();
    if (by_error == !options.face_fractions.empty())
        throw Error(ErrorKind::InvalidArgument, "lod: give face fractions or error bounds (one list)");
    std::vector<double> steps = by_error ? options.error_bounds : options.face_fractions;
    for (double v : steps)
        if (!(v > 0) || (!by_error && v > 1))
            throw Error(ErrorKind::InvalidArgument,
                        std::string("lod: ") + (by_error ? "an error bound must be > 0" : "a level must be in (0, 1]") +
                            ", got " + std::to_string(v));
    // Finest first: the largest face fraction, or the smallest error.
    if (by_error) std::sort(steps.begin(), steps.end());
    else std::sort(steps.begin(), steps.end(), std::greater<>());
    steps.erase(std::unique(steps.begin(), steps.end()), steps.end());

    validate(input_mesh, "lod input");
    TriangleMesh input = input_mesh;
    if (options.simplify.repair) repair(input, *options.simplify.repair);
    const double diagonal = bounding_box(input.positions).diagonal();
    SimplifyOptions s = options.simplify;
    s.repair.reset();  // once, above
    s.measure = true;  // every level against the input
    std::vector<LodLevel> levels;
    for (double step : steps) {
        // A PN level stores its creases as split vertices; the next level is simplified from it
        // welded (its creases found again by angle), not from a mesh open along them.
        const bool first = levels.empty();
        TriangleMesh from = first ? input : levels.back().mesh;
        if (!first && s.metric == Metric::PN) {
            RepairOptions weld_only;
            weld_only.remove_degenerate_faces = weld_only.remove_duplicate_faces = false;
            weld_only.split_non_manifold_vertices = weld_only.orient = false;
            if (s.crease_angle_deg.value_or(0) > 0 || (!s.crease_angle_deg && s.quality == Quality::Best))
                repair(from, weld_only);
        }
        s.target_faces = 0;
        s.max_error = 0;
        if (by_error) {
            s.max_error = step * diagonal;
        } else {
            s.target_faces = std::max<std::size_t>(4, std::size_t(std::llround(step * double(input.num_faces()))));
            if (s.target_faces >= from.num_faces()) s.target_faces = from.num_faces();
        }
        Config c = resolve_config(s, nullptr);
        if (!first) {
            c.reference = &input;
            c.qem_trial = false;  // the candidates are built for the input itself only
        }
        SimplifyResult r = run_pipeline(std::move(from), c);
        if (by_error && !r.report.max_error_met)
            throw Error(ErrorKind::InvalidArgument,
                        "lod: no level is within the error bound " + std::to_string(step) +
                            " of the diagonal: the finest possible measures " +
                            std::to_string(r.report.measured_max / diagonal));
        levels.push_back({std::move(r.mesh), std::move(r.report), step});
    }
    return levels;
}

}  // namespace pnsimp
