// Error-bounded simplification side by side (issue: error-bounded simplification): for each
// mesh and bound E (fraction of the bounding-box diagonal), the faces reached by
//   pnsimp --metric qem --max-error E (flat), pnsimp --metric pn --max-error E (PN surface, N = 4)
//   and meshoptimizer 0.18's meshopt_simplify with target_error at the same E (converted to its
//   own unit, the largest extent), its output measured the same way;
// every output's symmetric Hausdorff measured with pnsimp's measure (--samples per direction).
//   pnsimp_error_bound [--samples 300000] [--errors 0.001,0.01] MESH...   (JSON lines on stdout)
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "meshopt_reference.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"

using namespace pnsimp;

int run(int argc, char** argv) {
    std::size_t samples = 300000;
    std::vector<double> errors = {0.001, 0.01};
    std::vector<std::string> meshes;
    const char* usage = "usage: pnsimp_error_bound [--samples 300000] [--errors 0.001,0.01] MESH...  (JSON lines on stdout;\n"
                        "errors are fractions of the bounding-box diagonal; bench/README.md)\n";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(usage, stdout);
            return 0;
        }
        if (a == "--samples" && i + 1 < argc) samples = std::stoul(argv[++i]);
        else if (a == "--errors" && i + 1 < argc) {
            errors.clear();
            std::stringstream ss(argv[++i]);
            for (std::string x; std::getline(ss, x, ',');) errors.push_back(std::stod(x));
        } else if (a.rfind("--", 0) == 0) {
            std::fprintf(stderr, "pnsimp_error_bound: unknown option or missing value: %s\n", a.c_str());
            std::fputs(usage, stderr);
            return 2;
        } else meshes.push_back(a);
    }
    if (meshes.empty()) {
        std::fputs(usage, stderr);
        return 2;
    }
    int failed = 0;
    MeasureOptions mo;
    mo.samples = samples;
    for (const std::string& path : meshes) {
        TriangleMesh in;
        try {
            in = read_mesh(path).mesh;
            repair(in, RepairOptions{});
        } catch (const Error& e) {
            std::fprintf(stderr, "pnsimp_error_bound: %s\n", e.what());
            ++failed;
            continue;
        }
        const BoundingBox box = bounding_box(in.positions);
        const double diag = box.diagonal();
        const Vec3 ext = box.max - box.min;
        const double extent = std::max({ext.x, ext.y, ext.z});
        for (double e : errors) {
            nlohmann::json row = {{"mesh", path}, {"input_faces", in.num_faces()}, {"error_rel", e}, {"samples", samples}};
            for (Metric m : {Metric::QEM, Metric::PN}) {
                SimplifyOptions o;
                o.metric = m;
                o.max_error = e * diag;
                o.error_samples = samples;
                o.repair.reset();  // the input as read, as meshoptimizer gets it
                const auto t0 = std::chrono::steady_clock::now();
                const SimplifyResult r = simplify(in, o);
                row[m == Metric::QEM ? "pnsimp_qem" : "pnsimp_pn4"] = {
                    {"faces", r.mesh.num_faces()}, {"hausdorff_rel", r.report.measured_max / diag},
                    {"rms_rel", r.report.measured_rms / diag}, {"met", r.report.max_error_met}, {"probes", r.report.error_probes},
                    {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
            }
            const auto t0 = std::chrono::steady_clock::now();
            const TriangleMesh mo_out = bench::meshopt_simplify_error(in, float(e * diag / extent));
            const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const DistanceReport d = measure_distance(in, mo_out, mo);
            row["meshopt"] = {{"faces", mo_out.num_faces()}, {"hausdorff_rel", d.max / diag}, {"rms_rel", d.rms / diag},
                              {"met", d.max <= e * diag}, {"seconds", secs}};
            std::printf("%s\n", row.dump().c_str());
            std::fflush(stdout);
        }
    }
    return failed ? 1 : 0;
}

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {  // a bad number, a failed simplification
        std::fprintf(stderr, "pnsimp_error_bound: %s\n", e.what());
        return 1;
    }
}
