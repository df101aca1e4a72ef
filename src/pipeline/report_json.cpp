// The simplify report as JSON (the keys of `pnsimp simplify --json` and the Python report).
#include <map>
#include <nlohmann/json.hpp>

#include "pnsimp/simplify.h"

namespace pnsimp {
namespace {

using nlohmann::json;

json measured_json(const SimplifyReport& s) {
    if (!s.measured) return nullptr;
    const double d = s.measured_diagonal > 0 ? s.measured_diagonal : 1;
    json j = {{"as_used", s.metric == "pn" ? "PN surface, N = " + std::to_string(s.error_factor) : "flat"},
              {"max", s.measured_max}, {"mean", s.measured_mean}, {"rms", s.measured_rms},
              {"max_rel", s.measured_max / d}, {"mean_rel", s.measured_mean / d}, {"rms_rel", s.measured_rms / d},
              {"diagonal", s.measured_diagonal}, {"samples", s.error_samples}};
    if (s.max_error > 0)
        j["bound"] = {{"max_error", s.max_error}, {"max_error_rel", s.max_error / d}, {"met", s.max_error_met},
                      {"probes", s.error_probes}, {"stopped", s.error_bound_stop},
                      {"over_faces", s.over_faces}, {"over_error", s.over_error}};
    return j;
}

json candidates_json(const SimplifyReport& s) {
    json list = json::array();
    for (const auto& c : s.candidates) {
        json j = {{"name", c.name}, {"rms", c.rms}};
        if (c.max > 0) j["max"] = c.max;
        list.push_back(std::move(j));
    }
    return {{"tried", std::move(list)}, {"kept", s.trial_kept}, {"near_tie", s.trial_tie}};
}

json repair_json(const SimplifyReport& s) {
    if (!s.repaired) return nullptr;
    const RepairReport& r = s.repair;
    return {{"summary", r.summary()}, {"welded_vertices", r.welded_vertices},
            {"degenerate_faces_removed", r.degenerate_faces}, {"duplicate_faces_removed", r.duplicate_faces},
            {"non_manifold_vertex_copies", r.split_vertices}, {"faces_reoriented", r.flipped_faces},
            {"non_orientable_components", r.non_orientable_components},
            {"unreferenced_vertices_removed", r.unreferenced_vertices}};
}

json stages_json(const SimplifyReport& s, json& seconds) {
    json list = json::array();
    std::map<std::string, double> by_name;
    double not_kept = 0;  // in stages whose result was undone or not chosen
    for (const StageReport& t : s.stages) {
        json j = {{"name", t.name}, {"kept", t.kept}, {"seconds", t.seconds}};
        if (!t.candidate.empty()) j["candidate"] = t.candidate;
        if (t.rms_before > 0) j["rms_before"] = t.rms_before;
        if (t.rms_after > 0) j["rms_after"] = t.rms_after;
        list.push_back(std::move(j));
        by_name[t.name] += t.seconds;
        if (!t.kept) not_kept += t.seconds;
    }
    for (const auto& [name, t] : by_name) seconds[name] = t;
    seconds["not_kept"] = not_kept;
    seconds["total"] = s.seconds;
    return list;
}

}  // namespace

std::string report_json(const SimplifyReport& s) {
    json seconds = json::object();
    json stages = stages_json(s, seconds);
    const json j = {
        {"metric", s.metric},
        {"collapse_metric", s.collapse_metric},
        {"quality", s.quality},
        {"lambda", s.lambda},
        {"lambda_normalized", s.lambda_normalized},
        {"features", s.features},
        {"feature_rule", s.feature_rule},
        {"feature_inheritance", s.feature_inheritance},
        {"normals", s.normals_source},
        {"base_normals", s.base_normals},
        {"attributes", s.attributes.empty() ? json(nullptr)
                                            : json{{"kinds", s.attributes}, {"seam_edges", s.attribute_seam_edges},
                                                   {"copies", s.attribute_copies}}},
        {"surface_moves_refused", s.surface_moves_refused},
        {"repair", repair_json(s)},
        {"fit", {{"positions", s.fit_positions}, {"rms_before", s.fit_rms_before}, {"rms_after", s.fit_rms_after},
                 {"kept", s.fit_kept}, {"skipped", s.fit_skipped}}},
        {"flat_patches", {{"faces", s.flat_faces}, {"copies", s.flat_copies}, {"rms_before", s.flat_rms_before},
                          {"rms_after", s.flat_rms_after}, {"before_fit", s.flat_first},
                          {"rms_fit_first", s.flat_rms_fit_first}, {"rms_flat_first", s.flat_rms_flat_first}}},
        {"flat_reference", s.flat_reference_rms > 0 ? json{{"rms", s.flat_reference_rms}, {"max", s.flat_reference_max}}
                                                    : json(nullptr)},
        {"candidates", s.trial_kept.empty() ? json(nullptr) : candidates_json(s)},
        {"hausdorff_pass", !s.hausdorff_ran ? json(nullptr)
                                            : json{{"kept", s.hausdorff_kept}, {"max_before", s.hausdorff_max_before},
                                                   {"max_after", s.hausdorff_max_after}, {"max_plain", s.hausdorff_max_plain},
                                                   {"max_mended", s.hausdorff_max_mended}, {"mended", s.hausdorff_mended},
                                                   {"rms_before", s.hausdorff_rms_before}, {"rms_after", s.hausdorff_rms_after},
                                                   {"trial_flat_max", s.hausdorff_flat_max},
                                                   {"trial_switched_from", s.hausdorff_switched_from}}},
        {"input_vertices", s.input_vertices},
        {"input_faces", s.input_faces},
        {"output_vertices", s.output_vertices},
        {"output_faces", s.output_faces},
        {"collapses", s.collapses},
        {"stop_reason", s.stop == StopReason::Target       ? "target reached"
                        : s.stop == StopReason::ErrorBound ? "error bound reached"
                                                           : "no legal collapse left"},
        {"degenerate_input_faces_dropped", s.degenerate_input_faces},
        {"locked_vertices", s.locked_vertices},
        {"crease_angle", s.crease_angle_deg},
        {"crease_max_turn", s.crease_max_turn_deg},
        {"crease_edges", s.crease_edges},
        {"crease_min_edges", s.crease_min_edges},
        {"crease_min_base_edges", s.crease_min_base_edges},
        {"base_crease_edges", s.base_crease_edges},
        {"crease_copies", s.crease_copies},
        {"rejected", {{"link_condition", s.rejected_link}, {"normal_flip", s.rejected_flip},
                      {"boundary", s.rejected_boundary}, {"locked", s.rejected_locked}}},
        {"max_cost", s.max_cost},
        {"memory", s.memory_budget_mib > 0 ? json{{"budget_mib", s.memory_budget_mib}, {"estimate_mib", s.memory_estimate_mib},
                                                  {"closest_point_tree", s.small_tree ? "small" : "fast"},
                                                  {"candidates", s.memory_without_candidates ? "left out" : "as the quality has them"}}
                                           : json(nullptr)},
        {"measured", measured_json(s)},
        {"stages", std::move(stages)},
        {"seconds", std::move(seconds)},
    };
    return j.dump(2);
}

}  // namespace pnsimp
