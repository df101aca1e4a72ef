// measure_json(): a measurement's figures as the JSON object `pnsimp measure --json` prints and
// the Python package returns, written once for both.
#include <nlohmann/json.hpp>

#include "pnsimp/measure.h"

namespace pnsimp {
namespace {

nlohmann::json one_side(const OneSidedDistance& d, double diag) {
    return {{"max", d.max}, {"mean", d.mean}, {"rms", d.rms}, {"max_rel", d.max / diag}, {"mean_rel", d.mean / diag},
            {"rms_rel", d.rms / diag}, {"area_samples", d.area_samples}, {"edge_samples", d.edge_samples},
            {"vertex_samples", d.vertex_samples}};
}

nlohmann::json figures(const AttributeDeviation::Figures& f, double scale) {
    return {{"max", f.max * scale}, {"mean", f.mean * scale}, {"rms", f.rms * scale}, {"p90", f.p90 * scale}};
}

}  // namespace

std::string measure_json(const DistanceReport& r, const AttributeDeviation* ad, double texture_size) {
    // Relative figures of a degenerate reference (zero diagonal) are the absolute ones.
    const double diag = r.diagonal > 0 ? r.diagonal : 1.0;
    nlohmann::json j = {{"diagonal", r.diagonal},
                        {"a_to_b", one_side(r.a_to_b, diag)},
                        {"b_to_a", one_side(r.b_to_a, diag)},
                        {"symmetric",
                         {{"max", r.max}, {"mean", r.mean}, {"rms", r.rms}, {"max_rel", r.max / diag},
                          {"mean_rel", r.mean / diag}, {"rms_rel", r.rms / diag}}}};
    if (ad && ad->uv) {
        j["uv"] = figures(ad->uv_figures, 1.0);
        if (texture_size > 0) j["uv_pixels"] = figures(ad->uv_figures, texture_size);
    }
    if (ad && ad->color) j["colour"] = figures(ad->color_figures, 1.0);
    return j.dump();
}

}  // namespace pnsimp
