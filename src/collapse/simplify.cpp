// simplify(): options, normalisation to a unit-diagonal frame, normals, feature weights, the
// engine, and the output in the input's coordinates (SPEC §5).
#include <chrono>
#include <cmath>

#include "collapse/collapse_engine.h"
#include "pnsimp/errors.h"
#include "pnsimp/simplify.h"

namespace pnsimp {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_options(const SimplifyOptions& o, std::size_t faces, std::size_t vertices) {
    auto bad = [](const std::string& m) { throw Error(ErrorKind::InvalidArgument, m); };
    if (o.target_faces == 0 && o.target_vertices == 0 && o.target_ratio == 0)
        bad("no target: give a face count, a vertex count or a ratio");
    if (o.target_faces > faces)
        bad("target of " + std::to_string(o.target_faces) + " faces is above the input's " + std::to_string(faces));
    if (o.target_faces == 0 && o.target_vertices > vertices)
        bad("target of " + std::to_string(o.target_vertices) + " vertices is above the input's " + std::to_string(vertices));
    if (o.target_ratio != 0 && !(o.target_ratio > 0 && o.target_ratio <= 1))
        bad("ratio must be in (0, 1], got " + std::to_string(o.target_ratio));
    const auto& L = o.lambda;
    if (!(L[0] >= 0 && L[1] >= 0 && L[2] >= 0) || std::abs(L[0] + L[1] + L[2] - 1.0) > 1e-9)
        bad("lambda must be three non-negative numbers summing to 1");
    if (!(o.max_normal_change_deg > 0 && o.max_normal_change_deg <= 180))
        bad("max normal change must be in (0, 180] degrees");
    if (!(o.boundary_weight >= 0)) bad("boundary weight must be ≥ 0");
}

}  // namespace

SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options) {
    validate(input, "simplify input");
    auto t0 = Clock::now();
    SimplifyResult result;
    SimplifyStats& st = result.stats;
    st.input_vertices = input.num_vertices();
    st.input_faces = input.num_faces();
    check_options(options, input.num_faces(), input.num_vertices());

    // Work in a frame centred on the bounding box with unit diagonal: every tolerance below is
    // then relative to the model's size, and scaling the input does not change the result.
    const BoundingBox box = bounding_box(input.positions);
    const Vec3 centre = 0.5 * (box.min + box.max);
    const double scale = box.diagonal() > 0 ? box.diagonal() : 1.0;
    TriangleMesh work;
    work.positions.reserve(input.num_vertices());
    for (const Vec3& p : input.positions) work.positions.push_back((p - centre) / scale);
    for (const Triangle& t : input.triangles) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) ++st.degenerate_input_faces;
        else work.triangles.push_back(t);
    }
    if (work.triangles.empty()) throw Error(ErrorKind::InvalidMesh, "simplify: the mesh has no non-degenerate face");

    std::vector<Vec3> normals;
    if (options.use_file_normals && input.has_normals()) {
        normals = input.normals;
        st.normals_source = "file";
    } else {
        normals = angle_weighted_normals(work);
        st.normals_source = "angle-weighted";
    }
    st.time_setup = since(t0);

    t0 = Clock::now();
    std::vector<double> weights;
    if (options.features && options.metric == Metric::PN)
        weights = compute_features(work, normals, options.feature).weight;
    st.time_curvature = since(t0);

    t0 = Clock::now();
    CollapseEngine engine(work, std::move(normals), std::move(weights), options, st);
    st.time_setup += since(t0);

    std::size_t face_target = 0, vertex_target = 0;
    if (options.target_faces) face_target = options.target_faces;
    else if (options.target_ratio > 0) face_target = std::size_t(std::llround(options.target_ratio * double(input.num_faces())));
    else vertex_target = options.target_vertices;
    engine.run(face_target, vertex_target);

    t0 = Clock::now();
    result.mesh = engine.extract();
    for (Vec3& p : result.mesh.positions) p = p * scale + centre;
    if (options.metric == Metric::QEM) result.mesh.normals = angle_weighted_normals(result.mesh);
    st.output_vertices = result.mesh.num_vertices();
    st.output_faces = result.mesh.num_faces();
    st.max_cost *= scale * scale;
    st.time_output = since(t0);
    return result;
}

}  // namespace pnsimp
