// Attribute error in the collapse cost (internal; docs/method.md#attribute-quadrics), in the
// manner of Hoppe 1999: each face's attribute (a texture coordinate or colour component) is a
// linear function g·p + d over its plane; a vertex sums its faces' functions, area-weighted. At
// the position p a collapse puts its vertex, the merged faces predict attribute values that
// agree only where the attribute field is linear across them: the cost is their area-weighted
// variance, Σ_f a_f (g_f·p + d_f − s̄)², with s̄ their weighted mean (the optimal value at p).
// Seam vertices carry none: they are input vertices whose values are kept on each side.
#pragma once
#include <cstdint>
#include <vector>

#include "collapse/collapse_mesh.h"

namespace pnsimp {

/// Per face corner of the engine's input mesh, its attribute values: corner (f, k) has
/// values[(3 f + k) · width + j], j < width.
struct CornerAttributes {
    std::size_t width = 0;
    std::vector<double> values;
};

class AttributeQuadrics {
public:
    /// `weight` multiplies the variance (attribute units² × area) to add to the geometric cost.
    AttributeQuadrics(const CollapseMesh& mesh, const CornerAttributes& corners, double weight);
    /// weight · Σ_j variance_j of a's and b's sums at p.
    double cost(std::uint32_t a, std::uint32_t b, const Vec3& p) const;
    void merge(std::uint32_t keep, std::uint32_t gone);

private:
    // Per vertex: the area, then per component g·gᵀ (6), g·d (3), d² (1), g (3), d (1).
    static constexpr std::size_t kPer = 14;
    std::size_t width_ = 0, stride_ = 0;
    double weight_ = 0;
    std::vector<double> sums_;
};

}  // namespace pnsimp
