// The stages of simplify() after the collapses (internal; docs/method.md#the-pipeline): placing a
// base on the input, its fit, flat patches in either order, the Hausdorff pass, and the
// measurement of the output. Each records a StageReport.
#pragma once
#include <chrono>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "collapse/attribute_quadrics.h"
#include "collapse/collapse_mesh.h"
#include "fit/fit_pn_surface.h"
#include "fit/flat_patches.h"
#include "pipeline/config.h"
#include "pnsimp/measure.h"

namespace pnsimp {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// What every stage of one run shares: the surface the output approximates (in the run's
/// unit-diagonal frame), its normals and closest-point index, and the run's settings.
struct RunContext {
    RunContext(const Config& c, const TriangleMesh& t, const std::vector<Vec3>& n) : config(c), target(t), target_normals(n) {}
    const Config& config;
    const TriangleMesh& target;
    const std::vector<Vec3>& target_normals;
    const SurfaceIndex* index = nullptr;  ///< of target (built where a stage needs it)
    double scale = 1;                     ///< model units per unit of the frame
    FitOptions fit;                       ///< the fit as the run uses it
    FlatPatchOptions flat;                ///< flat patches as the run uses them
    std::vector<StageReport>* stages = nullptr;
    /// The input's attribute seams, as vertex pairs of the engine's input: every collapse keeps
    /// them (docs/method.md#attributes).
    const std::vector<EdgePair>* seams = nullptr;
    const HeldPoints* held = nullptr;  ///< the seams' points, in the frame: no stage moves them
    const CornerAttributes* attributes = nullptr;  ///< the input's per face corner (attribute quadrics)
    /// The caller's progress (Config::progress) as the stages report it: the first engine's
    /// fraction of its collapses, then 1 from every later stage and measurement, so that a cancel
    /// is seen within a fraction of a second wherever the run is.
    std::function<bool(double)> progress;

    /// The same run with another config (a candidate's creases and flat patches).
    RunContext with_config(const Config& c) const {
        RunContext r(c, target, target_normals);
        r.index = index;
        r.scale = scale;
        r.fit = fit;
        r.flat = flat;
        r.stages = stages;
        r.seams = seams;
        r.held = held;
        r.attributes = attributes;
        r.progress = progress;
        return r;
    }

    /// Appends a stage's report (errors in the frame's units, converted to model units here).
    void record(std::string name, const std::string& candidate, double seconds, bool kept = true, double rms_before = 0,
                double rms_after = 0) const;
};

/// What placing one candidate base did (distances in model units).
struct PlacementReport {
    std::size_t surface_moves_refused = 0, base_crease_edges = 0, crease_copies = 0;
    double fit_rms_before = 0, fit_rms_after = 0;
    bool fit_kept = false, fit_skipped = false, fit_positions = false;
    std::size_t flat_faces = 0, flat_copies = 0;
    double flat_rms_before = 0, flat_rms_after = 0, flat_rms_fit_first = 0, flat_rms_flat_first = 0;
    bool flat_first = false;
    /// The maximum distance of the placed base's PN surface that its last fit's check measured
    /// (at the check's factor); -1 where no check measured the base as it is returned.
    double fit_check_max = -1;
};

/// The RMS of a placed base's PN surface as its placement measured it last: the fit's check, or
/// flat patches' if they were kept (infinite if the fit was skipped: nothing was measured).
inline double placed_rms(const PlacementReport& s) {
    if (s.fit_skipped) return std::numeric_limits<double>::infinity();
    if (s.flat_faces > 0) return s.flat_rms_after;
    return s.fit_kept ? s.fit_rms_after : s.fit_rms_before;
}

/// A base as the engine left it becomes the output base: on the input with its normals
/// (Config::surface; flat QEM's carried base gets angle-weighted normals), its creases split,
/// the fit, flat patches after the fit and, with `both_orders`, before it (the lower RMS kept).
TriangleMesh place_base(TriangleMesh base, const std::vector<EdgePair>& creases, const RunContext& ctx,
                        const std::string& candidate, PlacementReport& report, bool both_orders = true);

/// Flat patches before the fit: on a placed base not yet fitted, flat patches, then the fit, flat
/// patches and the fit again, where the flattened base is within 2× of `gate` (model units; the
/// RMS to beat). `base` is left as it ends; rms is infinite where the order did not run through.
struct FlatFirst {
    double rms = std::numeric_limits<double>::infinity();  ///< model units
    double rms_unfitted = 0;                               ///< before anything (model units)
    std::size_t faces = 0, copies = 0;
    double fit_rms_before = 0, fit_rms_after = 0;
    bool fit_kept = false;
};
FlatFirst flat_first_order(TriangleMesh& base, double gate, const RunContext& ctx, const std::string& candidate);
/// A flat-first result taken: the placement's flat-patch figures describe it.
void take_flat_first(const FlatFirst& ff, PlacementReport& s);

/// The Hausdorff pass (docs/method.md#the-hausdorff-pass): a last fit weighing the points
/// furthest from the other surface, kept only if the check's maximum falls. It runs twice, with
/// and without mending normals that end up against a face, and the lower maximum is kept.
/// `goal`, `goal_rms` (frame units, 0 = none): see FitOptions::tail_goal. `start`: the base's
/// check as surface_check() measured it, if the caller has it (not measured again).
struct Pass {
    FitReport report;
    double max_plain = 0, max_mended = 0;  ///< each run's maximum after (before, if undone)
    bool mended = false;                   ///< the mended run was kept
};
Pass hausdorff_pass(TriangleMesh& base, const RunContext& ctx, const std::string& candidate, double goal = 0,
                    double goal_rms = 0, std::optional<DistanceReport> start = std::nullopt);
/// The fit's own check of a placed base (the PN surface at the fit's check factor against the
/// target): what the fit and the Hausdorff pass start from.
DistanceReport surface_check(const TriangleMesh& base, const RunContext& ctx);
/// The pass's figures in the report (model units).
void record_pass(const Pass& p, double scale, SimplifyReport& r);

/// The error of a placed base as it will be used (flat for a flat output, the PN surface at the
/// error factor for a PN base), against the target, with `samples` area samples per direction
/// (0: measure's default).
DistanceReport measure_as_used(const TriangleMesh& placed, const RunContext& ctx, std::size_t samples);
/// The same if its max is at most `bound`, else nothing, decided early; `max_seen` as there
/// (measure/measure_within.h).
std::optional<DistanceReport> measure_as_used_within(const TriangleMesh& placed, const RunContext& ctx, std::size_t samples,
                                                     double bound, double* max_seen = nullptr);

/// Area samples per direction of the output's measurement unless asked for more: enough for its
/// RMS to about two significant digits, at a tenth of a default run or less
/// (docs/method.md#measuring-the-output).
inline constexpr std::size_t kOutputSamples = 50000;

}  // namespace pnsimp
