// pnsimp — mean curvature and the paper's feature metric (SPEC §4, paper §III.C).
#pragma once
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// Per-vertex mean curvature H = (k1 + k2)/2 by Rusinkiewicz 2004 ("Estimating curvatures and
/// their derivatives on triangle meshes"): a curvature tensor per face from the normal
/// differences along its edges, rotated into each corner's tangent frame and averaged with
/// mixed Voronoi-area weights. Sign: positive where the surface bends away from `normals`
/// (a sphere with outward normals has H = +1/r). `normals`: #V unit normals oriented like the
/// faces. Vertices with no non-degenerate face get 0. Units: 1/length.
std::vector<double> mean_curvature(const TriangleMesh& mesh, const std::vector<Vec3>& normals, int threads = 0);

/// How a feature value F becomes a weight (SPEC §4, §7).
enum class WeightRule {
    Step,  ///< the paper's: w = l·F/α if F > α, else 1
    Ramp,  ///< continuous: w = 1 + (l − 1)·clamp(F/α − 1, 0, 1)
};

struct FeatureOptions {
    double scale = 7.0;          ///< l
    double percentile = 70.0;    ///< α is the value F exceeds at only (100 − percentile) % of vertices
    WeightRule rule = WeightRule::Step;
    int threads = 0;             ///< for the curvature: 0 = all cores; the result does not depend on it
};

struct FeatureField {
    std::vector<double> mean_curvature;  ///< H_i
    std::vector<double> metric;          ///< F(i) = mean over neighbours j of ‖H_i n_i − H_j n_j‖²
    std::vector<double> weight;          ///< w_i ≥ 1
    double alpha = 0;                    ///< the percentile value of F
};

/// SPEC §4 on the whole mesh. Unreferenced vertices get F = 0, w = 1. If α = 0 (most of the
/// mesh has F = 0, e.g. a plane), every vertex with F > 0 gets w = l (documented fallback).
/// Throws Error(InvalidArgument) for percentile outside [0, 100] or scale < 1.
FeatureField compute_features(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                              const FeatureOptions& options = {});

}  // namespace pnsimp
