// pnsimp — watertight tessellation of a base mesh's curved PN surface (SPEC §1).
#pragma once
#include <cstdint>
#include <vector>
#include "pnsimp/triangle_mesh.h"

namespace pnsimp {

/// Tessellates every triangle's PN patch with `factor` N ≥ 1 segments per edge, at the
/// barycentric grid (i/N, j/N). The base mesh must carry unit normals (mesh.normals); points on
/// a shared edge are computed once and shared, so the output is indexed and watertight:
/// V + E(N−1) + F(N−1)(N−2)/2 vertices and F·N² triangles, with unit normals from the normal
/// patch. Degenerate base triangles (a repeated index) are skipped and not counted in F.
/// N = 1 returns the base triangles with their normals. `threads` ≤ 0 means all cores; the
/// output is identical for any thread count.
/// Throws Error(InvalidArgument) if factor < 1 or > 1024, or the mesh has no normals.
TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads = 1);

/// Tessellation with the crease rule (SPEC §7): an interior edge whose two faces' normals differ
/// by more than `crease_angle_deg` (0 = off) is a crease. Its boundary cubic is straight in both
/// patches, and at a vertex on a crease every face uses the normal of its own sector (the
/// angle-weighted normal of the faces between two creases), so that both sides of the crease
/// are bent by their own tangent plane. Still watertight: a non-crease edge has the same sector
/// at each end in both of its faces. Output normals stay one per vertex (for shading).
TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads, double crease_angle_deg);

/// The same, into `out`, reusing its storage: re-tessellating into the same mesh (a level-of-
/// detail loop) allocates nothing once the buffers are large enough. `out` must not be `base`.
void tessellate_into(const TriangleMesh& base, int factor, TriangleMesh& out, int threads = 1,
                     double crease_angle_deg = 0);

/// Where the base edges went in the output of `tessellate(base, factor, ...)`: for every unique
/// edge of a non-degenerate base face, the factor + 1 output vertex indices along it, from its
/// lower-index end to the other (so E·(factor + 1) indices in all).
std::vector<std::uint32_t> tessellation_edge_paths(const TriangleMesh& base, int factor);

}  // namespace pnsimp
