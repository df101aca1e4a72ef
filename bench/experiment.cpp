// The paper's experiment (issue: measurement and experiment), re-runnable by anyone:
// for every mesh of the `quality` split of ../shared/data and every base target, run
//   (a) qem flat            (b) qem base + PN tessellation N = 2, 4, 8
//   (c) pn base + PN N      (d) --preset paper flat     (e) --preset paper + PN N
//   (f) meshoptimizer 0.18 flat   (g) CGAL Lindstrom–Turk flat   (h) CGAL Garland–Heckbert flat
//   and, for the equal-storage view, qem flat at 2K and 1.33K faces; beyond the paper, pn with
//   surface normals, with fitted normals, with fitted normals and positions (all with the paper's
//   raw λ mix), the default (fitted normals and positions, normalized λ mix), the default with
//   creases at 40° (with its flat patches), the default with flat patches alone (`--flat-patches`)
//   and, on CAD parts, the raw-λ fit with creases at 40°;
// and measure each against the input with pnsimp's Metro-style measure. Every input is first
// repaired as `pnsimp simplify` does by default (weld bit-identical duplicates, drop degenerate
// and duplicate faces, split non-manifold vertices, orient components), so that every variant,
// pnsimp's and its peers', works on what a user's run works on. One JSON object per
// line per cell, rewritten as each cell finishes; variants already there are kept and only the
// missing ones run, so an interrupted run continues where it stopped and a new variant fills in
// the old cells without re-running the rest.
//
//   pnsimp_experiment --data ../shared/data --out bench/results/experiment.jsonl
//                     [--samples 150000] [--targets 1000,2000,3000,5000,1%] [--only NAME,...]
// CGAL's Garland–Heckbert policies inline Eigen code that GCC 12 flags as maybe-uninitialized;
// the warning is in third-party headers, not here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_policies.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <sstream>
#include <string>

#include "meshopt_reference.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

using namespace pnsimp;
using Clock = std::chrono::steady_clock;
namespace SMS = CGAL::Surface_mesh_simplification;
using K = CGAL::Simple_cartesian<double>;
using SM = CGAL::Surface_mesh<K::Point_3>;

namespace {

// One variant of the experiment: the options and the research knobs it sets. The experiment
// repairs and measures each input itself, so simplify() does neither.
struct Variant {
    Variant() {
        o.repair.reset();
        o.measure = false;
    }
    SimplifyOptions o;
    ExpertOptions x;
};


double seconds(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::optional<TriangleMesh> run_cgal(const TriangleMesh& in, std::size_t target, bool lindstrom_turk) {
    SM sm;
    std::vector<SM::Vertex_index> v;
    for (const Vec3& p : in.positions) v.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
    for (const Triangle& t : in.triangles)
        if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == SM::null_face()) return std::nullopt;  // not a valid surface mesh
    // CGAL 5.5 stops on an edge count: E = 3F/2 on a closed mesh (actual faces are recorded).
    SMS::Count_stop_predicate<SM> stop(3 * target / 2 + 1);
    if (lindstrom_turk) {
        SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(SMS::LindstromTurk_cost<SM>())
                                         .get_placement(SMS::LindstromTurk_placement<SM>()));
    } else {
        SMS::GarlandHeckbert_plane_policies<SM, K> gh(sm);
        SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(gh.get_cost()).get_placement(gh.get_placement()));
    }
    sm.collect_garbage();
    TriangleMesh out;
    for (auto vi : sm.vertices()) {
        const auto& p = sm.point(vi);
        out.positions.push_back({p.x(), p.y(), p.z()});
    }
    for (auto f : sm.faces()) {
        Triangle t;
        int k = 0;
        for (auto h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) t[std::size_t(k++ % 3)] = std::uint32_t(sm.target(h));
        out.triangles.push_back(t);
    }
    return out;
}


std::size_t referenced_vertices(const TriangleMesh& m) {
    std::vector<char> used(m.num_vertices(), 0);
    for (const Triangle& t : m.triangles)
        for (auto v : t) used[v] = 1;
    return std::size_t(std::count(used.begin(), used.end(), 1));
}

}  // namespace

int main(int argc, char** argv) {
    std::setvbuf(stderr, nullptr, _IOLBF, 0);
    std::string data = "../shared/data", out_path = "bench/results/experiment.jsonl", targets_arg = "1000,2000,3000,5000,1%";
    std::size_t samples = 150000;  // as bench/results/experiment.jsonl was measured: its cells are kept
    std::set<std::string> only;
    for (int i = 1; i < argc; i += 2) {
        const std::string a = argv[i];
        const bool help = a == "-h" || a == "--help";
        if (help || i + 1 == argc) {
            if (!help) std::fprintf(stderr, "pnsimp_experiment: %s needs a value\n", a.c_str());
            std::fprintf(help ? stdout : stderr,
                         "usage: pnsimp_experiment [--data DIR] [--out FILE.jsonl] [--samples N] [--targets 1000,2000,1%%]"
                         " [--only NAME,...]\n(defaults: ../shared/data, bench/results/experiment.jsonl, 300000, "
                         "1000,2000,3000,5000,1%%; bench/README.md)\n");
            return help ? 0 : 2;
        }
        const std::string v = argv[i + 1];
        if (a == "--data") data = v;
        else if (a == "--out") out_path = v;
        else if (a == "--samples") samples = std::stoul(v);
        else if (a == "--targets") targets_arg = v;
        else if (a == "--only") {
            std::stringstream ss(v);
            for (std::string x; std::getline(ss, x, ',');) only.insert(x);
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    std::ifstream mf(data + "/manifest.json");
    if (!mf) {
        std::fprintf(stderr, "pnsimp_experiment: %s/manifest.json not found (give --data)\n", data.c_str());
        return 1;
    }
    const auto manifest = nlohmann::json::parse(mf);
    // Cells already measured, in file order; each is rewritten with any variant it lacks.
    std::vector<nlohmann::json> cells;
    std::map<std::string, std::size_t> cell_index;
    const auto cell_key = [](const std::string& mesh, std::size_t target) { return mesh + "/" + std::to_string(target); };
    {
        std::ifstream prev(out_path);
        for (std::string line; std::getline(prev, line);)
            if (!line.empty()) {
                auto j = nlohmann::json::parse(line);
                cell_index[cell_key(j["mesh"].get<std::string>(), j["target"].get<std::size_t>())] = cells.size();
                cells.push_back(std::move(j));
            }
    }
    const auto save = [&] {  // whole file, replaced at once: an interruption never leaves half a line
        const std::string tmp = out_path + ".tmp";
        {
            std::ofstream out(tmp, std::ios::trunc);
            for (const auto& c : cells) out << c.dump() << "\n";
            if (!out) throw std::runtime_error("cannot write " + tmp);
        }
        std::filesystem::rename(tmp, out_path);
    };
    MeasureOptions mo;
    mo.samples = samples;
    for (const auto& row : manifest) {
        if (row["split"] != "quality") continue;
        const std::string name = row["short"];
        if (!only.empty() && !only.count(name)) continue;
        ReadResult rr;
        try {
            rr = read_mesh(data + "/" + row["path"].get<std::string>());
        } catch (const Error& e) {
            std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
            continue;
        }
        const RepairReport repaired = repair(rr.mesh);  // the CLI's default
        const std::string repair_summary = repaired.summary();
        const TriangleMesh& in = rr.mesh;
        const FeatureField feat = compute_features(in, angle_weighted_normals(in));
        std::vector<char> region(in.num_vertices());
        for (std::size_t i = 0; i < region.size(); ++i) region[i] = feat.metric[i] > feat.alpha;
        std::vector<std::size_t> targets;
        std::stringstream ts(targets_arg);
        for (std::string t; std::getline(ts, t, ',');)
            targets.push_back(t.back() == '%' ? std::size_t(std::llround(std::stod(t) / 100 * double(in.num_faces()))) : std::stoul(t));
        for (std::size_t target : targets) {
            if (target < 50 || 2 * target > in.num_faces()) continue;  // too small, or not a simplification
            const auto found = cell_index.find(cell_key(name, target));
            const bool existing = found != cell_index.end();
            // Cells from before the experiment repaired its inputs carry no "repair"; they stand
            // for the repaired input only where there was nothing to repair.
            const bool rerun = existing && cells[found->second].value("repair", std::string("nothing to repair")) != repair_summary;
            if (rerun) {
                std::fprintf(stderr, "%s %zu: the file's cell was measured without the repair (%s); re-running it\n",
                             name.c_str(), target, repair_summary.c_str());
                cells[found->second]["variants"] = nlohmann::json::object();
                cells[found->second]["repair"] = repair_summary;
                cells[found->second].erase("added_seconds");
            }
            const auto cell_start = Clock::now();
            nlohmann::json cell = existing ? cells[found->second]
                                           : nlohmann::json{{"mesh", name}, {"cat", row["cat"]}, {"input_faces", in.num_faces()},
                                                            {"target", target}, {"samples", samples}, {"repair", repair_summary},
                                                            {"variants", nlohmann::json::object()}};
            if (existing && cell["samples"] != samples) {
                std::fprintf(stderr, "%s %zu: the file's cell used %s samples, not %zu; skipped (use another --out)\n",
                             name.c_str(), target, cell["samples"].dump().c_str(), samples);
                continue;
            }
            // Does any of these variants still need running?
            const auto want = [&](std::initializer_list<const char*> keys) {
                for (const char* k : keys)
                    if (!cell["variants"].contains(k)) return true;
                return false;
            };
            const std::size_t variants_before = cell["variants"].size();
            auto record = [&](const std::string& key, const TriangleMesh& m, double secs, bool pn_base, bool with_region) {
                nlohmann::json v = {{"faces", m.num_faces()}, {"vertices", referenced_vertices(m)}, {"seconds", secs}};
                try {
                    const DistanceReport d = measure_distance(in, m, mo);
                    v["max_rel"] = d.max / d.diagonal;
                    v["mean_rel"] = d.mean / d.diagonal;
                    v["rms_rel"] = d.rms / d.diagonal;
                    if (with_region) {
                        const DistanceReport fr = measure_distance_in_region(in, m, region, mo);
                        v["region_mean_rel"] = fr.mean / d.diagonal;
                        v["region_rms_rel"] = fr.rms / d.diagonal;
                        v["region_max_rel"] = fr.max / d.diagonal;
                    }
                } catch (const Error& e) {
                    v["error"] = e.what();
                }
                v["bytes"] = (pn_base ? 24 : 12) * referenced_vertices(m) + 12 * m.num_faces();  // docs/method.md#measuring-the-output, storage
                cell["variants"][key] = v;
            };
            SimplifyReport last;  // of the last simplify_timed call
            auto simplify_timed = [&](Variant v, double& secs) {
                v.o.target_faces = target;
                const auto t0 = Clock::now();
                SimplifyResult r = simplify(in, v.o, v.x);
                secs = seconds(t0);
                last = r.report;
                return r.mesh;
            };
            double s = 0;
            // The variants measured before the λ mix became normalized keep the paper's raw mix,
            // stated here, so that their stored cells stay valid; (x) is today's default.
            Variant raw;
            raw.x.lambda = {0.5, 0.25, 0.25};
            raw.x.lambda_mix = LambdaMix::Raw;
            Variant qem;
            qem.o.metric = Metric::QEM;
            if (want({"a_qem_flat", "b_qem_pn2", "b_qem_pn4", "b_qem_pn8"})) {
                const TriangleMesh a = simplify_timed(qem, s);
                record("a_qem_flat", a, s, false, true);
                for (int n : {2, 4, 8}) record("b_qem_pn" + std::to_string(n), tessellate(a, n, 0), s, true, false);
            }
            if (want({"c_pn_flat", "c_pn_pn2", "c_pn_pn4", "c_pn_pn8"})) {
                Variant pn = raw;
                pn.x.base_normals = BaseNormals::Carried;  // (c): the paper's metric, λ and normals, no features
                const TriangleMesh c = simplify_timed(pn, s);
                record("c_pn_flat", c, s, true, false);
                for (int n : {2, 4, 8}) record("c_pn_pn" + std::to_string(n), tessellate(c, n, 0), s, true, n == 2);
            }
            // Beyond the paper (docs/method.md#placement-on-the-input): base vertices on the input surface with its normals.
            if (want({"s_pn_surface_pn2", "s_pn_surface_pn4", "s_pn_surface_pn8"})) {
                Variant pns = raw;
                pns.x.base_normals = BaseNormals::Surface;
                const TriangleMesh cs = simplify_timed(pns, s);
                for (int n : {2, 4, 8}) record("s_pn_surface_pn" + std::to_string(n), tessellate(cs, n, 0), s, true, false);
            }
            // Beyond the paper (issue 5): the least-squares fit of the normals, and of normals and
            // positions (the default for --metric pn); the crease rule at 40° on CAD parts.
            if (want({"u_pn_fit_pn4"})) {
                Variant pnf = raw;
                pnf.x.base_normals = BaseNormals::Fit;
                const TriangleMesh cf = simplify_timed(pnf, s);
                record("u_pn_fit_pn4", tessellate(cf, 4, 0), s, true, false);
            }
            if (want({"v_pn_fitpos_pn2", "v_pn_fitpos_pn4", "v_pn_fitpos_pn8"})) {
                Variant pnd = raw;  // BaseNormals::Auto: fit with positions
                const TriangleMesh cd = simplify_timed(pnd, s);
                for (int n : {2, 4, 8}) record("v_pn_fitpos_pn" + std::to_string(n), tessellate(cd, n, 0), s, true, n == 4);
            }
            // Issue 5 item 2: the default — the λ mix over plane counts (lambda_normalized) at the
            // λ a trial on 11 cells chose, with the fit of normals and positions.
            if (want({"x_pn_fitpos_lnorm_pn4"})) {
                Variant pnl;
                const TriangleMesh cl = simplify_timed(pnl, s);
                record("x_pn_fitpos_lnorm_pn4", tessellate(cl, 4, 0), s, true, false);
            }
            // The default with flat patches (`--flat-patches`, on by default only with creases):
            // what they buy where the base may be split.
            if (want({"z_pn_default_flat_pn4"})) {
                Variant pnz;
                pnz.x.flat_patches = true;
                const TriangleMesh cz = simplify_timed(pnz, s);
                record("z_pn_default_flat_pn4", tessellate(cz, 4, 0, 0.0), s, true, false);  // split edges
            }
            // The default with creases at 40° (split vertices, crease lines of under 5 edges
            // dropped), on every mesh: what --crease-angle 40 costs on scans and buys on CAD.
            if (want({"y_pn_default_crease40_pn4"})) {
                Variant pny;
                pny.o.crease_angle_deg = 40;
                const TriangleMesh cy = simplify_timed(pny, s);
                record("y_pn_default_crease40_pn4", tessellate(cy, 4, 0, 0.0), s, true, false);
            }
            // The QEM trial (`--qem-trial`): flat QEM's collapses placed and fitted the same way,
            // the base with the lower measured RMS kept; with the default and with creases at 40°.
            if (want({"q_pn_default_qemtrial_pn4"})) {
                Variant pnq;
                pnq.x.qem_trial = true;
                const TriangleMesh cq = simplify_timed(pnq, s);
                record("q_pn_default_qemtrial_pn4", tessellate(cq, 4, 0), s, true, false);
            }
            if (want({"r_pn_crease40_qemtrial_pn4"})) {
                Variant pnr;
                pnr.o.crease_angle_deg = 40;
                pnr.x.qem_trial = true;
                const TriangleMesh cr = simplify_timed(pnr, s);
                record("r_pn_crease40_qemtrial_pn4", tessellate(cr, 4, 0, 0.0), s, true, false);  // split edges
            }
            // The same with the Hausdorff pass (`--hausdorff-pass`): a last fit weighing the
            // furthest points, and a base within flat QEM's maximum preferred where the trial has one.
            if (want({"t_pn_crease40_qemtrial_hausdorff_pn4"})) {
                Variant pnt;
                pnt.o.crease_angle_deg = 40;
                pnt.x.qem_trial = true;
                pnt.x.hausdorff_pass = true;
                const TriangleMesh ct = simplify_timed(pnt, s);
                record("t_pn_crease40_qemtrial_hausdorff_pn4", tessellate(ct, 4, 0, 0.0), s, true, false);  // split edges
            }
            // The default (`pnsimp simplify` without options): the adaptive one, whose candidates,
            // creases and Hausdorff pass run where its measurements call for them.
            if (want({"m_pn_adaptive_default_pn4"})) {
                Variant pnm;
                pnm.x = expert_options(pnm.o);
                const TriangleMesh cm = simplify_timed(pnm, s);
                record("m_pn_adaptive_default_pn4", tessellate(cm, 4, 0, 0.0), s, true, false);  // split edges
                auto& v = cell["variants"]["m_pn_adaptive_default_pn4"];
                v["candidates_tried"] = last.candidates_tried;
                v["kept"] = last.trial_kept.empty() ? "pn" : last.trial_kept;
                v["hausdorff_kept"] = last.hausdorff_kept;
                v["crease_edges"] = last.base_crease_edges;
            }
            if (row["cat"] == "cad" && want({"w_pn_fitpos_crease40_pn4"})) {
                Variant pnc = raw;
                pnc.o.crease_angle_deg = 40;
                const TriangleMesh cc = simplify_timed(pnc, s);
                record("w_pn_fitpos_crease40_pn4", tessellate(cc, 4, 0, 0.0), s, true, false);  // split creases
            }
            if (want({"d_paper_flat", "e_paper_pn2", "e_paper_pn4", "e_paper_pn8"})) {
                Variant paper = raw;  // --preset paper: λ = (0.5, 0.25, 0.25) raw, features on, max inheritance
                paper.x.features = true;
                paper.x.base_normals = BaseNormals::Carried;
                const TriangleMesh d = simplify_timed(paper, s);
                record("d_paper_flat", d, s, true, true);
                for (int n : {2, 4, 8}) record("e_paper_pn" + std::to_string(n), tessellate(d, n, 0), s, true, n == 2);
            }
            auto t0 = Clock::now();
            if (want({"f_meshopt"})) {
                const TriangleMesh f = bench::meshopt_simplify_to(in, target);
                record("f_meshopt", f, seconds(t0), false, false);
            }
            for (bool lt : {true, false}) {
                if (!want({lt ? "g_cgal_lt" : "h_cgal_gh"})) continue;
                t0 = Clock::now();
                const auto g = run_cgal(in, target, lt);
                const double secs = seconds(t0);
                if (g) record(lt ? "g_cgal_lt" : "h_cgal_gh", *g, secs, false, false);
                else cell["variants"][lt ? "g_cgal_lt" : "h_cgal_gh"] = {{"error", "not a valid CGAL surface mesh (non-manifold input)"}};
            }
            // CGAL Lindstrom-Turk at twice the faces: equal vertex storage with a PN base.
            if (2 * target < in.num_faces() && want({"g_cgal_lt_2x"})) {
                t0 = Clock::now();
                const auto g = run_cgal(in, 2 * target, true);
                const double secs = seconds(t0);
                if (g) record("g_cgal_lt_2x", *g, secs, false, false);
                else cell["variants"]["g_cgal_lt_2x"] = {{"error", "not a valid CGAL surface mesh (non-manifold input)"}};
            }
            for (double k : {2.0, 4.0 / 3.0}) {
                SimplifyOptions q2 = qem.o;
                q2.target_faces = std::size_t(std::llround(k * double(target)));
                if (q2.target_faces >= in.num_faces() || !want({k == 2.0 ? "qem_flat_2x" : "qem_flat_1.33x"})) continue;
                t0 = Clock::now();
                const TriangleMesh m = simplify(in, q2).mesh;
                record(k == 2.0 ? "qem_flat_2x" : "qem_flat_1.33x", m, seconds(t0), false, false);
            }
            if (existing && cell["variants"].size() == variants_before) continue;  // nothing was missing
            if (rerun) {
                cell["cell_seconds"] = seconds(cell_start);
                cells[found->second] = cell;
            } else if (existing) {
                cell["added_seconds"] = cell.value("added_seconds", 0.0) + seconds(cell_start);
                cells[found->second] = cell;
            } else {
                cell["cell_seconds"] = seconds(cell_start);
                cell_index[cell_key(name, target)] = cells.size();
                cells.push_back(cell);
            }
            save();
            std::fprintf(stderr, "%-18s %6zu faces: %.1f s%s\n", name.c_str(), target, seconds(cell_start),
                         rerun ? " (re-run)" : existing ? " (variants added)" : "");
        }
    }
    return 0;
}
