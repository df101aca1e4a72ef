// pnsimp — watertight tessellation of a base mesh's curved PN surface (SPEC §1).
#pragma once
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

/// The same, into `out`, reusing its storage: re-tessellating into the same mesh (a level-of-
/// detail loop) allocates nothing once the buffers are large enough. `out` must not be `base`.
void tessellate_into(const TriangleMesh& base, int factor, TriangleMesh& out, int threads = 1);

}  // namespace pnsimp
