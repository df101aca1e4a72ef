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

/// The collapse stage: one engine run on `work` (the frame's input) with `metric`'s cost model
/// to `targets`, with the config's creases (`crease_angle_deg` overrides the angle: flat QEM's
/// own base runs without). `release`: see collapse_pn.
CollapseResult collapse_stage(const TriangleMesh& work, std::vector<Vec3> normals, std::vector<double> weights,
                              Metric metric, double crease_angle_deg, const Targets& targets, std::size_t input_faces,
                              bool record_log, const RunContext& ctx, TriangleMesh* release = nullptr);

/// Quality::Best's candidates: besides `pn` (placed), flat QEM's collapses placed and fitted
/// alike, and with flat patches flat QEM's own base (no creases, not moved) made flat first. The
/// lowest placed RMS wins, a near tie (within kTrialTieMargin) the lower maximum of the same
/// check. With the Hausdorff pass, the winner gets it and gives way to a candidate within flat
/// QEM's own maximum if it stays above it. Returns the kept candidate; the trial's and the
/// pass's figures go into `report`.
Candidate choose_candidate(Candidate pn, const TriangleMesh& work, const Targets& targets, std::size_t input_faces,
                           const RunContext& ctx, SimplifyReport& report);

}  // namespace pnsimp
