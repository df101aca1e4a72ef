// Flat patches (beyond the paper, docs/method.md#flat-patches): where the original is flat, a base face's flat
// triangle is closer to it than the curved PN patch through the same corners (a CAD part's
// facets: flat QEM reproduces them exactly, a PN surface rounds every edge between them).
#pragma once
#include <cstddef>
#include <optional>

#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"

namespace pnsimp {

struct FlatPatchOptions {
    /// A face is made flat if the mean squared distance of its flat triangle's points (the grid
    /// at factor 4) to the original is below `ratio` times its PN patch's, and its patch is
    /// further than 1e-7 of the original's diagonal (RMS over the grid).
    double ratio = 0.5;
    /// Two adjacent flat faces whose normals differ by less than this (radians) share their
    /// corners (one plane); otherwise the edge between them is a crease.
    double coplanar_angle = 1e-4;
    MeasureOptions check;  ///< the final check (samples 0: as fit_pn_surface's check)
    /// The check's RMS of `base` as given, if the caller has it already (fit_pn_surface's
    /// rms_after with the same check): not measured again. Unset: measured here.
    std::optional<double> rms_before;
    int threads = 0;
};

struct FlatPatchReport {
    std::size_t faces = 0;   ///< faces made flat (0 if the check undid them)
    std::size_t copies = 0;  ///< vertex copies added to store their edges as split creases
    double rms_before = 0, rms_after = 0;  ///< symmetric RMS of the PN surface at N = 4, model units
    bool kept = false;
};

/// Makes flat the faces of `base` (with unit normals, creases stored as split vertices, layout
/// angle 0) whose flat triangle is much closer to `original` than their PN patch: each one's
/// edges to curved faces (and to flat faces in another plane) become creases stored as split
/// vertices, its corners take its face normal, so its three boundary cubics are straight and
/// the patch is its triangle. Positions do not move: the surface stays watertight. The symmetric
/// RMS of the surface tessellated at N = 4 is measured before and after, and `base` is restored
/// unless it fell.
FlatPatchReport flatten_patches(TriangleMesh& base, const TriangleMesh& original, const SurfaceIndex& index,
                                const FlatPatchOptions& options = {});

}  // namespace pnsimp
