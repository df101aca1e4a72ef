// Simplifying a glTF scene into the same scene (docs/formats.md).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "pnsimp/expert.h"
#include "pnsimp/io.h"
#include "pnsimp/simplify.h"

namespace pnsimp {

/// One primitive of a scene as simplify_scene() left it.
struct ScenePrimitiveReport {
    std::string name;  ///< GltfScene::Primitive::name
    std::size_t input_faces = 0, output_faces = 0, instances = 0;
    bool kept_as_is = false;  ///< at or below its share of the target already: not simplified
    SimplifyReport report;    ///< simplify()'s (empty where kept_as_is)
};

/// Simplifies every triangle primitive of `scene` in place, each in its mesh's own frame and to
/// its share of the target: a face or vertex target is split by the primitives' faces (at least
/// 1 face or 3 vertices each), a ratio or an error bound applies to each as it is. A share keeps
/// every primitive at the resolution the asset gave it relative to the others, is exact and
/// needs no search. The rest of the asset (nodes, materials, textures) stays as read: write it
/// with scene.write(). `options.progress` sees the fraction of the scene's faces done. Returns
/// one report per primitive, in scene.primitives' order. Throws as simplify() does.
std::vector<ScenePrimitiveReport> simplify_scene(GltfScene& scene, const SimplifyOptions& options);
/// The same with explicit knobs (simplify(input, options, expert)).
std::vector<ScenePrimitiveReport> simplify_scene(GltfScene& scene, const SimplifyOptions& options, const ExpertOptions& expert);

}  // namespace pnsimp
