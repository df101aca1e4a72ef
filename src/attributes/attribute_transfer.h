// Attributes through simplification (internal; docs/method.md#attributes): the input's seams
// become constraints of the collapses, and the base's texture coordinates, colours and materials
// are taken from the input at the end, one value per side of each seam.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"

namespace pnsimp {

/// The input's attributes as the source of the output's: its faces with their corners'
/// attribute values, grouped into charts (faces joined across edges where no attribute and no
/// material changes), with a closest-point index per chart.
class AttributeSource {
public:
    /// `input` as read (seams stored as split vertices). Its normals are not used.
    explicit AttributeSource(const TriangleMesh& input);
    ~AttributeSource();
    AttributeSource(AttributeSource&&) noexcept;

    /// The seam edges of `welded` (the input with equal positions merged: the same positions,
    /// bit for bit, the engine's mesh): the edges whose two sides differ in an attribute or a
    /// material, as vertex pairs of `welded`.
    std::vector<std::array<std::uint32_t, 2>> seams_of(const TriangleMesh& welded) const;
    std::size_t seam_edges() const { return seam_edges_; }  ///< of the input
    /// The attribute values at every face corner of `welded` (as seams_of): corner (f, k) at
    /// [(3 f + k) · width() + j], from the input face with the same three positions (a corner
    /// of a face the input does not have: the first input vertex at its position).
    std::vector<double> corner_values(const TriangleMesh& welded) const;
    std::size_t width() const { return width_; }  ///< values per vertex: uv 2, uv1 2, colour 4
    std::size_t charts() const { return chart_faces_.size(); }

    /// Gives `base` (model units, the input's frame) the input's attributes: each face the
    /// material and chart of the input face nearest its centroid; each corner the attributes at
    /// its vertex's closest point on that chart, found from a point a tenth of the way into the
    /// face, so that the two sides of a seam get their own values; a vertex is split where its
    /// corners' values differ (a seam), each copy with the same position and normal, so the PN
    /// surface is unchanged. Returns the copies added.
    std::size_t transfer_to(TriangleMesh& base, int threads) const;

private:
    struct Charts;
    TriangleMesh source_;
    std::vector<std::uint32_t> chart_;                     // per source face
    std::vector<std::vector<std::uint32_t>> chart_faces_;  // chart → its source faces
    std::vector<std::array<std::uint32_t, 2>> seam_keys_;  // sorted position-id pairs of the seams
    std::vector<std::array<double, 3>> position_keys_;  // sorted distinct positions (−0 as +0)
    std::vector<std::uint32_t> position_id_;                // per source vertex
    std::size_t seam_edges_ = 0;
    std::unique_ptr<Charts> charts_;
    std::size_t width_ = 0;  // attribute values per vertex (uv 2, uv1 2, colour 4)

    std::uint32_t position_id(const Vec3& p) const;  // UINT32_MAX: not a source position
    void values(std::uint32_t v, double* out) const;
};

}  // namespace pnsimp
