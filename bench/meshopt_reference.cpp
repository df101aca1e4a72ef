#include "meshopt_reference.h"

#include <meshoptimizer.h>

#include <cstdint>
#include <vector>

namespace pnsimp::bench {

namespace {

TriangleMesh run(const TriangleMesh& in, std::size_t target, float error) {
    std::vector<float> pos(3 * in.num_vertices());
    for (std::size_t i = 0; i < in.num_vertices(); ++i)
        for (int k = 0; k < 3; ++k) pos[3 * i + std::size_t(k)] = float(in.positions[i][k]);
    std::vector<unsigned> idx(3 * in.num_faces()), out(idx.size());
    for (std::size_t f = 0; f < in.num_faces(); ++f)
        for (int k = 0; k < 3; ++k) idx[3 * f + std::size_t(k)] = in.triangles[f][std::size_t(k)];
    const std::size_t n =
        meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), in.num_vertices(), 12, 3 * target, error, 0, nullptr);
    TriangleMesh m;
    std::vector<std::uint32_t> remap(in.num_vertices(), UINT32_MAX);
    for (std::size_t i = 0; i + 2 < n; i += 3) {
        Triangle t;
        for (int k = 0; k < 3; ++k) {
            std::uint32_t& r = remap[out[i + std::size_t(k)]];
            if (r == UINT32_MAX) {
                r = std::uint32_t(m.positions.size());
                m.positions.push_back(in.positions[out[i + std::size_t(k)]]);
            }
            t[std::size_t(k)] = r;
        }
        m.triangles.push_back(t);
    }
    return m;
}

}  // namespace

TriangleMesh meshopt_simplify_to(const TriangleMesh& in, std::size_t target) { return run(in, target, 1.0f); }

TriangleMesh meshopt_simplify_error(const TriangleMesh& in, float error) { return run(in, 0, error); }

}  // namespace pnsimp::bench
