// Attribute quadrics (see attribute_quadrics.h; docs/method.md#attribute-quadrics).
#include "collapse/attribute_quadrics.h"

#include <algorithm>
#include <cmath>

namespace pnsimp {

AttributeQuadrics::AttributeQuadrics(const CollapseMesh& m, const CornerAttributes& corners, double weight)
    : width_(corners.width), stride_(1 + kPer * corners.width), weight_(weight), sums_(m.pos.size() * stride_, 0.0) {
    // A vertex on a seam keeps its values on each side: it sums nothing.
    std::vector<char> seam(m.pos.size(), 0);
    for (std::uint32_t v = 0; v < m.pos.size(); ++v)
        for (const auto& n : m.neighbors[v])
            if (m.crease_edge[n.edge] & CollapseMesh::kSeam) seam[v] = 1;
    for (std::size_t f = 0; f < m.tri.size(); ++f) {
        const Triangle& t = m.tri[f];
        const Vec3 &p0 = m.pos[t[0]], &p1 = m.pos[t[1]], &p2 = m.pos[t[2]];
        const Vec3 e1 = p1 - p0, e2 = p2 - p0, n = cross(e1, e2);
        const double nn = squared_norm(n);
        if (!(nn > 0)) continue;
        const double area = 0.5 * std::sqrt(nn);
        for (std::size_t j = 0; j < width_; ++j) {
            const double s0 = corners.values[(3 * f) * width_ + j], s1 = corners.values[(3 * f + 1) * width_ + j],
                         s2 = corners.values[(3 * f + 2) * width_ + j];
            // The gradient in the face's plane: g·e1 = s1 − s0, g·e2 = s2 − s0, g·n = 0.
            const Vec3 g = ((s1 - s0) * cross(e2, n) + (s2 - s0) * cross(n, e1)) / nn;
            const double d = s0 - dot(g, p0);
            for (auto v : t) {
                if (seam[v]) continue;
                double* q = &sums_[v * stride_ + 1 + kPer * j];
                q[0] += area * g.x * g.x, q[1] += area * g.x * g.y, q[2] += area * g.x * g.z;
                q[3] += area * g.y * g.y, q[4] += area * g.y * g.z, q[5] += area * g.z * g.z;
                q[6] += area * g.x * d, q[7] += area * g.y * d, q[8] += area * g.z * d;
                q[9] += area * d * d;
                q[10] += area * g.x, q[11] += area * g.y, q[12] += area * g.z;
                q[13] += area * d;
            }
        }
        for (auto v : t)
            if (!seam[v]) sums_[v * stride_] += area;
    }
}

double AttributeQuadrics::cost(std::uint32_t a, std::uint32_t b, const Vec3& p) const {
    const double* qa = &sums_[a * stride_];
    const double* qb = &sums_[b * stride_];
    const double area = qa[0] + qb[0];
    if (!(area > 0)) return 0;
    double total = 0;
    for (std::size_t j = 0; j < width_; ++j) {
        double q[kPer];
        for (std::size_t k = 0; k < kPer; ++k) q[k] = qa[1 + kPer * j + k] + qb[1 + kPer * j + k];
        const double quad = p.x * (q[0] * p.x + 2 * q[1] * p.y + 2 * q[2] * p.z) + p.y * (q[3] * p.y + 2 * q[4] * p.z) + q[5] * p.z * p.z;
        const double mean = q[10] * p.x + q[11] * p.y + q[12] * p.z + q[13];  // Σ a (g·p + d)
        total += std::max(0.0, quad + 2 * (q[6] * p.x + q[7] * p.y + q[8] * p.z) + q[9] - mean * mean / area);
    }
    return weight_ * total;
}

void AttributeQuadrics::merge(std::uint32_t keep, std::uint32_t gone) {
    for (std::size_t k = 0; k < stride_; ++k) sums_[keep * stride_ + k] += sums_[gone * stride_ + k];
}

}  // namespace pnsimp
