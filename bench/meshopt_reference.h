// meshoptimizer 0.18's meshopt_simplify on a pnsimp mesh, for the benchmarks only.
#pragma once
#include "pnsimp/mesh.h"

namespace pnsimp::bench {

/// meshopt_simplify towards `target_faces` with no error limit (target_error 1.0), options 0;
/// the output keeps only the vertices it references. It may stop above the target.
TriangleMesh meshopt_simplify_to(const TriangleMesh& in, std::size_t target_faces);

/// meshopt_simplify with no face target (0) and target_error = `error` as meshoptimizer defines
/// it (relative to the mesh's largest bounding-box extent); options 0.
TriangleMesh meshopt_simplify_error(const TriangleMesh& in, float error);

}  // namespace pnsimp::bench
