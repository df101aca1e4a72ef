// pnsimp — the repair front end: what MeshLab-style cleaning does before simplification,
// each step counted so that nothing changes silently.
#pragma once
#include <cstddef>
#include <string>

#include "pnsimp/triangle_mesh.h"

namespace pnsimp {

struct RepairOptions {
    /// Merge vertices closer than this fraction of the bounding-box diagonal (transitively, each
    /// group onto its lowest-index vertex, which keeps its position). 0: only bit-identical
    /// positions; negative: no welding.
    double weld = 0;
    bool remove_degenerate_faces = true;  ///< faces with a repeated vertex (also those welding makes)
    bool remove_duplicate_faces = true;   ///< same three vertices in any order: the first is kept
    bool split_non_manifold_vertices = true;  ///< one copy of the vertex per edge-connected fan of faces
    bool orient = true;  ///< orient each orientable component consistently (closed: outward)
    bool remove_unreferenced_vertices = true;
};

struct RepairReport {
    std::size_t welded_vertices = 0;        ///< vertices merged into another
    std::size_t degenerate_faces = 0;       ///< removed
    std::size_t duplicate_faces = 0;        ///< removed
    std::size_t split_vertices = 0;         ///< copies added at non-manifold vertices
    std::size_t flipped_faces = 0;          ///< faces turned over to agree with their component
    std::size_t non_orientable_components = 0;  ///< left as they were (e.g. a Möbius strip)
    std::size_t unreferenced_vertices = 0;  ///< removed
    bool changed() const {
        return welded_vertices || degenerate_faces || duplicate_faces || split_vertices || flipped_faces ||
               unreferenced_vertices;
    }
    /// "welded 12 vertices, removed 3 degenerate faces, ..." or "nothing to repair".
    std::string summary() const;
};

/// Repairs `mesh` in place (normals, if any, follow their vertices). Deterministic. Non-manifold
/// edges (three or more faces) are kept: the simplifier locks them.
RepairReport repair(TriangleMesh& mesh, const RepairOptions& options = {});

}  // namespace pnsimp
