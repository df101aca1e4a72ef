// pnsimp — the research knobs behind SimplifyOptions::quality, and the paper's feature metric.
//
// A quality level is a set of these knobs (expert_options() returns it); simplify() with an
// ExpertOptions uses the knobs as given instead. docs/method.md says what each does and
// docs/measurements.md what measurement found; the defaults are what measured best.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"

namespace pnsimp {

/// How a feature value F becomes a weight (docs/method.md#feature-weights).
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

/// What a merged vertex's feature weight becomes (the paper does not say; docs/method.md#feature-weights).
enum class WeightInheritance {
    Max,  ///< the larger: a feature, once found, stays protected
    Sum,  ///< the sum: measured lower error than Max with the weights on (docs/measurements.md#feature-weights)
};

/// How the PN metric mixes its three terms Q_v, Q_w, Q_e (docs/method.md#the-lambda-mix).
enum class LambdaMix {
    Auto,        ///< Raw with feature weights, Normalized without (each measured the better there)
    Normalized,  ///< each term divided by the trace of its 3×3 part before the λ mix
    Raw,         ///< the paper's sum of unnormalized terms (eq. 5)
};

/// Where the base mesh's vertices and normals come from (docs/method.md#placement-on-the-input).
enum class BaseNormals {
    Auto,     ///< Fit with positions for a PN base, Carried for a flat one
    Carried,  ///< the paper: the engine's positions, normals normalize(n1 + n2) carried through
              ///< the collapses (flat: angle-weighted normals of the output)
    Surface,  ///< each vertex moves to its closest point on the input and takes the input's
              ///< smoothed normal there; a move that would flip a face is not made
    Fit,      ///< Surface, then a least-squares fit of the normals (with fit_positions also the
              ///< positions) of the PN surface to the input, undone if its measured RMS does not fall
};

struct ExpertOptions {
    /// The cost model of the collapses (unset: the output's metric; Quality::Fast: QEM).
    std::optional<Metric> collapse_metric;
    LambdaMix lambda_mix = LambdaMix::Auto;
    /// PN mix (Q_v, Q_w, Q_e): three non-negative numbers summing to 1, or all zero for the mix's
    /// own: (0.6, 0.39, 0.01) normalized, the paper's (0.5, 0.25, 0.25) raw.
    std::array<double, 3> lambda = {0, 0, 0};
    bool features = false;  ///< multiply PN costs by w_v1 + w_v2 (the paper's feature weights)
    FeatureOptions feature;
    WeightInheritance inheritance = WeightInheritance::Max;
    bool use_file_normals = false;  ///< PN: the mesh's own normals instead of angle-weighted ones
    BaseNormals base_normals = BaseNormals::Auto;
    bool fit_positions = false;  ///< with BaseNormals::Fit: also fit positions (Auto always does)
    /// After the fit, make flat each face whose flat triangle is much closer to the input than its
    /// patch (kept only if the RMS falls, then the fit runs again). Unset: on with creases.
    std::optional<bool> flat_patches;
    /// Also simplify with flat QEM, place and fit that base alike, and keep the base whose PN
    /// surface measures the lower RMS (with flat patches, flat QEM's own base made flat first is a
    /// third candidate). Not with max_error or a reference.
    bool qem_trial = false;
    /// A last fit that weighs the points furthest from the other surface more, kept only if the
    /// check's maximum falls for at most 1 % more RMS (docs/method.md#the-hausdorff-pass). Not
    /// with max_error.
    bool hausdorff_pass = false;
    /// Where qem_trial and hausdorff_pass are off, both where they pay (Quality::Default;
    /// docs/method.md#the-adaptive-default): flat QEM's own output is measured; where the PN
    /// base's RMS is above 0.8× its RMS, candidates are built with creases (the crease angle, else
    /// 40° on straight lines only: crease_max_turn_deg) and flat patches, and the lowest RMS is
    /// kept; where the kept base's maximum is above flat QEM's, the Hausdorff pass runs with that
    /// maximum as its goal. Only for a PN base with a fit, without max_error or a reference.
    bool adaptive = false;
    /// A collapse is refused if a face around the new vertex turns by more than this (degrees).
    double max_normal_change_deg = 60.0;
    /// Inputs of 2^18 faces or more collapse in spatial tiles, on all cores at once, then once more
    /// over the stitched tiles (docs/method.md#tiles); false: one greedy run over the whole mesh.
    /// Not with creases, attribute seams or attribute costs, which always run whole.
    bool tiles = true;
    /// Crease lines of fewer input edges than this are dropped as noise (0 or 1: none dropped).
    std::size_t crease_min_edges = 5;
    /// ... and lines shorter than this many edges of the base at its target (0: not by length).
    double crease_min_base_edges = 2.0;
    /// ... and lines turning by more than this on average where two of their edges meet (degrees,
    /// 0: any). Unset: 30 for the adaptive default's own creases (the crease angle unset), else 0.
    std::optional<double> crease_max_turn_deg;
    /// Weight of the attributes' error in the collapse cost (docs/method.md#attribute-quadrics):
    /// an attribute deviation δ (texture units, colour in [0, 1]) costs as much as a distance of
    /// √weight · δ in the unit-diagonal frame. 0: attributes constrain through their seams only.
    double attribute_weight = 1.0;
    /// Weight of the boundary-preserving planes relative to one face plane (unset: 10 for QEM, 30
    /// for PN, whose planes are many more per collapse).
    std::optional<double> boundary_weight;
    /// The surface the output approximates when it is not the input itself (a level simplified
    /// from a finer level): the placement, the fit and every measurement use it. Not owned.
    const TriangleMesh* reference = nullptr;
};

/// The knobs `options.quality` stands for (with `options.metric`).
ExpertOptions expert_options(const SimplifyOptions& options);

/// The paper's method exactly: the PN metric with its raw λ = (0.5, 0.25, 0.25), feature weights
/// (step rule, l = 7, 70th percentile, max inheritance), the engine's carried normals, no
/// creases (set SimplifyOptions::crease_angle_deg to 0 with it).
ExpertOptions paper_method();

/// simplify() with these knobs instead of the quality's (`options.quality` is then ignored).
SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options, const ExpertOptions& expert);
SimplifyResult simplify(TriangleMesh&& input, const SimplifyOptions& options, const ExpertOptions& expert);

/// Per-vertex mean curvature H = (k1 + k2)/2 by Rusinkiewicz 2004: a curvature tensor per face
/// from the normal differences along its edges, rotated into each corner's tangent frame and
/// averaged with mixed Voronoi-area weights. Positive where the surface bends away from
/// `normals` (a sphere with outward normals has H = +1/r). `normals`: #V unit normals oriented
/// like the faces. Vertices with no non-degenerate face get 0. Units: 1/length.
std::vector<double> mean_curvature(const TriangleMesh& mesh, const std::vector<Vec3>& normals, int threads = 0);

struct FeatureField {
    std::vector<double> mean_curvature;  ///< H_i
    std::vector<double> metric;          ///< F(i) = mean over neighbours j of ‖H_i n_i − H_j n_j‖²
    std::vector<double> weight;          ///< w_i ≥ 1
    double alpha = 0;                    ///< the percentile value of F
};

/// The paper's feature metric and weights on the whole mesh (docs/method.md#feature-weights).
/// Unreferenced vertices get F = 0, w = 1. If α = 0 (most of the mesh has F = 0, e.g. a plane),
/// every vertex with F > 0 gets w = l. Throws Error(InvalidArgument) for a percentile outside
/// [0, 100] or scale < 1.
FeatureField compute_features(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                              const FeatureOptions& options = {});

}  // namespace pnsimp
