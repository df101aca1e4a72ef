// What a simplify() call runs, resolved from its options and the quality's (or the caller's)
// knobs (internal): every stage reads this, never the public options.
#pragma once
#include <array>
#include <cstddef>
#include <functional>
#include <optional>

#include "pnsimp/expert.h"
#include "pnsimp/simplify.h"

namespace pnsimp {

/// Quality::Best's near tie: a candidate whose placed RMS is within this factor of the lowest
/// (the lower maximum of the tie is kept; docs/method.md#candidates-and-the-choice).
inline constexpr double kTrialTieMargin = 1.05;
/// How much more the Hausdorff pass weighs the furthest points at most.
inline constexpr double kHausdorffPassWeight = 30;
/// With candidates and flat patches: a pass reaching flat QEM's maximum, or a switch to a
/// candidate within it, may cost up to this factor of the lowest RMS.
inline constexpr double kHausdorffSwitchMargin = 1.25;
/// The adaptive default builds the candidates where its PN base's placed RMS is above this
/// factor of flat QEM's own output's: there they gained most (docs/measurements.md, "The
/// adaptive default").
inline constexpr double kCandidateGate = 0.8;
/// The adaptive default's own creases (the angle not given): at this angle, on lines that turn
/// by at most kAutoCreaseTurnDeg on average. Noise and a scan's folds make zigzag lines whose
/// edges turn by 40-90° where they meet; a CAD part's edges, tessellated, run straight or bend
/// smoothly, under 15° on average (docs/method.md#creases).
inline constexpr double kAutoCreaseAngleDeg = 40;
inline constexpr double kAutoCreaseTurnDeg = 30;

struct Config {
    Metric output = Metric::PN;    ///< what the result is: a PN base, or flat
    Metric collapse = Metric::PN;  ///< the engine's cost model
    std::string quality;           ///< for the report: "fast", "default", "best", "expert"

    // Targets, as given (resolved_targets() turns them into counts).
    std::size_t target_faces = 0, target_vertices = 0;
    double target_ratio = 0, max_error = 0;
    bool max_error_relative = false;  ///< until run_pipeline() scales it by the repaired input's diagonal
    int error_factor = 4;
    bool measure = true;
    std::size_t error_samples = 0;
    int threads = 0;
    double max_memory_mib = 0;  ///< SimplifyOptions::max_memory_mib
    std::function<bool(double)> progress;
    std::optional<TileRunner> tile_runner;
    std::optional<RepairOptions> repair;

    // The PN metric.
    std::array<double, 3> lambda{};
    bool lambda_normalized = true;
    bool features = false;
    FeatureOptions feature;
    WeightInheritance inheritance = WeightInheritance::Max;
    bool use_file_normals = false;

    // The base.
    bool surface = false;        ///< vertices moved onto the input with its normals
    bool fit = false;            ///< then the PN surface fitted to the input
    bool fit_positions = false;  ///< the fit moves positions too
    bool flat_patches = false;
    bool qem_trial = false, hausdorff_pass = false;
    bool adaptive = false;                   ///< ExpertOptions::adaptive, where it applies
    bool adaptive_candidates = true;         ///< ... with its candidates (false: the budget left them out)
    double candidate_crease_angle_deg = 40;  ///< the adaptive candidates' creases
    double candidate_crease_max_turn_deg = 0;
    bool candidate_flat_patches = true;      ///< ... and flat patches
    double max_normal_change_deg = 60;
    bool tiles = true;
    double crease_angle_deg = 0;
    std::size_t crease_min_edges = 5;
    double crease_max_turn_deg = 0;
    double crease_min_base_edges = 2;
    double attribute_weight = 1;
    std::optional<double> boundary_weight;  ///< unset: each cost model's own
    const TriangleMesh* reference = nullptr;

    /// The boundary planes' weight for an engine with this cost model: 10 for QEM (a face plane
    /// of the edge's squared length), 30 for PN (one unweighted sub-triangle plane, of which each
    /// collapse sees many more; docs/method.md#boundaries).
    double boundary_weight_for(Metric m) const { return boundary_weight ? *boundary_weight : m == Metric::PN ? 30.0 : 10.0; }
    /// Flat QEM with carried normals never reads the input's normals.
    bool normals_unused() const { return collapse == Metric::QEM && output == Metric::QEM && !surface && !reference; }
};

/// Resolves the options with `expert` (explicit knobs), or with the quality's own.
/// Throws Error(InvalidArgument) for options out of range or that contradict each other.
Config resolve_config(const SimplifyOptions& options, const ExpertOptions* expert);

/// The targets a run of `config` goes to for an input of `input_faces` faces: a face target
/// (faces, else ratio), else a vertex target; both 0 with only an error bound.
struct Targets {
    std::size_t faces = 0, vertices = 0;
};
Targets resolved_targets(const Config& config, std::size_t input_faces);

/// Throws Error(InvalidArgument) for a target above the input's size.
void check_targets(const Config& config, std::size_t faces, std::size_t vertices);

}  // namespace pnsimp
