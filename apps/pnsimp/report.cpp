#include "report.h"

#include "fit/fit_pn_surface.h"
#include "pipeline/config.h"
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

void print_report(std::FILE* out, const nlohmann::json& j) {
    const auto& t = j["seconds"];
    const auto& r = j["rejected"];
    fmt::print(out, "{} -> {}\n", j.value("input", ""), j.value("output", ""));
    if (!j["repair"].is_null() && j["repair"]["summary"].get<std::string>() != "nothing to repair")
        fmt::print(out, "  repaired      {}\n", j["repair"]["summary"].get<std::string>());
    std::string mix;
    if (j["collapse_metric"] == "pn") {
        const auto L = j["lambda"].get<std::vector<double>>();
        mix = fmt::format(", {} lambda {:g},{:g},{:g}", j["lambda_normalized"].get<bool>() ? "normalized" : "raw", L[0], L[1], L[2]);
    }
    const bool pn = j["metric"] == "pn";
    fmt::print(out, "  method        {}{} (collapses: {}{}{}; input normals: {}; base: {})\n",
               pn ? "PN base, quality " : "flat QEM", pn ? j["quality"].get<std::string>() : "",
               j["collapse_metric"].get<std::string>(), mix, j["features"].get<bool>() ? " + feature weights" : "",
               j["normals"].get<std::string>(), j["base_normals"].get<std::string>());
    fmt::print(out, "  vertices      {} -> {}\n  faces         {} -> {}\n", j["input_vertices"].get<std::size_t>(),
               j["output_vertices"].get<std::size_t>(), j["input_faces"].get<std::size_t>(), j["output_faces"].get<std::size_t>());
    fmt::print(out, "  stopped       {} after {} collapses\n", j["stop_reason"].get<std::string>(), j["collapses"].get<std::size_t>());
    fmt::print(out, "  rejected      {} link, {} flip, {} boundary, {} locked\n", r["link_condition"].get<std::size_t>(),
               r["normal_flip"].get<std::size_t>(), r["boundary"].get<std::size_t>(), r["locked"].get<std::size_t>());
    if (j["degenerate_input_faces_dropped"].get<std::size_t>() || j["locked_vertices"].get<std::size_t>())
        fmt::print(out, "  input         {} degenerate faces dropped, {} non-manifold vertices locked\n",
                   j["degenerate_input_faces_dropped"].get<std::size_t>(), j["locked_vertices"].get<std::size_t>());
    if (!j["attributes"].is_null())
        fmt::print(out, "  attributes    {}: {} seam edges kept, {} vertex copies for the seams of the output\n",
                   j["attributes"]["kinds"].get<std::string>(), j["attributes"]["seam_edges"].get<std::size_t>(),
                   j["attributes"]["copies"].get<std::size_t>());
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
    if (!j["flat_reference"].is_null())
        fmt::print(out, "  flat QEM      its own output, flat: RMS {:.6g}, maximum {:.6g} (what the PN surface is held to)\n",
                   j["flat_reference"]["rms"].get<double>(), j["flat_reference"]["max"].get<double>());
    if (!j["candidates"].is_null()) {
        const auto& q = j["candidates"];
        std::string tried;
        for (const auto& c : q["tried"])
            tried += fmt::format("{}{} {:.6g}", tried.empty() ? "" : ", ", c["name"].get<std::string>(), c["rms"].get<double>());
        fmt::print(out, "  candidates    RMS of each placed PN surface: {}; kept {}\n", tried, q["kept"].get<std::string>());
        if (q["near_tie"].get<bool>()) {
            std::string maxima;
            for (const auto& c : q["tried"])
                if (c.contains("max"))
                    maxima += fmt::format("{}{} {:.6g}", maxima.empty() ? "" : ", ", c["name"].get<std::string>(), c["max"].get<double>());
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
        fmt::print(out, "  creases       {} input edges over {}° (on crease lines of {} input edges and {} base edges or more{}){}\n",
                   j["crease_edges"].get<std::size_t>(), j["crease_angle"].get<double>(), j["crease_min_edges"].get<std::size_t>(),
                   j["crease_min_base_edges"].get<double>(),
                   j.value("crease_max_turn", 0.0) > 0
                       ? fmt::format(", turning {}° or less on average", j["crease_max_turn"].get<double>())
                       : std::string(),
                   j["base_crease_edges"].get<std::size_t>() || j["crease_copies"].get<std::size_t>()
                       ? fmt::format("; {} base edges, stored as {} split vertex copies", j["base_crease_edges"].get<std::size_t>(),
                                     j["crease_copies"].get<std::size_t>())
                   : !j["candidates"].is_null() && j["candidates"]["kept"].get<std::string>() == "qem-flat"
                       ? std::string("; not followed by the base kept (flat QEM's own: its flat patches draw them)")
                       : std::string());
    if (!j["measured"].is_null()) {
        const auto& m = j["measured"];
        fmt::print(out, "  error         Hausdorff {:.6g} ({:.4f} %), mean {:.6g} ({:.4f} %), RMS {:.6g} ({:.4f} %) of the {}\n",
                   m["max"].get<double>(), 100 * m["max_rel"].get<double>(), m["mean"].get<double>(),
                   100 * m["mean_rel"].get<double>(), m["rms"].get<double>(), 100 * m["rms_rel"].get<double>(),
                   m["as_used"].get<std::string>());
        if (m.contains("bound")) {
            const auto& b = m["bound"];
            fmt::print(out, "  bound         {:.6g} ({:.4f} %): {} after {} measured trials", b["max_error"].get<double>(),
                       100 * b["max_error_rel"].get<double>(), b["stopped"].get<std::string>(), b["probes"].get<std::size_t>());
            if (b["over_faces"].get<std::size_t>() > 0)
                fmt::print(out, "; {} faces measure at least {:.6g}", b["over_faces"].get<std::size_t>(), b["over_error"].get<double>());
            fmt::print(out, "\n");
        }
    }
    fmt::print(out, "  largest cost  {:.6g}\n", j["max_cost"].get<double>());
    if (j.contains("memory") && !j["memory"].is_null())
        fmt::print(out, "  memory        about {:.0f} MiB estimated within the budget of {:.0f}, with the {} closest-point tree{}\n",
                   j["memory"]["estimate_mib"].get<double>(), j["memory"]["budget_mib"].get<double>(),
                   j["memory"]["closest_point_tree"].get<std::string>(),
                   j["memory"]["candidates"] == "left out" ? ", flat QEM's candidates left out" : "");
    {
        std::string parts;
        for (const auto& [name, secs] : t.items())
            if (name != "total" && name != "not_kept" && secs.get<double>() >= 0.0005)
                parts += fmt::format("{}{} {:.3f}", parts.empty() ? "" : ", ", name, secs.get<double>());
        const double lost = t.value("not_kept", 0.0);
        fmt::print(out, "  time          {:.3f} s ({}){}\n", t["total"].get<double>(), parts,
                   lost >= 0.0005 ? fmt::format("; {:.3f} s of it in stages not kept", lost) : std::string());
    }
    if (j.contains("tessellation"))
        fmt::print(out, "  tessellation  N = {}: {} faces -> {}\n", j["tessellation"]["factor"].get<int>(),
                   j["tessellation"]["faces"].get<std::size_t>(), j["tessellation"]["file"].get<std::string>());
    if (j.contains("pn_export"))
        fmt::print(out, "  PN export     {} patches, {}, {} bytes -> {}\n", j["pn_export"]["patches"].get<std::size_t>(),
                   j["pn_export"]["scalar"].get<std::string>(), j["pn_export"]["bytes"].get<std::size_t>(),
                   j["pn_export"]["file"].get<std::string>());
}

}  // namespace pnsimp::cli
