// pnsimp — simplify a dense mesh into a base mesh of curved PN triangles (or a flat mesh), and
// chains of levels of detail.
//
// The method (docs/method.md): Wu, Zheng, Yang, Cai, "Simplification of Meshes into Curved PN
// Triangles", APSIPA 2010, beyond which pnsimp places the base on the input and fits its PN
// surface to it:
//   1. repair the input (optional, on by default), normalise it to a unit-diagonal frame;
//   2. collapse edges, cheapest first, under the paper's PN metric (or Garland–Heckbert's plane
//      quadrics), keeping the mesh manifold, unflipped and its creases (if asked for);
//   3. move the base's vertices onto the input and give them the input's normals there;
//   4. fit the PN surface's normals and positions to the input by least squares;
//   5. make flat the faces where the input is flat (with creases);
//   6. where it pays (Quality::Default: decided by measuring flat QEM's own output; Best:
//      always), also build other candidate bases, keep the one that measures best, and refit it
//      for its furthest points;
//   7. measure the output's error against the input.
// Each step is a stage whose time, error and outcome the report lists.
//
//   pnsimp::SimplifyOptions o;
//   o.target_faces = 2000;
//   const pnsimp::SimplifyResult r = pnsimp::simplify(mesh, o);
//   const pnsimp::TriangleMesh lod = pnsimp::tessellate(r.mesh, 4);  // its PN surface
//
// Research knobs (the λ mix, feature weights, the fit's modes, ...) are in pnsimp/expert.h.
#pragma once
#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pnsimp/mesh.h"
#include "pnsimp/tile_runner.h"

namespace pnsimp {

/// What the output is.
enum class Metric {
    PN,   ///< a base mesh whose curved PN surface (pn_surface.h) is the result
    QEM,  ///< a flat mesh, Garland & Heckbert 1997 (plane quadrics, optimal placement): the baseline
};

/// How hard simplify() works for a PN base (Metric::QEM ignores it). docs/results.md measures each.
enum class Quality {
    Fast,     ///< flat QEM's collapses and speed; the base's vertices on the input with its normals there
    Default,  ///< the PN metric's collapses, placed on the input, the PN surface fitted to it; where
              ///< flat QEM's own output measures close (a CAD part), its bases with the mesh's own
              ///< creases as candidates, and a last fit where flat QEM's maximum is lower
              ///< (docs/method.md#the-adaptive-default)
    Best,     ///< Default, plus creases at 40° unless chosen, flat QEM's bases as candidates (the lowest
              ///< measured error is kept), and a last fit for the furthest points: about 3× the time
};

struct SimplifyOptions {
    // Target: the first of these that is set (> 0) is used, in this order.
    std::size_t target_faces = 0;     ///< stop when #F ≤ this
    double target_ratio = 0;          ///< (0, 1]: stop when #F ≤ ratio · input #F, rounded to the nearest integer
    std::size_t target_vertices = 0;  ///< stop when #V ≤ this
    /// Error bound (model units; 0 = none), alone or with a target (whichever stops first): the
    /// measured symmetric Hausdorff distance between the input and the output as it will be used
    /// (flat for QEM, the PN surface tessellated at error_factor for PN) is at most this, and an
    /// output of the same run one collapse further, or with at most 2 % fewer faces, breaks it
    /// (report.over_faces; docs/method.md#the-error-bound).
    double max_error = 0;
    /// max_error is a fraction of the bounding-box diagonal of the input as simplified (repaired).
    bool max_error_relative = false;

    Metric metric = Metric::PN;
    Quality quality = Quality::Default;
    /// Sharp features: input edges whose two faces turn by more than this angle (degrees) are
    /// creases, kept through the simplification and stored in the base as split vertices (a copy
    /// per side, each with its side's normal), so tessellate() draws them with no angle given.
    /// 0 = none; unset: the quality's choice (Best: 40; Default: 40 on straight crease lines, in
    /// its candidates only; Fast: none).
    std::optional<double> crease_angle_deg;

    /// Repair the input first (weld bit-identical vertices, drop degenerate and duplicate faces,
    /// split non-manifold vertices, orient components, drop unreferenced vertices; mesh.h), as
    /// the command line does; the report counts each step. Unset: the input as given (non-manifold
    /// edges and vertices are then locked, degenerate faces dropped).
    std::optional<RepairOptions> repair = RepairOptions{};

    /// Measure the output's error against the input (report.measured_*), as pnsimp measure does:
    /// area samples of both surfaces, edge samples and every vertex, both directions.
    bool measure = true;
    /// Area samples per direction of that measurement; 0: 50,000, which state the RMS to about two
    /// significant digits (the Hausdorff distance is a lower bound; more samples can raise it).
    /// With max_error the output is decided at this count, 0 meaning default_sample_count()
    /// (measure.h); the search's other outputs are measured at fewer where that answers.
    std::size_t error_samples = 0;
    int error_factor = 4;  ///< PN: the tessellation factor at which the error is measured, [1, 64]

    int threads = 0;  ///< 0 = all cores; the result does not depend on it
    /// Peak memory (MiB; 0: this machine's physical memory) that the run, and a program that read
    /// the input as the command line does, stays within: where the estimate of the fastest way is above it, the
    /// input's closest-point index is the small tree (SurfaceIndex::Tree::Small: the same output,
    /// a few % slower); then, for Quality::Default, its candidates are left out (an output
    /// that differs only where they would have run: faceted parts); where even that estimate is
    /// above it, simplify throws Error(InvalidArgument) before any work. report.memory_* say
    /// what was chosen (with 0, only where the machine's memory decided). The overload
    /// that takes the input by const reference copies it first, which the estimate leaves out
    /// (24 bytes per vertex and 12 per face, more with normals and attributes).
    double max_memory_mib = 0;
    /// Called from the calling thread with 0 between and within the set-up's steps (repair, the
    /// engine's mesh, costs and queue), the fraction of the collapses done (every 1 % and at least
    /// every quarter second), then 1 between and within the later stages (fit, candidates,
    /// measurement): on 4M faces at most 0.74 s apart, with a 60,000-face base 0.51 s
    /// (docs/python.md); return false to cancel (simplify then throws Error(Cancelled)).
    std::function<bool(double)> progress;
    /// Where the tiles of a large input run (pnsimp/tile_runner.h). Unset: on this process's
    /// threads. Set, the output is the same; `progress` then moves as the runner reports.
    std::optional<TileRunner> tile_runner;
};

enum class StopReason { Target, NoLegalCollapse, ErrorBound };

/// One step of the pipeline as it ran.
struct StageReport {
    std::string name;       ///< "attribute source", "repair", "collapse", "placement", "fit", "flat patches", "flat reference", "choice", "maximum check", "hausdorff pass", "measure", "attributes", ...
    std::string candidate;  ///< the candidate base it worked on ("pn", "qem", "qem-flat"); empty: the run's own
    double rms_before = 0, rms_after = 0;  ///< the stage's check of the PN surface (model units; 0: none)
    bool kept = true;       ///< false: its result was undone or not chosen
    double seconds = 0;
};

/// What simplify() did, in figures. Distances are in model units unless named _rel.
struct SimplifyReport {
    std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
    std::size_t collapses = 0;
    StopReason stop = StopReason::Target;

    // The method as the options resolved it.
    std::string metric, collapse_metric;  ///< "pn" or "qem": the output's, and the collapses' cost model
    std::string quality;                  ///< "fast", "default", "best", or "expert" (explicit knobs)
    std::array<double, 3> lambda{};       ///< the PN metric's mix (Q_v, Q_w, Q_e)
    bool lambda_normalized = false, features = false;
    std::string feature_rule, feature_inheritance;
    double crease_angle_deg = 0;    ///< of the kept base's creases (0: none)
    double crease_max_turn_deg = 0; ///< ... on lines turning at most this much on average (0: any)
    std::size_t crease_min_edges = 0;
    double crease_min_base_edges = 0;

    // The input.
    bool repaired = false;
    RepairReport repair;
    std::size_t degenerate_input_faces = 0;  ///< repeated-index faces dropped before simplifying
    std::size_t locked_vertices = 0;         ///< on non-manifold edges or vertices: never moved
    std::string normals_source;              ///< "angle-weighted", "file" or "unused"
    /// The input's attributes (describe_attributes; empty: none), the seam edges the collapses
    /// kept, and the vertex copies the output's seams added (docs/method.md#attributes).
    std::string attributes;
    std::size_t attribute_seam_edges = 0, attribute_copies = 0;

    // The collapses.
    std::size_t crease_edges = 0;  ///< input crease edges kept (over the angle, on long enough lines)
    std::size_t rejected_link = 0, rejected_flip = 0, rejected_boundary = 0, rejected_locked = 0;
    double max_cost = 0;  ///< largest (weighted) cost accepted, model units²

    // The base.
    std::string base_normals;  ///< "fit", "surface" or "carried": where its normals came from
    std::size_t base_crease_edges = 0, crease_copies = 0;  ///< creases stored as split vertices
    std::size_t surface_moves_refused = 0;  ///< vertices left off the surface (a face would flip)
    /// The fit: the PN surface's RMS (at N = 4) before and after, kept or undone, skipped (too
    /// many faces), with positions.
    double fit_rms_before = 0, fit_rms_after = 0;
    bool fit_kept = false, fit_skipped = false, fit_positions = false;
    /// Flat patches: faces made flat and vertex copies added (0 if undone), the RMS before and
    /// after; both orders' RMS (fit then flat patches, flat patches first) and which was kept.
    std::size_t flat_faces = 0, flat_copies = 0;
    double flat_rms_before = 0, flat_rms_after = 0, flat_rms_fit_first = 0, flat_rms_flat_first = 0;
    bool flat_first = false;
    /// Flat QEM's own output measured flat (the adaptive default compares its PN base with it;
    /// model units, 0: not measured).
    double flat_reference_rms = 0, flat_reference_max = 0;
    /// The candidate bases (Quality::Best, or the default where its PN base measured no better
    /// than 0.8× flat QEM's RMS: candidates_tried): each one's placed PN surface's RMS (0: it
    /// did not run through) and, in a near tie, the maximum of the same check (0: not measured);
    /// which was kept ("pn", "pn-creases", "qem", "qem-flat"; empty without candidates).
    struct CandidateReport {
        std::string name;
        double rms = 0, max = 0;
    };
    std::vector<CandidateReport> candidates;
    bool candidates_tried = false, trial_tie = false;
    std::string trial_kept;
    /// Quality::Best's last fit for the furthest points: the check's maximum and RMS before and
    /// after, kept or undone, each of its two runs' maximum, whether the second (mending
    /// normals) won; flat QEM's own maximum it aimed for and the candidate it switched from.
    bool hausdorff_ran = false, hausdorff_kept = false, hausdorff_mended = false;
    double hausdorff_max_before = 0, hausdorff_max_after = 0, hausdorff_rms_before = 0, hausdorff_rms_after = 0;
    double hausdorff_max_plain = 0, hausdorff_max_mended = 0, hausdorff_flat_max = 0;
    std::string hausdorff_switched_from;

    // The output's error against the input, as it will be used (SimplifyOptions::measure).
    bool measured = false;
    double measured_max = 0, measured_mean = 0, measured_rms = 0;
    double measured_diagonal = 0;     ///< the input's bounding-box diagonal: _rel = value / it
    std::size_t error_samples = 0;    ///< area samples per direction of that measurement
    int error_factor = 0;             ///< PN: the tessellation factor it measured
    // With max_error.
    double max_error = 0;
    bool max_error_met = false;
    std::size_t error_probes = 0;      ///< outputs measured by the error-bounded search
    std::string error_bound_stop;      ///< why the search stopped where it did
    /// Where the bound stopped the search: the output of the same run with the most faces found
    /// beyond it (one collapse further, or at most 2 % fewer faces), and the largest distance
    /// measured on it (beyond the bound: the search measures such an output only until it knows,
    /// so its Hausdorff distance may be larger). 0: none was measured.
    std::size_t over_faces = 0;
    double over_error = 0;

    // With max_memory_mib: the estimated peak of the way chosen (MiB), whether its closest-point
    // index is the small tree, and whether the default's candidates were left out for it.
    double memory_budget_mib = 0, memory_estimate_mib = 0;
    bool small_tree = false, memory_without_candidates = false;

    std::vector<StageReport> stages;  ///< in the order they ran
    double seconds = 0;               ///< the whole call
};

struct SimplifyResult {
    /// The base mesh with the per-vertex normals that define its PN surface (creases stored as
    /// split vertices): tessellate(mesh, N) draws it. Metric::QEM: the flat mesh, its normals
    /// for shading.
    TriangleMesh mesh;
    SimplifyReport report;
};

/// Simplifies `input` (not modified). Boundaries are kept (no hole opened or closed);
/// non-manifold edges and vertices that repair leaves are locked. Does not promise to reach the
/// target: it stops early when no legal collapse is left and says so in report.stop.
/// Deterministic: the same input and options give the same output, on any number of threads.
/// Throws Error(InvalidArgument) for no target, a target above the input size or an option out
/// of range, Error(InvalidMesh) for a mesh with no face left, Error(Cancelled) if `progress`
/// returns false.
SimplifyResult simplify(const TriangleMesh& input, const SimplifyOptions& options);
/// The same, working in the input's own memory (it is left empty): one copy of the mesh less.
SimplifyResult simplify(TriangleMesh&& input, const SimplifyOptions& options);

/// The report as one JSON object (the keys `pnsimp simplify --json` prints).
std::string report_json(const SimplifyReport& report);

/// A chain of levels of detail (docs/method.md#levels-of-detail).
struct LodOptions {
    /// Face counts as fractions of the input's, (0, 1]; or
    std::vector<double> face_fractions;
    /// error bounds as fractions of the input's bounding-box diagonal (give one list or the other).
    std::vector<double> error_bounds;
    /// Everything but the target and the bound, for every level; creases of a PN level are
    /// welded again before the next level is simplified from it.
    SimplifyOptions simplify;
};
struct LodLevel {
    TriangleMesh mesh;
    SimplifyReport report;   ///< its error is measured against the input, not the level before
    double requested = 0;    ///< the fraction or bound it was made for
};
/// Levels finest first (the largest fraction, or the smallest bound), each simplified from the
/// one before (so their vertices nest) and measured against the input. The input is repaired
/// once, first (SimplifyOptions::repair). Throws as simplify() does, and Error(InvalidArgument)
/// for an empty or out-of-range list or a bound that no level meets.
std::vector<LodLevel> lod(const TriangleMesh& input, const LodOptions& options);

}  // namespace pnsimp
