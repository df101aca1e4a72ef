// pnsimp — edge-collapse simplification with the paper's PN metric or Garland–Heckbert QEM.
//
// Wu, Zheng, Yang, Cai, "Simplification of Meshes into Curved PN Triangles", APSIPA 2010,
// as restated in SPEC §3–§5:
//   1. vertex normals (angle-weighted by default) and the PN patch of every input face, split in
//      four at its boundary midpoints;
//   2. vertex quadrics Q_v (corner sub-triangles) and edge-midpoint quadrics Q_m;
//   3. optional feature weights from mean curvature (SPEC §4);
//   4. every edge gets its optimal position v* and weighted cost in a priority queue;
//   5. pop the cheapest legal edge, collapse it, accumulate quadrics, refresh affected costs;
//   6. stop at the target (faces or vertices) or when no legal collapse is left.
// The QEM metric replaces 2.–3. with area-weighted plane quadrics of the flat input faces.
#pragma once
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include "pnsimp/features.h"
#include "pnsimp/mesh.h"

namespace pnsimp {

enum class Metric {
    PN,   ///< SPEC §3: λ1 Q_v + λ2 Q_w + λ3 Q_e on the PN reference surface
    QEM,  ///< Garland & Heckbert 1997: area-weighted face planes, optimal placement
};

/// Where the base mesh's vertices and normals come from at the end (SPEC §7, beyond the paper).
enum class BaseNormals {
    Auto,     ///< Fit with positions for the PN metric (measured best, docs/results.md), Carried for QEM
    Carried,  ///< the paper: the engine's positions, normals normalize(n1 + n2) carried through collapses
              ///< (QEM: angle-weighted normals of the output)
    Surface,  ///< each vertex moves to its closest point on the input and takes the input's smoothed
              ///< normal there (barycentric blend of the input's vertex normals); a move that would
              ///< flip a face around the vertex is not made
    Fit,      ///< Surface, then a least-squares fit of the normals (and, with fit_positions, the
              ///< positions) of the PN surface to the input (fit.h); undone if it does not lower
              ///< the measured RMS distance
};

/// What a merged vertex's feature weight becomes (SPEC §4; the paper does not say).
enum class WeightInheritance { Max, Sum, Mean };

/// How the PN metric mixes its three terms Q_v, Q_w, Q_e (SPEC §3, §7).
enum class LambdaMix {
    Auto,        ///< Raw with feature weights, Normalized without (each measured the better there)
    Normalized,  ///< each term divided by the trace of its 3×3 part (for Q_v its weighted plane count;
                 ///< 6 for Q_e's two points) before the λ mix, so that the mix does not drift with the
                 ///< number of planes merged (SPEC §7); docs/results.md measures it against Raw
    Raw,         ///< the paper's sum of unnormalized terms (eq. 5)
};

/// SimplifyOptions::qem_trial: a near tie is a candidate whose placed RMS is within this factor
/// of the lowest (the lower maximum of the tie is kept).
inline constexpr double kTrialTieMargin = 1.05;
/// SimplifyOptions::hausdorff_pass: how much more the furthest points weigh at most
/// (FitOptions::tail_weight); the RMS rise it may cost is FitOptions{}.tail_rms_rise.
inline constexpr double kHausdorffPassWeight = 30;
/// SimplifyOptions::hausdorff_pass with qem_trial: a pass reaching flat QEM's maximum, or a
/// switch to a candidate within it, may cost up to this factor of the lowest RMS (man 2000 took
/// 1.13×; unbounded, suzanne at 300 faces traded 1.67×).
inline constexpr double kHausdorffSwitchMargin = 1.25;

struct SimplifyOptions {
    Metric metric = Metric::PN;
    // Target: the first of these that is set (> 0) is used; faces take precedence.
    std::size_t target_faces = 0;     ///< stop when #F ≤ this
    std::size_t target_vertices = 0;  ///< stop when #V ≤ this
    double target_ratio = 0;          ///< (0, 1]: stop when #F ≤ ratio · input #F
    /// Error bound (model units; 0 = none), alone or with a target (whichever stops first): the
    /// symmetric Hausdorff distance between the input and the output as it will be used (flat
    /// for QEM, the PN surface tessellated at error_factor for PN), measured as
    /// measure_distance does with default options, is at most this. The engine runs to the
    /// target, then a search over its collapses (the input itself first, then galloping down
    /// from the simplest output, then bisection) measures real outputs and keeps the longest
    /// prefix within the bound (stats: error_probes, next_collapse_error, error_bound_stop).
    double max_error = 0;
    int error_factor = 4;             ///< PN: the tessellation factor at which the error is measured
    bool measure_output = false;      ///< measure the output's error (stats.measured_*) without a bound
    std::size_t error_samples = 0;    ///< area samples per direction of those measurements (0 = measure's default)
    /// The surface the output approximates when it is not the input itself (a level of detail
    /// simplified from a finer level): the placement, the fit and every error measurement use
    /// it instead of the input. Not owned; must outlive the call.
    const TriangleMesh* reference = nullptr;

    /// PN: how the terms are mixed. Auto uses Raw with `features`: normalized terms lose the area
    /// scale the feature weights multiply (bunny 1 %, PN4 RMS 0.20 % normalized against 0.12 % raw).
    LambdaMix lambda_mix = LambdaMix::Auto;
    /// PN mix (Q_v, Q_w, Q_e): three non-negative numbers summing to 1, or all zero for the mix's
    /// own: (0.6, 0.39, 0.01) normalized, the paper's (0.5, 0.25, 0.25) raw (resolved_lambda()).
    std::array<double, 3> lambda = {0, 0, 0};
    bool features = false;           ///< multiply PN costs by w_v1 + w_v2 (SPEC §4)
    FeatureOptions feature;          ///< l, percentile, rule
    WeightInheritance inheritance = WeightInheritance::Max;
    bool use_file_normals = false;   ///< PN: the mesh's own normals instead of angle-weighted ones
    BaseNormals base_normals = BaseNormals::Auto;
    bool fit_positions = false;      ///< BaseNormals::Fit: also fit positions (not of boundary or crease
                                     ///< vertices); BaseNormals::Auto with the PN metric always does
    /// PN with a fit (BaseNormals::Fit or Auto): after the fit, a face whose flat triangle is
    /// much closer to the input than its PN patch is made flat (its edges to curved faces become
    /// creases stored as split vertices), kept only if the surface's RMS falls, then the fit runs
    /// again (SPEC §7). Unset: on where the base is split anyway (crease_angle_deg > 0), so that
    /// the default base stays one closed mesh by index (resolved_flat_patches).
    std::optional<bool> flat_patches;
    /// PN with a fit, without max_error or reference: also simplify with flat QEM (same target,
    /// boundaries and creases), place and fit that base the same way, and keep whichever base's
    /// PN surface has the lower RMS distance to the input in the fit's check (N = 4). The PN
    /// metric's base is not always the better start for the fit (docs/results.md); costs a second
    /// engine run and placement.
    bool qem_trial = false;
    /// PN with a fit, without max_error: a last fit of the kept base that weighs the points
    /// furthest from the other surface (both directions) up to kHausdorffPassWeight times more,
    /// kept only if the check's maximum distance falls and its RMS rises by at most
    /// FitOptions{}.tail_rms_rise (1 %). It runs twice from the same base, plain and with
    /// FitOptions::mend_normals and crease_positions; the lower maximum of the kept runs wins.
    /// With qem_trial and flat patches, if the kept base's maximum is still above that of flat
    /// QEM's own output (flat, as `--metric qem` gives it), the candidate with the lowest RMS
    /// among those within it (and within kHausdorffSwitchMargin of the lowest RMS) is kept instead
    /// (and gets the pass).
    bool hausdorff_pass = false;

    /// A collapse is refused if any face around the new vertex turns by more than this angle
    /// (degrees) or loses its area. 60° keeps folds out while allowing collapses across mild
    /// creases; a face that is turned by ≥ 90° is a flip.
    double max_normal_change_deg = 60.0;
    /// Creases (SPEC §7): an interior edge whose two faces' normals differ by more than this angle
    /// (degrees; 0 = off) is a crease. Crease vertices (two crease edges) may only slide along
    /// their crease into a neighbour on it, the loose end of a crease (one crease edge) only
    /// retreat along it; corners (three or more crease edges) stay; a collapse onto a crease or
    /// corner vertex keeps that vertex's position. A PN base stores its creases as split vertices
    /// (one copy per side, at the same position, each with its side's normal), which every
    /// tessellation of it reads as creases with no angle given.
    double crease_angle_deg = 0.0;
    /// Crease lines (chains of crease edges between loose ends and corners) of fewer input edges
    /// than this are dropped as noise, repeatedly (SPEC §7); 0 or 1 keeps every crease edge.
    std::size_t crease_min_edges = 5;
    /// ... and crease lines shorter than this many edges of the base at its target (the edge of
    /// an equilateral triangle of the input's area over the target face count; vertex target:
    /// twice its faces) are dropped too: a feature that the base cannot draw with two edges
    /// only holds collapses back (man 1000: 757 crease edges, mean error 0.43 % against 0.27 %;
    /// docs/method.md). 0 = by input edges only; no effect with only an error bound.
    double crease_min_base_edges = 2.0;
    /// Weight of the boundary-preserving planes (Garland & Heckbert): perpendicular to each open
    /// boundary edge's face; relative to one face plane. Unset: the metric's own
    /// (resolved_boundary_weight: 10 for QEM, 30 for PN).
    std::optional<double> boundary_weight;

    int threads = 0;  ///< 0 = all cores; the result does not depend on it
    /// Called about every 1 % of the collapses with the fraction done; return false to cancel
    /// (simplify then throws Error(Cancelled)).
    std::function<bool(double)> progress;
};

/// The paper's λ mix (SPEC §3, eq. 5): λ = (0.5, 0.25, 0.25) over raw terms.
inline void use_paper_lambda_mix(SimplifyOptions& o) {
    o.lambda = {0.5, 0.25, 0.25};
    o.lambda_mix = LambdaMix::Raw;
}

/// The λ mix a simplify() call with these options uses: Auto and an all-zero λ resolved.
struct ResolvedLambda {
    std::array<double, 3> lambda;
    bool normalized;
};
inline ResolvedLambda resolved_lambda(const SimplifyOptions& o) {
    const bool normalized = o.lambda_mix == LambdaMix::Normalized || (o.lambda_mix == LambdaMix::Auto && !o.features);
    const bool unset = o.lambda[0] == 0 && o.lambda[1] == 0 && o.lambda[2] == 0;
    if (!unset) return {o.lambda, normalized};
    return {normalized ? std::array<double, 3>{0.6, 0.39, 0.01} : std::array<double, 3>{0.5, 0.25, 0.25}, normalized};
}

/// The boundary weight a simplify() call with these options uses. QEM weighs a boundary plane
/// like a face plane of the edge's squared length; PN like one of its unweighted sub-triangle
/// planes, of which each collapse sees many more, so PN's plane needs the larger weight: on the
/// open meshes of docs/results.md 30 keeps the boundaries of a PN base closer to the input's
/// (Hausdorff) at the same mean error.
inline double resolved_boundary_weight(const SimplifyOptions& o) {
    return o.boundary_weight ? *o.boundary_weight : o.metric == Metric::PN ? 30.0 : 10.0;
}

/// The targets a simplify() call with these options runs to, for an input of `input_faces`
/// faces: a face target (target_faces, else target_ratio of the input), else a vertex target;
/// both 0 with only an error bound (as far as legal).
struct ResolvedTargets {
    std::size_t faces = 0, vertices = 0;
};
inline ResolvedTargets resolved_targets(const SimplifyOptions& o, std::size_t input_faces) {
    if (o.target_faces) return {o.target_faces, 0};
    if (o.target_ratio > 0) return {std::size_t(std::llround(o.target_ratio * double(input_faces))), 0};
    return {0, o.target_vertices};
}

/// Whether a simplify() call with these options makes flat patches (see flat_patches).
inline bool resolved_flat_patches(const SimplifyOptions& o) {
    return o.metric == Metric::PN && (o.flat_patches ? *o.flat_patches : o.crease_angle_deg > 0);
}

enum class StopReason { Target, NoLegalCollapse, ErrorBound };

struct SimplifyStats {
    std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
    std::size_t collapses = 0;
    std::size_t degenerate_input_faces = 0;  ///< repeated-index faces dropped before simplifying
    std::size_t locked_vertices = 0;         ///< on non-manifold edges or vertices: never moved
    std::size_t crease_edges = 0;            ///< input crease edges: over crease_angle_deg, on lines of ≥ crease_min_edges
    /// PN base with creases: base edges on a crease, and the vertex copies added to store them
    /// as split vertices (SPEC §7).
    std::size_t base_crease_edges = 0, crease_copies = 0;
    // Candidates popped from the queue and refused, by reason.
    std::size_t rejected_link = 0;      ///< would break manifoldness (link condition)
    std::size_t rejected_flip = 0;      ///< a face would turn more than max_normal_change_deg or vanish
    std::size_t rejected_boundary = 0;  ///< would join two boundaries through the interior
    std::size_t rejected_locked = 0;    ///< both ends locked
    double max_cost = 0;                ///< largest (weighted) cost accepted, in model units²
    double time_setup = 0, time_curvature = 0, time_queue = 0, time_collapse = 0, time_output = 0;  ///< s
    StopReason stop = StopReason::Target;
    std::string normals_source;  ///< "angle-weighted", "file" or "unused" (carried QEM reads no normals)
    std::string base_normals;  ///< "fit", "surface" or "carried": what the base mesh got
    std::size_t surface_moves_refused = 0;  ///< BaseNormals::Surface: vertices left in place (a face would flip)
    /// BaseNormals::Fit: symmetric RMS distance (model units) of the PN surface tessellated at
    /// N = 4 before and after the fit, and whether the fit was kept.
    double fit_rms_before = 0, fit_rms_after = 0;
    bool fit_kept = false;
    bool fit_skipped = false;    ///< the base was over FitOptions::max_faces faces
    bool fit_positions = false;  ///< the fit moved positions too
    double time_fit = 0;  ///< s
    /// flat_patches: faces made flat and the vertex copies added for their edges (0 if the
    /// check undid them), and the RMS of the PN surface before and after (model units).
    std::size_t flat_faces = 0, flat_copies = 0;
    double flat_rms_before = 0, flat_rms_after = 0;
    /// flat_patches with a fit, both orders: the placed RMS (model units) of the fit then flat
    /// patches, and of flat patches made before the fit (0 if none qualified there); whether the
    /// second was kept (it measured lower; flat_* then describe it, flat_rms_before being the
    /// RMS before anything was fitted).
    double flat_rms_fit_first = 0, flat_rms_flat_first = 0;
    bool flat_first = false;
    /// qem_trial: the RMS (model units) of the placed PN surface from each metric's base, and
    /// the base that was kept ("pn", "qem", or "qem-flat"; empty without the trial). With flat
    /// patches, trial_rms_qem_flat is that of flat QEM's own base (no creases, not moved onto
    /// the surface) with flat patches first (0 where that order did not run: no face qualified,
    /// or the flattened base measured over twice the better of the other two).
    double trial_rms_pn = 0, trial_rms_qem = 0, trial_rms_qem_flat = 0;
    /// qem_trial, a near tie (RMS within kTrialTieMargin of the lowest): the candidates
    /// in it were measured again by the same check and the lowest maximum kept; their maxima
    /// (model units; 0 for a candidate outside the tie, unless the Hausdorff pass looked for
    /// one within flat QEM's maximum).
    bool trial_tie = false;
    double trial_max_pn = 0, trial_max_qem = 0, trial_max_qem_flat = 0;
    std::string trial_kept;
    /// hausdorff_pass: the check's maximum and RMS (model units) before and after, and whether
    /// the pass was kept; each of its two runs' maximum after (before, where it was undone) and
    /// whether the second one (FitOptions::mend_normals and crease_positions) was kept (the
    /// lower maximum of the two kept runs).
    double hausdorff_max_before = 0, hausdorff_max_after = 0, hausdorff_rms_before = 0, hausdorff_rms_after = 0;
    double hausdorff_max_plain = 0, hausdorff_max_mended = 0;
    bool hausdorff_kept = false, hausdorff_ran = false, hausdorff_mended = false;
    /// hausdorff_pass with qem_trial and flat patches: the maximum (model units) of flat QEM's
    /// own output, flat, that the trial's candidates had to stay within (0: not measured).
    double hausdorff_flat_max = 0;
    /// The candidate first kept, whose maximum after the pass stayed above flat_max, where one
    /// within it was kept instead (empty otherwise).
    std::string hausdorff_switched_from;
    /// The output's measured error against the input (model units), as it will be used (see
    /// max_error): set with max_error or measure_output.
    bool measured = false;
    double measured_max = 0, measured_mean = 0, measured_rms = 0;
    double measured_diagonal = 0;           ///< diagonal of the input (or reference): relative = value / it
    bool max_error_met = false;             ///< with max_error: measured_max ≤ max_error
    std::size_t error_probes = 0;           ///< outputs measured by the error-bounded search
    double next_collapse_error = 0;         ///< measured error one collapse further (0: not measured)
    std::string error_bound_stop;           ///< why the error-bounded search stopped where it did
};

struct SimplifyResult {
    /// The base mesh with the per-vertex normals that define its PN surface (see BaseNormals).
    TriangleMesh mesh;
    SimplifyStats stats;
};

/// Simplifies `input` (not modified). Degenerate faces are dropped; non-manifold edges and
/// vertices are locked (never moved or removed); boundaries are kept (no hole opened or closed).
/// Does not promise to reach the target: it stops early when no legal collapse is left and says
/// so in stats.stop. Deterministic: same input and options give the same output.
/// Throws Error(InvalidArgument) for no target, a target above the input size, λ not summing
/// to 1 or negative, and Error(Cancelled) if `progress` returns false.
SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options);
/// The same, working in the input's own memory (it is left empty): one copy of the mesh less.
SimplifyResult simplify(TriangleMesh&& input, const SimplifyOptions& options);

}  // namespace pnsimp
