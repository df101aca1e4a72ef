// The pipeline on a resolved config (internal): what simplify() and lod() run.
#pragma once
#include "pipeline/config.h"

namespace pnsimp {

/// simplify() on a config already resolved (and adjusted, as lod() does for its reference).
SimplifyResult run_pipeline(TriangleMesh&& input, Config config);

}  // namespace pnsimp
