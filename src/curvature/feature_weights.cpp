// The paper's feature metric and weights (paper §III.C; docs/method.md#feature-weights).
#include <algorithm>
#include <cmath>

#include "pnsimp/errors.h"
#include "mesh/topology.h"
#include "pnsimp/expert.h"

namespace pnsimp {

FeatureField compute_features(const TriangleMesh& mesh, const std::vector<Vec3>& normals, const FeatureOptions& o) {
    if (!(o.percentile >= 0 && o.percentile <= 100))
        throw Error(ErrorKind::InvalidArgument, "feature percentile must be in [0, 100]");
    if (!(o.scale >= 1)) throw Error(ErrorKind::InvalidArgument, "feature scale l must be ≥ 1");
    FeatureField f;
    f.mean_curvature = mean_curvature(mesh, normals, o.threads);
    const std::size_t nv = mesh.positions.size();
    // docs/method.md#feature-weights: F(i) = (1/|N(i)|) Σ_j ‖H_i n_i − H_j n_j‖² over the edge neighbours j.
    std::vector<double> sum(nv, 0.0);
    std::vector<std::uint32_t> count(nv, 0);
    for (std::uint64_t e : mesh_edges(mesh.triangles).edges) {
        const std::uint32_t a = MeshEdges::lo(e), b = MeshEdges::hi(e);
        const double d = squared_norm(f.mean_curvature[a] * normals[a] - f.mean_curvature[b] * normals[b]);
        sum[a] += d;
        sum[b] += d;
        ++count[a];
        ++count[b];
    }
    f.metric.assign(nv, 0.0);
    std::vector<double> referenced;
    referenced.reserve(nv);
    for (std::size_t i = 0; i < nv; ++i)
        if (count[i]) {
            f.metric[i] = sum[i] / count[i];
            referenced.push_back(f.metric[i]);
        }
    f.weight.assign(nv, 1.0);
    if (referenced.empty()) return f;
    // α: the value F exceeds at only (100 − percentile) % of the vertices.
    std::size_t k = std::size_t(std::ceil(o.percentile / 100.0 * double(referenced.size())));
    k = std::clamp<std::size_t>(k, 1, referenced.size()) - 1;
    std::nth_element(referenced.begin(), referenced.begin() + std::ptrdiff_t(k), referenced.end());
    f.alpha = referenced[k];
    const double l = o.scale;
    for (std::size_t i = 0; i < nv; ++i) {
        const double F = f.metric[i];
        if (!(F > f.alpha)) continue;
        if (f.alpha <= 0) {
            f.weight[i] = l;
            continue;
        }
        const double ratio = F / f.alpha;
        f.weight[i] = o.rule == WeightRule::Step ? l * ratio : 1.0 + (l - 1.0) * std::clamp(ratio - 1.0, 0.0, 1.0);
    }
    return f;
}

}  // namespace pnsimp
