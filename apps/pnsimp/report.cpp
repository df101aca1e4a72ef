#include "report.h"

#include "fit/fit_pn_surface.h"
#include "pnsimp/simplify.h"

#include <fmt/core.h>
#include <unistd.h>

namespace pnsimp::cli {

ProgressLine::ProgressLine(bool enabled, std::string what)
    : enabled_(enabled && ::isatty(STDERR_FILENO)), what_(std::move(what)), start_(std::chrono::steady_clock::now()) {}

bool ProgressLine::update(double f) {
    if (!enabled_) return true;
    if (std::chrono::steady_clock::now() - start_ < std::chrono::seconds(1)) return true;
    fmt::print(stderr, "\r{}: {:3.0f} %", what_, 100 * f);
    std::fflush(stderr);
    shown_ = true;
    return true;
}

void ProgressLine::finish() {
    if (shown_) fmt::print(stderr, "\r{}: done  \n", what_);
}

namespace {

nlohmann::json measured_json(const SimplifyStats& s, const SimplifyOptions& o) {
    if (!s.measured) return nullptr;
    const double d = s.measured_diagonal > 0 ? s.measured_diagonal : 1;
    nlohmann::json j = {{"as_used", o.metric == Metric::PN ? "PN surface, N = " + std::to_string(o.error_factor) : "flat"},
                        {"max", s.measured_max}, {"mean", s.measured_mean}, {"rms", s.measured_rms},
                        {"max_rel", s.measured_max / d}, {"mean_rel", s.measured_mean / d}, {"rms_rel", s.measured_rms / d},
                        {"diagonal", s.measured_diagonal}};
    if (o.max_error > 0)
        j["bound"] = {{"max_error", o.max_error}, {"max_error_rel", o.max_error / d}, {"met", s.max_error_met},
                      {"probes", s.error_probes}, {"stopped", s.error_bound_stop},
                      {"next_collapse_error", s.next_collapse_error}};
    return j;
}

}  // namespace

nlohmann::json report_json(const SimplifyStats& s, const SimplifyOptions& o) {
    const ResolvedLambda mix = resolved_lambda(o);
    const char* inherit = o.inheritance == WeightInheritance::Max ? "max" : o.inheritance == WeightInheritance::Sum ? "sum" : "mean";
    return {
        {"metric", o.metric == Metric::PN ? "pn" : "qem"},
        {"lambda", mix.lambda},
        {"lambda_normalized", mix.normalized && o.metric == Metric::PN},
        {"features", o.features && o.metric == Metric::PN},
        {"feature_rule", o.feature.rule == WeightRule::Step ? "step" : "ramp"},
        {"feature_inheritance", inherit},
        {"normals", s.normals_source},
        {"base_normals", s.base_normals},
        {"surface_moves_refused", s.surface_moves_refused},
        {"fit", {{"positions", s.fit_positions}, {"rms_before", s.fit_rms_before}, {"rms_after", s.fit_rms_after},
                 {"kept", s.fit_kept}, {"skipped", s.fit_skipped}}},
        {"flat_patches", {{"faces", s.flat_faces}, {"copies", s.flat_copies}, {"rms_before", s.flat_rms_before},
                          {"rms_after", s.flat_rms_after}, {"before_fit", s.flat_first},
                          {"rms_fit_first", s.flat_rms_fit_first}, {"rms_flat_first", s.flat_rms_flat_first}}},
        {"qem_trial", s.trial_kept.empty() ? nlohmann::json(nullptr)
                                           : nlohmann::json{{"rms_pn", s.trial_rms_pn}, {"rms_qem", s.trial_rms_qem},
                                                            {"rms_qem_flat", s.trial_rms_qem_flat}, {"kept", s.trial_kept},
                                                            {"near_tie", s.trial_tie},
                                                            {"max_pn", s.trial_max_pn}, {"max_qem", s.trial_max_qem},
                                                            {"max_qem_flat", s.trial_max_qem_flat}}},
        {"hausdorff_pass", !s.hausdorff_ran ? nlohmann::json(nullptr)
                                            : nlohmann::json{{"kept", s.hausdorff_kept}, {"max_before", s.hausdorff_max_before},
                                                             {"max_after", s.hausdorff_max_after},
                                                             {"max_plain", s.hausdorff_max_plain},
                                                             {"max_mended", s.hausdorff_max_mended},
                                                             {"mended", s.hausdorff_mended},
                                                             {"rms_before", s.hausdorff_rms_before},
                                                             {"rms_after", s.hausdorff_rms_after},
                                                             {"trial_flat_max", s.hausdorff_flat_max},
                                                             {"trial_switched_from", s.hausdorff_switched_from}}},
        {"input_vertices", s.input_vertices}, {"input_faces", s.input_faces},
        {"output_vertices", s.output_vertices}, {"output_faces", s.output_faces},
        {"collapses", s.collapses},
        {"stop_reason", s.stop == StopReason::Target ? "target reached"
                        : s.stop == StopReason::ErrorBound ? "error bound reached" : "no legal collapse left"},
        {"degenerate_input_faces_dropped", s.degenerate_input_faces},
        {"locked_vertices", s.locked_vertices},
        {"crease_angle", o.crease_angle_deg},
        {"crease_edges", s.crease_edges},
        {"crease_min_edges", o.crease_min_edges},
        {"crease_min_base_edges", o.crease_min_base_edges},
        {"base_crease_edges", s.base_crease_edges},
        {"crease_copies", s.crease_copies},
        {"rejected", {{"link_condition", s.rejected_link}, {"normal_flip", s.rejected_flip},
                      {"boundary", s.rejected_boundary}, {"locked", s.rejected_locked}}},
        {"max_cost", s.max_cost},
        {"measured", measured_json(s, o)},
        {"seconds", {{"setup", s.time_setup}, {"curvature", s.time_curvature}, {"queue", s.time_queue},
                     {"collapses", s.time_collapse}, {"output", s.time_output}, {"fit", s.time_fit},
                     {"total", s.time_setup + s.time_curvature + s.time_queue + s.time_collapse + s.time_output + s.time_fit}}},
    };
}

void print_report(std::FILE* out, const nlohmann::json& j) {
    const auto& t = j["seconds"];
    const auto& r = j["rejected"];
    fmt::print(out, "{} -> {}\n", j.value("input", ""), j.value("output", ""));
    if (j.contains("repair") && j["repair"]["summary"].get<std::string>() != "nothing to repair")
        fmt::print(out, "  repaired      {}\n", j["repair"]["summary"].get<std::string>());
    std::string mix;
    if (j["metric"] == "pn") {
        const auto L = j["lambda"].get<std::vector<double>>();
        mix = fmt::format(", {} lambda {:g},{:g},{:g}", j["lambda_normalized"].get<bool>() ? "normalized" : "raw", L[0], L[1], L[2]);
    }
    fmt::print(out, "  metric        {}{}{} (input normals: {}; base: {})\n", j["metric"].get<std::string>(), mix,
               j["features"].get<bool>() ? " + feature weights" : "", j["normals"].get<std::string>(),
               j["base_normals"].get<std::string>());
    fmt::print(out, "  vertices      {} -> {}\n  faces         {} -> {}\n", j["input_vertices"].get<std::size_t>(),
               j["output_vertices"].get<std::size_t>(), j["input_faces"].get<std::size_t>(), j["output_faces"].get<std::size_t>());
    fmt::print(out, "  stopped       {} after {} collapses\n", j["stop_reason"].get<std::string>(), j["collapses"].get<std::size_t>());
    fmt::print(out, "  rejected      {} link, {} flip, {} boundary, {} locked\n", r["link_condition"].get<std::size_t>(),
               r["normal_flip"].get<std::size_t>(), r["boundary"].get<std::size_t>(), r["locked"].get<std::size_t>());
    if (j["degenerate_input_faces_dropped"].get<std::size_t>() || j["locked_vertices"].get<std::size_t>())
        fmt::print(out, "  input         {} degenerate faces dropped, {} non-manifold vertices locked\n",
                   j["degenerate_input_faces_dropped"].get<std::size_t>(), j["locked_vertices"].get<std::size_t>());
    if (j["fit"]["skipped"].get<bool>())
        fmt::print(out, "  fit           skipped: base over {} faces (surface placement only)\n", FitOptions{}.max_faces);
    else if (j["base_normals"].get<std::string>() == "fit") {
        const auto& f = j["fit"];
        fmt::print(out, "  fit           RMS of the PN surface (N = 4) {:.6g} -> {:.6g}{}\n", f["rms_before"].get<double>(),
                   f["rms_after"].get<double>(), f["kept"].get<bool>() ? "" : " (no gain: fit undone)");
        const auto& p = j["flat_patches"];
        if (p["faces"].get<std::size_t>())
            fmt::print(out, "  flat patches  {} faces made flat ({} vertex copies){}: RMS {:.6g} -> {:.6g}{}\n",
                       p["faces"].get<std::size_t>(), p["copies"].get<std::size_t>(),
                       p["before_fit"].get<bool>() ? " before the fit" : "", p["rms_before"].get<double>(),
                       p["rms_after"].get<double>(),
                       p["rms_flat_first"].get<double>() > 0 && p["rms_fit_first"].get<double>() > 0
                           ? fmt::format(" (fit first {:.6g}, flat first {:.6g})", p["rms_fit_first"].get<double>(),
                                         p["rms_flat_first"].get<double>())
                           : std::string());
    }
    if (!j["qem_trial"].is_null()) {
        const auto& q = j["qem_trial"];
        const double own = q["rms_qem_flat"].get<double>();
        fmt::print(out, "  qem trial     RMS of the placed PN surface from the pn base {:.6g}, from the qem base {:.6g}{}: kept {}\n",
                   q["rms_pn"].get<double>(), q["rms_qem"].get<double>(),
                   own > 0 ? fmt::format(", from flat QEM's own base made flat first {:.6g}", own) : std::string(),
                   q["kept"].get<std::string>());
        if (q["near_tie"].get<bool>()) {
            std::string maxima;
            for (auto [key, name] : {std::pair{"max_pn", "pn"}, {"max_qem", "qem"}, {"max_qem_flat", "qem-flat"}})
                if (const double m = q[key].get<double>(); m > 0)
                    maxima += fmt::format("{}{} {:.6g}", maxima.empty() ? "" : ", ", name, m);
            fmt::print(out, "                RMS within {:g} %: kept the lower maximum of the same check ({})\n",
                       100 * (kTrialTieMargin - 1), maxima);
        }
    }
    if (!j["hausdorff_pass"].is_null()) {
        const auto& h = j["hausdorff_pass"];
        const std::string undone =
            fmt::format("undone (no lower maximum within {:g} % of RMS)", 100 * FitOptions{}.tail_rms_rise);
        fmt::print(out, "  hausdorff     maximum of the check {:.6g} -> {:.6g}, RMS {:.6g} -> {:.6g}: {}\n",
                   h["max_before"].get<double>(), h["max_after"].get<double>(), h["rms_before"].get<double>(),
                   h["rms_after"].get<double>(), !h["kept"].get<bool>()     ? undone.c_str()
                   : h["mended"].get<bool>() ? "kept (the second run, mending normals and moving crease points: lower maximum)"
                                             : "kept");
        if (const auto from = h["trial_switched_from"].get<std::string>(); !from.empty())
            fmt::print(out, "                the {} base stayed above flat QEM's own maximum {:.6g}: kept the lowest RMS within it\n",
                       from, h["trial_flat_max"].get<double>());
    }
    if (j["crease_angle"].get<double>() > 0)
        fmt::print(out, "  creases       {} input edges over {}° (on crease lines of {} input edges and {} base edges or more){}\n",
                   j["crease_edges"].get<std::size_t>(), j["crease_angle"].get<double>(), j["crease_min_edges"].get<std::size_t>(),
                   j["crease_min_base_edges"].get<double>(),
                   j["base_crease_edges"].get<std::size_t>() || j["crease_copies"].get<std::size_t>()
                       ? fmt::format("; {} base edges, stored as {} split vertex copies", j["base_crease_edges"].get<std::size_t>(),
                                     j["crease_copies"].get<std::size_t>())
                   : !j["qem_trial"].is_null() && j["qem_trial"]["kept"].get<std::string>() == "qem-flat"
                       ? std::string("; not followed by the base kept (flat QEM's own: its flat patches draw them)")
                       : std::string());
    if (!j["measured"].is_null()) {
        const auto& m = j["measured"];
        fmt::print(out, "  error         Hausdorff {:.6g} ({:.4f} %), mean {:.6g} ({:.4f} %), RMS {:.6g} ({:.4f} %) of the {}\n",
                   m["max"].get<double>(), 100 * m["max_rel"].get<double>(), m["mean"].get<double>(),
                   100 * m["mean_rel"].get<double>(), m["rms"].get<double>(), 100 * m["rms_rel"].get<double>(),
                   m["as_used"].get<std::string>());
        if (m.contains("bound"))
            fmt::print(out, "  bound         {:.6g} ({:.4f} %): {} after {} measured trials; one collapse more measures {:.6g}\n",
                       m["bound"]["max_error"].get<double>(), 100 * m["bound"]["max_error_rel"].get<double>(),
                       m["bound"]["stopped"].get<std::string>(), m["bound"]["probes"].get<std::size_t>(),
                       m["bound"]["next_collapse_error"].get<double>());
    }
    fmt::print(out, "  largest cost  {:.6g}\n", j["max_cost"].get<double>());
    fmt::print(out, "  time          {:.3f} s (setup {:.3f}, curvature {:.3f}, queue {:.3f}, collapses {:.3f}, output {:.3f}, fit {:.3f})\n",
               t["total"].get<double>(), t["setup"].get<double>(), t["curvature"].get<double>(), t["queue"].get<double>(),
               t["collapses"].get<double>(), t["output"].get<double>(), t["fit"].get<double>());
    if (j.contains("tessellation"))
        fmt::print(out, "  tessellation  N = {}: {} faces -> {}\n", j["tessellation"]["factor"].get<int>(),
                   j["tessellation"]["faces"].get<std::size_t>(), j["tessellation"]["file"].get<std::string>());
    if (j.contains("pn_export"))
        fmt::print(out, "  PN export     {} patches, {}, {} bytes -> {}\n", j["pn_export"]["patches"].get<std::size_t>(),
                   j["pn_export"]["scalar"].get<std::string>(), j["pn_export"]["bytes"].get<std::size_t>(),
                   j["pn_export"]["file"].get<std::string>());
}

}  // namespace pnsimp::cli
