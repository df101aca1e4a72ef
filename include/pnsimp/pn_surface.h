// pnsimp — the curved PN surface of a base mesh: PN triangles (Vlachos, Peters, Boyd, Mitchell
// 2001), their boundary curves and four-way split, and the watertight tessellation.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// One curved PN triangle: a cubic Bézier geometry patch and a quadratic normal patch built
/// from three corners P1..P3 and their unit normals N1..N3. Parameters (u, v), w = 1 − u − v;
/// (u, v) = (0, 0) is P1, (1, 0) is P2, (0, 1) is P3.
struct PNTriangle {
    // Geometry control points, named as in docs/method.md#pn-triangles.
    Vec3 b300, b030, b003, b210, b120, b021, b012, b102, b201, b111;
    // Normal control points (n110, n011, n101 already normalized).
    Vec3 n200, n020, n002, n110, n011, n101;

    /// docs/method.md#pn-triangles. Normals must be unit length. A flat triangle whose normals all equal the face
    /// normal gives a planar patch.
    static PNTriangle build(const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& n1,
                            const Vec3& n2, const Vec3& n3);

    /// The same with the crease rule (docs/method.md#creases): an edge k (corner k → corner k+1) flagged
    /// `straight[k]` gets a straight boundary cubic (inner control points at 1/3 and 2/3 of the
    /// edge), so that both patches beside a crease share the straight edge. The normal patch is
    /// unchanged (it serves shading).
    static PNTriangle build(const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& n1,
                            const Vec3& n2, const Vec3& n3, const std::array<bool, 3>& straight);

    /// The Bernstein weights of one parameter point, in the order position() and normal() sum
    /// them. A tessellator evaluates every patch at the same few points: it computes these once.
    struct Weights {
        double cubic[10];     // w³ u³ v³ 3w²u 3wu² 3w²v 3u²v 3wv² 3uv² 6wuv
        double quadratic[6];  // w² u² v² wu uv wv
        static Weights at(double u, double v) {
            const double w = 1.0 - u - v;
            return {{w * w * w, u * u * u, v * v * v, 3 * w * w * u, 3 * w * u * u, 3 * w * w * v, 3 * u * u * v,
                     3 * w * v * v, 3 * u * v * v, 6 * w * u * v},
                    {w * w, u * u, v * v, w * u, u * v, w * v}};
        }
    };

    /// b(u, v), the cubic patch.
    Vec3 position(double u, double v) const { return position(Weights::at(u, v)); }
    /// normalize(n(u, v)), the quadratic normal patch; zero only if the patch normal vanishes.
    Vec3 normal(double u, double v) const { return normal(Weights::at(u, v)); }
    /// The same at precomputed weights, bit for bit.
    Vec3 position(const Weights& k) const {
        const double* c = k.cubic;
        return c[0] * b300 + c[1] * b030 + c[2] * b003 + c[3] * b210 + c[4] * b120 + c[5] * b201 + c[6] * b021 +
               c[7] * b102 + c[8] * b012 + c[9] * b111;
    }
    Vec3 normal(const Weights& k) const {
        const double* q = k.quadratic;
        return normalized(q[0] * n200 + q[1] * n020 + q[2] * n002 + q[3] * n110 + q[4] * n011 + q[5] * n101);
    }
};

/// One boundary curve of a PN surface on its own: the cubic (p0, b0, b1, p1) and the quadratic
/// normal (n0, nm, n1) of edge (Pi, Pj), exactly the control points and mid-edge normal that
/// PNTriangle::build gives that edge in either face (so both faces' boundaries agree).
struct PNEdge {
    Vec3 p0, b0, b1, p1;
    Vec3 n0, nm, n1;
    /// `straight`: the crease rule (inner control points at 1/3 and 2/3 of the edge).
    static PNEdge build(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj, bool straight);
    /// s = 1 − t; (s³) p0 + (3s²t) b0 + (3st²) b1 + (t³) p1, in this order (docs/pn-export.md).
    Vec3 position(double t) const {
        const double s = 1.0 - t;
        return (s * s * s) * p0 + (3.0 * s * s * t) * b0 + (3.0 * s * t * t) * b1 + (t * t * t) * p1;
    }
    /// normalize((s²) n0 + (st) nm + (t²) n1); zero only if that sum vanishes.
    Vec3 normal(double t) const {
        const double s = 1.0 - t;
        return normalized((s * s) * n0 + (s * t) * nm + (t * t) * n1);
    }
};

/// Inner control point of a boundary cubic next to Pi on edge (Pi, Pj): (2 Pi + Pj − w_ij Ni)/3.
Vec3 pn_edge_control(const Vec3& pi, const Vec3& pj, const Vec3& ni);

/// Midpoint of the boundary curve between Pi and Pj (docs/method.md#pn-triangles):
/// m_ij = (Pi + Pj)/2 − [((Pj − Pi)·Ni) Ni + ((Pi − Pj)·Nj) Nj] / 8.
Vec3 pn_edge_midpoint(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj);

/// Point of the boundary cubic (Pi, b_i, b_j, Pj) at t ∈ [0, 1] (Bernstein form).
Vec3 pn_edge_point(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj, double t);

/// The four-way split (docs/method.md#the-four-way-split) at the boundary midpoints m12, m23, m31:
/// [0] A1 = (P1, m12, m31), [1] A2 = (P2, m23, m12), [2] A3 = (P3, m31, m23), [3] C = (m12, m23, m31).
using SubTriangle = std::array<Vec3, 3>;
std::array<SubTriangle, 4> pn_four_way_split(const Vec3& p1, const Vec3& p2, const Vec3& p3,
                                             const Vec3& n1, const Vec3& n2, const Vec3& n3);

/// Tessellates every triangle's PN patch with `factor` N ≥ 1 segments per edge, at the
/// barycentric grid (i/N, j/N). The base mesh must carry unit normals (mesh.normals); points on
/// a shared edge are computed once and shared, so the output is indexed and watertight:
/// V + E(N−1) + F(N−1)(N−2)/2 vertices and F·N² triangles, with unit normals from the normal
/// patch. Degenerate base triangles (a repeated index) are skipped and not counted in F.
/// N = 1 returns the base triangles with their normals. A base's creases stored as split vertices
/// (pnsimp::simplify's bases) are straight creases. Texture coordinates and colours are
/// interpolated linearly over each patch (edge points along their edge), and each sub-triangle
/// keeps its base face's material. `threads` 0 means all cores; the output is identical for any
/// thread count.
/// Throws Error(InvalidArgument) if factor < 1 or > 1024, or the mesh has no normals, and before
/// allocating anything where the output would need indices beyond 32 bits or more memory than
/// this machine has (2,000 faces at N = 1024 are 2.1 billion triangles, some 70 GiB).
TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads = 0);

/// Tessellation with the crease rule for meshes that do not store their creases
/// (docs/method.md#tessellation): an interior edge whose two faces' normals differ
/// by more than `crease_angle_deg` (0 = off) is a crease too. Its boundary cubic is straight in both
/// patches, and at a vertex on a crease every face uses the normal of its own sector (the
/// angle-weighted normal of the faces between two creases), so that both sides of the crease
/// are bent by their own tangent plane. Still watertight: a non-crease edge has the same sector
/// at each end in both of its faces. Output normals stay one per vertex (for shading).
/// `progress` (if set) is called on the calling thread with the share of the output written,
/// from 0 to 1, about every million output points (0.1 s on two cores); returning
/// false stops the work with Error(Cancelled). Watching changes nothing in the output.
TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads, double crease_angle_deg,
                        const std::function<bool(double)>& progress = {});

/// The same, into `out`, reusing its storage: re-tessellating into the same mesh (a level-of-
/// detail loop) allocates nothing once the buffers are large enough. `out` must not be `base`;
/// after a cancel its contents are unspecified.
void tessellate_into(const TriangleMesh& base, int factor, TriangleMesh& out, int threads = 0,
                     double crease_angle_deg = 0, const std::function<bool(double)>& progress = {});

/// Where the base edges went in the output of `tessellate(base, factor, ...)`: for every unique
/// edge of a non-degenerate base face, the factor + 1 output vertex indices along it, from its
/// lower-index end to the other (so E·(factor + 1) indices in all).
std::vector<std::uint32_t> tessellation_edge_paths(const TriangleMesh& base, int factor);

}  // namespace pnsimp
