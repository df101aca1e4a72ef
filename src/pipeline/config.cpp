// Resolving a simplify() call's options into what its stages run (docs/method.md#quality-levels).
#include "pipeline/config.h"

#include <cmath>
#include <string>

#include "pnsimp/errors.h"

namespace pnsimp {
namespace {

[[noreturn]] void bad(const std::string& m) { throw Error(ErrorKind::InvalidArgument, m); }

// The mix's own λ where the caller gave none: (0.6, 0.39, 0.01) normalized, the paper's
// (0.5, 0.25, 0.25) raw (docs/method.md#the-lambda-mix).
std::array<double, 3> default_lambda(bool normalized) {
    return normalized ? std::array<double, 3>{0.6, 0.39, 0.01} : std::array<double, 3>{0.5, 0.25, 0.25};
}

const char* quality_name(Quality q) { return q == Quality::Fast ? "fast" : q == Quality::Best ? "best" : "default"; }

}  // namespace

ExpertOptions expert_options(const SimplifyOptions& o) {
    ExpertOptions e;
    if (o.metric == Metric::QEM) return e;
    if (o.quality == Quality::Fast) {
        e.collapse_metric = Metric::QEM;
        e.base_normals = BaseNormals::Surface;
    } else if (o.quality == Quality::Best) {
        e.qem_trial = true;
        e.hausdorff_pass = true;
    } else {
        e.adaptive = true;
    }
    return e;
}

ExpertOptions paper_method() {
    ExpertOptions e;
    e.collapse_metric = Metric::PN;
    e.lambda = {0.5, 0.25, 0.25};
    e.lambda_mix = LambdaMix::Raw;
    e.features = true;
    e.feature = FeatureOptions{};
    e.inheritance = WeightInheritance::Max;
    e.base_normals = BaseNormals::Carried;
    return e;
}

Config resolve_config(const SimplifyOptions& o, const ExpertOptions* given) {
    const ExpertOptions e = given ? *given : expert_options(o);
    Config c;
    c.output = o.metric;
    c.collapse = e.collapse_metric.value_or(o.metric);
    c.quality = given ? "expert" : o.metric == Metric::QEM ? "default" : quality_name(o.quality);
    c.target_faces = o.target_faces;
    c.target_ratio = o.target_ratio;
    c.target_vertices = o.target_vertices;
    c.max_error = o.max_error;
    c.max_error_relative = o.max_error_relative;
    c.error_factor = o.error_factor;
    c.measure = o.measure;
    c.error_samples = o.error_samples;
    c.threads = o.threads;
    c.max_memory_mib = o.max_memory_mib;
    c.progress = o.progress;
    c.tile_runner = o.tile_runner;
    c.repair = o.repair;

    if (o.target_faces == 0 && o.target_vertices == 0 && o.target_ratio == 0 && o.max_error == 0)
        bad("no target: give a face count, a vertex count, a ratio or a maximum error");
    if (!(o.max_error >= 0) || !std::isfinite(o.max_error)) bad("maximum error must be a finite number ≥ 0");
    if (o.error_factor < 1 || o.error_factor > 64) bad("error tessellation factor must be in [1, 64]");
    if (!(o.max_memory_mib >= 0) || !std::isfinite(o.max_memory_mib)) bad("memory budget must be a finite number of MiB ≥ 0");
    if (o.target_ratio != 0 && !(o.target_ratio > 0 && o.target_ratio <= 1))
        bad("ratio must be in (0, 1], got " + std::to_string(o.target_ratio));
    const double crease = o.crease_angle_deg.value_or(o.metric == Metric::PN && o.quality == Quality::Best ? 40.0 : 0.0);
    if (!(crease >= 0 && crease <= 180)) bad("crease angle must be in [0, 180] degrees");
    c.crease_angle_deg = crease;

    c.lambda_normalized = e.lambda_mix == LambdaMix::Normalized || (e.lambda_mix == LambdaMix::Auto && !e.features);
    const bool unset = e.lambda[0] == 0 && e.lambda[1] == 0 && e.lambda[2] == 0;
    c.lambda = unset ? default_lambda(c.lambda_normalized) : e.lambda;
    const auto& L = c.lambda;
    if (!(L[0] >= 0 && L[1] >= 0 && L[2] >= 0) || std::abs(L[0] + L[1] + L[2] - 1.0) > 1e-9)
        bad("lambda must be three non-negative numbers summing to 1 (or all zero for the mix's own)");
    c.features = e.features && c.collapse == Metric::PN;
    c.feature = e.feature;
    c.inheritance = e.inheritance;
    c.use_file_normals = e.use_file_normals;

    // Where the base's vertices and normals come from: Auto fits a PN base with positions.
    const bool pn_auto = e.base_normals == BaseNormals::Auto && o.metric == Metric::PN;
    c.fit = e.base_normals == BaseNormals::Fit || pn_auto;
    c.surface = c.fit || e.base_normals == BaseNormals::Surface;
    c.fit_positions = e.fit_positions || pn_auto;
    if (e.fit_positions && !c.fit) bad("fitting positions needs the fit (base normals fit)");
    // Flat patches make a PN base's flat faces; unset, they come with creases, so that a base
    // without creases stays one closed mesh by index.
    c.flat_patches = c.fit && o.metric == Metric::PN && e.flat_patches.value_or(crease > 0);
    c.qem_trial = e.qem_trial;
    c.hausdorff_pass = e.hausdorff_pass;
    // The adaptive trials where the method allows them (a default, not a request: no refusal).
    c.adaptive = e.adaptive && !c.qem_trial && o.metric == Metric::PN && c.collapse == Metric::PN && c.fit &&
                 !(o.max_error > 0) && !e.reference;
    c.candidate_crease_angle_deg = o.crease_angle_deg.value_or(kAutoCreaseAngleDeg);
    c.candidate_crease_max_turn_deg = e.crease_max_turn_deg.value_or(o.crease_angle_deg ? 0.0 : kAutoCreaseTurnDeg);
    c.candidate_flat_patches = e.flat_patches.value_or(c.candidate_crease_angle_deg > 0);
    c.crease_max_turn_deg = e.crease_max_turn_deg.value_or(0.0);
    c.max_normal_change_deg = e.max_normal_change_deg;
    c.tiles = e.tiles;
    c.crease_min_edges = e.crease_min_edges;
    c.crease_min_base_edges = e.crease_min_base_edges;
    c.boundary_weight = e.boundary_weight;
    c.attribute_weight = e.attribute_weight;
    c.reference = e.reference;
    if (!(c.attribute_weight >= 0) || !std::isfinite(c.attribute_weight)) bad("attribute weight must be a finite number ≥ 0");

    if (!(c.max_normal_change_deg > 0 && c.max_normal_change_deg <= 180))
        bad("max normal change must be in (0, 180] degrees");
    if (!(c.crease_max_turn_deg >= 0 && c.crease_max_turn_deg <= 180) ||
        !(c.candidate_crease_max_turn_deg >= 0 && c.candidate_crease_max_turn_deg <= 180))
        bad("crease maximum turn must be in [0, 180] degrees");
    if (!(c.crease_min_base_edges >= 0) || !std::isfinite(c.crease_min_base_edges))
        bad("crease minimum in base edges must be a finite number ≥ 0");
    for (Metric m : {Metric::PN, Metric::QEM})
        if (const double w = c.boundary_weight_for(m); !(w >= 0) || !std::isfinite(w))
            bad("boundary weight must be a finite number ≥ 0");
    if (c.qem_trial && (o.metric != Metric::PN || c.collapse != Metric::PN || !c.fit || o.max_error > 0 || c.reference))
        bad("the QEM trial needs a PN base of the PN metric with a fit (normals auto or fit), no maximum error and "
            "no reference");
    if (c.hausdorff_pass && (o.metric != Metric::PN || !c.fit || o.max_error > 0))
        bad("the Hausdorff pass needs a PN base with a fit (normals auto or fit) and no maximum error");
    return c;
}

Targets resolved_targets(const Config& c, std::size_t input_faces) {
    if (c.target_faces) return {c.target_faces, 0};
    if (c.target_ratio > 0) return {std::size_t(std::llround(c.target_ratio * double(input_faces))), 0};
    return {0, c.target_vertices};
}

void check_targets(const Config& c, std::size_t faces, std::size_t vertices) {
    if (c.target_faces > faces)
        bad("target of " + std::to_string(c.target_faces) + " faces is above the input's " + std::to_string(faces));
    if (c.target_faces == 0 && c.target_vertices > vertices)
        bad("target of " + std::to_string(c.target_vertices) + " vertices is above the input's " + std::to_string(vertices));
}

}  // namespace pnsimp
