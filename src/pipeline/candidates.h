// Candidate bases and the choice between them (internal; docs/method.md#candidates-and-the-choice).
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "collapse/engine.h"
#include "pipeline/stages.h"

namespace pnsimp {

/// A base mesh the run may output, with what made it.
struct Candidate {
    std::string name;  ///< "pn" (the PN metric's collapses), "qem" (flat QEM's), "qem-flat" (flat QEM's own base made flat first)
    TriangleMesh mesh;
    EngineStats engine;
    std::size_t locked_vertices = 0, crease_edges = 0;
    PlacementReport placement;
};

/// The collapse stage of candidate `name`: one engine run on `work` (the frame's input) with `metric`'s cost model
/// to `targets`, with the config's creases (`crease_angle_deg` overrides the angle: flat QEM's
/// own base runs without). `release`: see collapse_pn.
CollapseResult collapse_stage(const std::string& name, const TriangleMesh& work, std::vector<Vec3> normals, std::vector<double> weights,
                              Metric metric, double crease_angle_deg, const Targets& targets, std::size_t input_faces,
                              bool record_log, const RunContext& ctx, TriangleMesh* release = nullptr);

/// Flat QEM's own output: its collapses without creases, its vertices where its quadrics put
/// them (the mesh as the engine left it, with the normals it carried), and, with `measure`, its
/// error as a flat mesh by the fit's kind of check (model units; 0 where not measured). The
/// adaptive default compares its PN base with it; the candidates make a base of it.
struct FlatReference {
    Candidate own;
    double rms = 0, max = 0;
};
/// The collapses of flat QEM's own output (no index needed: the run does them before it builds
/// the input's index, so that the engine and the index do not share the peak).
Candidate flat_collapses(const TriangleMesh& work, const Targets& targets, std::size_t input_faces, const RunContext& ctx);
/// flat_collapses' result as flat QEM's reference, measured against the input with `measure`.
FlatReference flat_reference(Candidate own, const RunContext& ctx, bool measure);

/// The candidates: besides `bases` (placed; the first wins ties), flat QEM's collapses with the
/// config's creases placed and fitted alike, and with flat patches `flat`'s own base (not moved) made flat first. The
/// lowest placed RMS wins, a near tie (within kTrialTieMargin) the lower maximum of the same
/// check. With the Hausdorff pass, the winner gets it and gives way to a candidate within flat
/// QEM's own maximum if it stays above it. Returns the kept candidate; the trial's and the
/// pass's figures go into `report`.
Candidate choose_candidate(std::vector<Candidate> bases, FlatReference flat, const TriangleMesh& work, const Targets& targets,
                           std::size_t input_faces, const RunContext& ctx, SimplifyReport& report);

/// The adaptive default (ExpertOptions::adaptive) after its PN base `first` is placed: flat QEM's
/// own output (`flat`, flat_collapses' result) is measured; where first's RMS is above kCandidateGate × its RMS, flat QEM's bases
/// are built as candidates with the config's candidate creases and flat patches (first among
/// them: ties go to it) and the lowest RMS kept; where the kept base's maximum is above flat
/// QEM's (or always, with hausdorff_pass), the Hausdorff pass runs with that maximum as its goal.
Candidate adaptive_trials(Candidate first, Candidate flat, const TriangleMesh& work, const Targets& targets,
                          std::size_t input_faces, const RunContext& ctx, SimplifyReport& report);

}  // namespace pnsimp
