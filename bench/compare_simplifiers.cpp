// Times pnsimp (QEM and PN metrics) and meshoptimizer 0.18's meshopt_simplify on the same
// in-memory input, alternating A B C A B C, excluding file I/O; measures each output's
// symmetric error against the input with pnsimp's Metro-style measure.
//
//   pnsimp_compare [--runs K] [--samples N] [--pn-features] [--whole] [--json FILE] --targets 1000,5000,1% MESH...
// MESH is a file, or gen:torus:F (a generated smooth torus of about F faces). pn is the default
// (`simplify` without options: Quality::Default's knobs); --pn-features adds the paper's feature
// weights to it. --whole also runs both metrics without
// tiles (ExpertOptions::tiles = false, docs/method.md#tiles), in the same alternation. The PN output is measured both flat and
// as its PN surface tessellated at N = 4 (how it is meant to be used).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "meshopt_reference.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/expert.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

using namespace pnsimp;
using Clock = std::chrono::steady_clock;

namespace {

TriangleMesh load(const std::string& name) {
    if (name.rfind("gen:torus:", 0) == 0) {
        const double f = std::stod(name.substr(10));
        const int nu = int(std::sqrt(f / 2.0 * 2.0)), nv = std::max(3, int(f / 2.0 / nu));
        return shapes::torus(nu, nv, 1.0, 0.35);
    }
    return read_mesh(name).mesh;
}


double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int run(int argc, char** argv) {
    int runs = 3;
    std::size_t samples = 1000000;
    std::string json_path, targets_arg = "1%";
    bool pn_features = false, whole = false;
    std::vector<std::string> meshes;
    const char* usage = "usage: pnsimp_compare [--runs K] [--samples N] [--pn-features] [--whole] [--json FILE] --targets 1000,1% MESH...\n"
                        "MESH: a mesh file, or gen:torus:F (a generated torus of about F faces); bench/README.md\n";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(usage, stdout);
            return 0;
        }
        if (a == "--runs" && i + 1 < argc) runs = std::stoi(argv[++i]);
        else if (a == "--samples" && i + 1 < argc) samples = std::stoul(argv[++i]);
        else if (a == "--json" && i + 1 < argc) json_path = argv[++i];
        else if (a == "--targets" && i + 1 < argc) targets_arg = argv[++i];
        else if (a == "--pn-features") pn_features = true;
        else if (a == "--whole") whole = true;
        else if (a.rfind("--", 0) == 0) {
            std::fprintf(stderr, "pnsimp_compare: unknown option or missing value: %s\n", a.c_str());
            std::fputs(usage, stderr);
            return 2;
        } else meshes.push_back(a);
    }
    if (meshes.empty()) {
        std::fputs(usage, stderr);
        return 2;
    }
    nlohmann::json all = nlohmann::json::array();
    std::printf("%-28s %8s %8s | %9s %9s %9s | %7s %7s | %11s %11s %11s %11s\n", "mesh", "in F", "target", "qem s", "pn s",
                "meshopt s", "qem/mo", "pn/mo", "qem rms %", "pn rms %", "pn4 rms %", "mo rms %");
    for (const std::string& name : meshes) {
        const TriangleMesh in = load(name);
        std::vector<std::size_t> targets;
        std::size_t start = 0;
        while (start <= targets_arg.size()) {
            const std::size_t end = std::min(targets_arg.find(',', start), targets_arg.size());
            const std::string t = targets_arg.substr(start, end - start);
            if (!t.empty()) targets.push_back(t.back() == '%' ? std::size_t(std::llround(std::stod(t) / 100 * double(in.num_faces())))
                                                              : std::stoul(t));
            start = end + 1;
        }
        for (std::size_t target : targets) {
            std::vector<double> tq, tp, tm, tqw, tpw;
            TriangleMesh oq, op, om, oqw, opw;
            const auto timed = [](std::vector<double>& times, auto&& f) {
                const auto t0 = Clock::now();
                auto out = f();
                times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
                return out;
            };
            for (int r = 0; r < runs; ++r) {  // alternating A B C (D E)
                SimplifyOptions o;
                o.target_faces = target;
                o.repair.reset();  // the same in-memory input for all
                o.measure = false;  // measured below, the same way for all
                SimplifyOptions q = o;
                q.metric = Metric::QEM;
                o.metric = Metric::PN;
                ExpertOptions x = expert_options(o);
                x.features = pn_features;
                oq = timed(tq, [&] { return simplify(in, q).mesh; });
                op = timed(tp, [&] { return simplify(in, o, x).mesh; });
                om = timed(tm, [&] { return bench::meshopt_simplify_to(in, target); });
                if (!whole) continue;
                ExpertOptions xq = expert_options(q), xw = x;
                xq.tiles = xw.tiles = false;
                oqw = timed(tqw, [&] { return simplify(in, q, xq).mesh; });
                opw = timed(tpw, [&] { return simplify(in, o, xw).mesh; });
            }
            MeasureOptions mo;
            mo.samples = samples;
            const DistanceReport eq = measure_distance(in, oq, mo), ep = measure_distance(in, op, mo), em = measure_distance(in, om, mo);
            const DistanceReport e4 = measure_distance(in, tessellate(op, 4, 0), mo);
            const double d = eq.diagonal;
            const double mq = median(tq), mp = median(tp), mm = median(tm);
            std::printf("%-28s %8zu %8zu | %9.3f %9.3f %9.3f | %7.2f %7.2f | %11.5f %11.5f %11.5f %11.5f\n",
                        name.substr(name.find_last_of('/') + 1).c_str(), in.num_faces(), target, mq, mp, mm, mq / mm, mp / mm,
                        100 * eq.rms / d, 100 * ep.rms / d, 100 * e4.rms / d, 100 * em.rms / d);
            std::fflush(stdout);
            all.push_back({{"mesh", name}, {"input_faces", in.num_faces()}, {"target", target},
                           {"qem", {{"seconds", mq}, {"faces", oq.num_faces()}, {"rms_rel", eq.rms / d}, {"mean_rel", eq.mean / d}, {"max_rel", eq.max / d}}},
                           {"pn_flat", {{"seconds", mp}, {"faces", op.num_faces()}, {"rms_rel", ep.rms / d}, {"mean_rel", ep.mean / d}, {"max_rel", ep.max / d}}},
                           {"pn_n4", {{"seconds", mp}, {"faces", op.num_faces()}, {"rms_rel", e4.rms / d}, {"mean_rel", e4.mean / d}, {"max_rel", e4.max / d}}},
                           {"pn_features", pn_features}, {"times", {{"qem", tq}, {"pn", tp}, {"meshopt", tm}}},
                           {"meshopt", {{"seconds", mm}, {"faces", om.num_faces()}, {"rms_rel", em.rms / d}, {"mean_rel", em.mean / d}, {"max_rel", em.max / d}}},
                           {"runs", runs}});
            if (whole) {
                const DistanceReport ew = measure_distance(in, oqw, mo), ew4 = measure_distance(in, tessellate(opw, 4, 0), mo);
                std::printf("%-28s %8s %8s | %9.3f %9.3f %9s | %7.2f %7.2f | %11.5f %11s %11.5f   (without tiles)\n", "", "", "",
                            median(tqw), median(tpw), "", median(tqw) / mm, median(tpw) / mm, 100 * ew.rms / d, "",
                            100 * ew4.rms / d);
                std::fflush(stdout);
                all.back()["whole"] = {{"qem", {{"seconds", median(tqw)}, {"rms_rel", ew.rms / d}, {"max_rel", ew.max / d}}},
                                       {"pn_n4", {{"seconds", median(tpw)}, {"rms_rel", ew4.rms / d}, {"max_rel", ew4.max / d}}},
                                       {"times", {{"qem", tqw}, {"pn", tpw}}}};
            }
        }
    }
    if (!json_path.empty()) std::ofstream(json_path) << all.dump(2) << "\n";
    return 0;
}

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {  // an unreadable mesh, a bad number
        std::fprintf(stderr, "pnsimp_compare: %s\n", e.what());
        return 1;
    }
}
