// libFuzzer target for the pipeline on small meshes decoded from the bytes: simplify (either
// metric, a target from the bytes, creases on or off, repaired or not, each way of placing the
// base), tessellate the result and measure it against the input. Coordinates are coarse integers
// so that duplicates, degenerate and non-manifold faces are common. Everything must end in a
// valid mesh or a pnsimp::Error.
//
// Layout: [flags][target][nv] then nv × 3 signed bytes (coordinates), then faces as 3 bytes each
// (indices modulo nv) to the end. Flags: bit 0 flat QEM, bit 1 feature weights, bit 2 creases at
// 40°, bit 3 repair, bits 4–5 the placement (carried, on the surface, fast, or the fit), bits 6–7
// the tessellation factor. The fit measures its result at tens of thousands of points however
// small the base, so it runs for a quarter of the inputs only: the rest explore the other paths
// a hundred times faster.
#include <cstdint>

#include "check_mesh.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/measure.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace pnsimp;
    if (size < 3) return 0;
    const std::uint8_t flags = data[0], target = data[1];
    const std::size_t nv = std::size_t(data[2] % 64) + 3;
    std::size_t at = 3;
    if (size < at + 3 * nv) return 0;
    TriangleMesh mesh;
    for (std::size_t i = 0; i < nv; ++i, at += 3)
        mesh.positions.push_back({double(std::int8_t(data[at])), double(std::int8_t(data[at + 1])), double(std::int8_t(data[at + 2])) / 4});
    for (; at + 3 <= size && mesh.triangles.size() < 200; at += 3)
        mesh.triangles.push_back({std::uint32_t(data[at] % nv), std::uint32_t(data[at + 1] % nv), std::uint32_t(data[at + 2] % nv)});
    if (mesh.triangles.empty()) return 0;
    SimplifyOptions o;
    o.metric = flags & 1 ? Metric::QEM : Metric::PN;
    o.crease_angle_deg = flags & 4 ? 40 : 0;
    if (!(flags & 8)) o.repair.reset();
    o.measure = false;
    o.target_faces = std::size_t(target) % (mesh.triangles.size() + 2);  // 0, in range, or above the input
    o.threads = 1;
    const int placement = (flags >> 4) & 3;
    if (placement == 2) o.quality = Quality::Fast;
    ExpertOptions x = expert_options(o);
    x.features = flags & 2;
    if (placement == 0) x.base_normals = BaseNormals::Carried;
    if (placement == 1) x.base_normals = BaseNormals::Surface;
    try {
        const SimplifyResult r = simplify(mesh, o, x);
        fuzz::check_mesh(r.mesh, true);
        fuzz::require(r.mesh.has_normals());
        fuzz::require(r.mesh.triangles.size() <= mesh.triangles.size());
        if (r.mesh.triangles.empty()) return 0;
        const TriangleMesh t = tessellate(r.mesh, 1 + (flags >> 6), 1);  // the base carries its creases
        fuzz::check_mesh(t, false);
        MeasureOptions mo;
        mo.samples = 64;
        mo.threads = 1;
        const DistanceReport d = measure_distance(mesh, t, mo);
        fuzz::require(d.max >= 0 && d.mean >= 0 && d.rms >= 0 && d.max < 1e6);
    } catch (const Error&) {
    }
    return 0;
}
