// Metro-style measurement (docs/method.md#measuring-the-output): closed-form answers and an independent brute force.
#include <CGAL/Simple_cartesian.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

#include "measure/measure_within.h"
#include "measure/surface_index_parts.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"

using namespace pnsimp;

namespace {

// Brute force over every triangle with CGAL's kernel distance (the index projects by its own
// code, so this is an independent answer).
double brute_distance(const TriangleMesh& m, const Vec3& p) {
    using K = CGAL::Simple_cartesian<double>;
    const auto pt = [](const Vec3& v) { return K::Point_3(v.x, v.y, v.z); };
    double best = 1e300;
    for (const Triangle& t : m.triangles)
        best = std::min(best, CGAL::squared_distance(pt(p), K::Triangle_3(pt(m.positions[t[0]]), pt(m.positions[t[1]]),
                                                                           pt(m.positions[t[2]]))));
    return std::sqrt(best);
}

TriangleMesh square(double z) {
    TriangleMesh m = shapes::plane_grid(3, 1.0);
    for (Vec3& p : m.positions) p.z = z;
    return m;
}

// An n × n grid of integer points in z = 0, two triangles per cell: around an interior vertex
// the faces are exactly as close to a point above it (integer arithmetic).
TriangleMesh integer_grid(std::uint32_t n) {
    TriangleMesh m;
    for (std::uint32_t y = 0; y < n; ++y)
        for (std::uint32_t x = 0; x < n; ++x) m.positions.push_back({double(x), double(y), 0});
    for (std::uint32_t y = 0; y + 1 < n; ++y)
        for (std::uint32_t x = 0; x + 1 < n; ++x) {
            const std::uint32_t v = n * y + x;
            m.triangles.push_back({v, v + 1, v + n + 1});
            m.triangles.push_back({v, v + n + 1, v + n});
        }
    return m;
}

// The first face of the mesh with corner v.
std::uint32_t first_face_at(const TriangleMesh& m, std::uint32_t v) {
    for (std::uint32_t f = 0; f < m.num_faces(); ++f)
        for (auto c : m.triangles[f])
            if (c == v) return f;
    return ~0u;
}

MeasureOptions small(std::size_t n) {
    MeasureOptions o;
    o.samples = n;
    return o;
}

}  // namespace

TEST(Measure, MeshAgainstItselfIsZero) {
    const TriangleMesh m = shapes::torus(20, 12);
    const DistanceReport r = measure_distance(m, m, small(20000));
    // Zero up to the rounding of a closest-point computation.
    EXPECT_LT(r.max, 1e-12 * r.diagonal);
    EXPECT_LT(r.mean, 1e-12 * r.diagonal);
    EXPECT_LT(r.rms, 1e-12 * r.diagonal);
}

TEST(Measure, ParallelSquaresAreTheirOffsetApart) {
    const double d = 0.0375;
    const DistanceReport r = measure_distance(square(0), square(d), small(50000));
    for (double x : {r.max, r.mean, r.rms, r.a_to_b.max, r.b_to_a.mean, r.a_to_b.rms}) EXPECT_NEAR(x, d, 1e-9 * d);
    EXPECT_NEAR(r.diagonal, std::sqrt(2.0), 1e-12);
}

TEST(Measure, ScaledSphereIsWithinItsRadialOffset) {
    const double eps = 1e-3;
    const TriangleMesh s = shapes::icosphere(3);
    TriangleMesh big = s;
    for (Vec3& p : big.positions) p *= 1 + eps;
    // Faces are parallel: the distance lies between ε × (nearest face-plane distance from the
    // centre) and ε × radius.
    double hmin = 1;
    for (const Triangle& t : s.triangles) {
        const Vec3 n = normalized(cross(s.positions[t[1]] - s.positions[t[0]], s.positions[t[2]] - s.positions[t[0]]));
        hmin = std::min(hmin, dot(n, s.positions[t[0]]));
    }
    const DistanceReport r = measure_distance(s, big, small(100000));
    for (double x : {r.max, r.mean, r.rms}) {
        EXPECT_GE(x, eps * hmin * (1 - 1e-9));
        EXPECT_LE(x, eps * (1 + 1e-9));
    }
}

TEST(Measure, PnSphereIsCloserThanFlat) {
    const TriangleMesh reference = shapes::icosphere(6, 3.0);  // dense stand-in for the sphere
    const TriangleMesh base = shapes::icosphere(2, 3.0);       // exact sphere normals
    const DistanceReport flat = measure_distance(reference, base, small(200000));
    const DistanceReport pn = measure_distance(reference, tessellate(base, 4), small(200000));
    EXPECT_LT(pn.mean, 0.5 * flat.mean);
    EXPECT_LT(pn.max, flat.max);
}

// The one-sided figures of Metro's samples of `from` (area, edge, and its vertices) against
// `to`, each distance by brute force.
OneSidedDistance brute_one_sided(const TriangleMesh& from, const TriangleMesh& to, const SurfaceSamples& s) {
    OneSidedDistance r;
    double sum = 0, sum2 = 0;
    for (const Vec3& p : s.area) {
        const double x = brute_distance(to, p);
        r.max = std::max(r.max, x);
        sum += x;
        sum2 += x * x;
    }
    for (const Vec3& p : s.edge) r.max = std::max(r.max, brute_distance(to, p));
    for (const Vec3& p : from.positions) r.max = std::max(r.max, brute_distance(to, p));
    r.mean = sum / double(s.area.size());
    r.rms = std::sqrt(sum2 / double(s.area.size()));
    return r;
}

TEST(Measure, AgreesWithBruteForceOnTheSameSamples) {
    const TriangleMesh meshes[3] = {shapes::torus(10, 6), shapes::icosphere(1, 2.0), shapes::cube_grid(2, 0.7)};
    for (int i = 0; i < 3; ++i) {
        const TriangleMesh& from = meshes[i];
        const TriangleMesh& to = meshes[(i + 1) % 3];
        MeasureOptions o = small(3000);
        o.edge_sample_fraction = 0.2;
        const OneSidedDistance d = one_sided_distance(from, SurfaceIndex(to), o);
        const OneSidedDistance e = brute_one_sided(from, to, sample_surface(from, 3000, 600, o.seed));
        EXPECT_NEAR(d.max, e.max, 1e-12);
        EXPECT_NEAR(d.mean, e.mean, 1e-12);
        EXPECT_NEAR(d.rms, e.rms, 1e-12);
    }
}

TEST(Measure, StreamedInChunksAgreesWithBruteForceOnAllSamples) {
    // More samples than one chunk of the streamed measurement (2^18), area and edge, with a
    // partial last chunk: the figures are those of all samples at once.
    const TriangleMesh from = shapes::icosphere(1, 2.0), to = shapes::cube_grid(1, 1.3);
    MeasureOptions o = small(600001);
    o.edge_sample_fraction = 0.5;
    const OneSidedDistance d = one_sided_distance(from, SurfaceIndex(to), o);
    const SurfaceSamples s = sample_surface(from, 600001, 300000, o.seed);
    ASSERT_EQ(d.area_samples, 600001u);
    ASSERT_EQ(d.edge_samples, 300000u);
    const OneSidedDistance e = brute_one_sided(from, to, s);
    EXPECT_NEAR(d.max, e.max, 1e-12);
    EXPECT_NEAR(d.mean, e.mean, 1e-12);
    EXPECT_NEAR(d.rms, e.rms, 1e-12);
    // The edge samples are not a copy of the area samples (their stream starts after them).
    EXPECT_NE(s.edge[0].x, s.area[0].x);
}

TEST(Measure, ClosestPointWithOrWithoutHintAgreesWithBruteForce) {
    // Queries near the surface, far from it and inside; searched near the previous query's point
    // (the way measurement does it) and near a point on the far side (a poor start): the same
    // answer each time, equal to the brute force.
    const TriangleMesh m = shapes::torus(24, 12);
    const SurfaceIndex index(m);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    const Vec3 far = index.closest({-3, -3, 0}).point;
    Vec3 prev = far;
    for (int i = 0; i < 400; ++i) {
        const Vec3 q{u(rng), u(rng), 0.5 * u(rng)};
        const double expected = brute_distance(m, q);
        const SurfaceIndex::Hit a = index.closest(q), b = index.closest(q, prev), c = index.closest(q, far);
        EXPECT_NEAR(a.distance, expected, 1e-12);
        ASSERT_LT(a.face, m.num_faces());
        const Triangle& t = m.triangles[a.face];  // the point lies on the face it names
        EXPECT_NEAR(norm(a.point - q), a.distance, 1e-12);
        TriangleMesh face;
        face.positions = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
        face.triangles = {{0, 1, 2}};
        EXPECT_NEAR(brute_distance(face, a.point), 0.0, 1e-12);
        for (const SurfaceIndex::Hit& h : {b, c}) {
            EXPECT_EQ(h.face, a.face);
            EXPECT_EQ(h.point, a.point);
            EXPECT_EQ(h.distance, a.distance);
        }
        prev = b.point;
    }
}

// A borrowing index gives the owning index's answers, with and without zero-area faces (which
// neither indexes, and whose presence makes the borrowing one keep its own triangles), and names
// faces by their index in the mesh given.
TEST(Measure, ABorrowingIndexAnswersAsTheOwningOne) {
    TriangleMesh m = shapes::torus(24, 12);
    for (int with_degenerate = 0; with_degenerate < 2; ++with_degenerate) {
        if (with_degenerate) {  // two zero-area faces first: every face index moves by two
            m.triangles.insert(m.triangles.begin(), {Triangle{0, 0, 1}, Triangle{2, 2, 2}});
        }
        const SurfaceIndex own(m), borrowed = SurfaceIndex::borrowing(m);
        EXPECT_EQ(borrowed.num_faces(), m.num_faces());
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(-2.5, 2.5);
        for (int i = 0; i < 300; ++i) {
            const Vec3 q{u(rng), u(rng), 0.5 * u(rng)};
            const SurfaceIndex::Hit a = own.closest(q), b = borrowed.closest(q);
            ASSERT_EQ(a.face, b.face);
            ASSERT_EQ(a.point, b.point);
            ASSERT_GE(a.face, std::uint32_t(2 * with_degenerate));
            EXPECT_NEAR(a.distance, brute_distance(m, q), 1e-12);
        }
    }
}

TEST(Measure, ClosestPointTiesGoToTheFirstFaceWhateverTheStart) {
    // A 4 × 4 grid of integer points: above an interior vertex, every face around it is exactly
    // as close (integer arithmetic), and the first of them in the mesh is the answer, from any
    // start.
    const TriangleMesh m = integer_grid(4);
    const SurfaceIndex index(m);
    for (std::uint32_t v : {5u, 6u, 9u, 10u}) {
        const std::uint32_t first = first_face_at(m, v);
        const Vec3 q = m.positions[v] + Vec3{0, 0, 1};
        EXPECT_EQ(index.closest(q).face, first);
        for (const Vec3& near : m.positions) {
            const SurfaceIndex::Hit h = index.closest(q, near);
            EXPECT_EQ(h.face, first);
            EXPECT_EQ(h.point, m.positions[v]);
            EXPECT_EQ(h.distance, 1.0);
        }
    }
}

// An index cut into spatial parts (as inputs of millions of faces are, to build one part's tree at
// a time) gives the one tree's answers: the same face, point and distance, from every start,
// with zero-area faces left out, and ties across parts still going to the first face.
TEST(Measure, AnIndexInPartsAnswersAsOneTree) {
    TriangleMesh m = shapes::torus(64, 32);  // 4096 faces in 16 parts of 256
    m.triangles.insert(m.triangles.begin() + 100, {Triangle{0, 0, 1}, Triangle{5, 5, 5}});
    for (SurfaceIndex::Tree tree : {SurfaceIndex::Tree::Fast, SurfaceIndex::Tree::Small}) {
        const SurfaceIndex whole(m, {}, tree), parts = surface_index_in_parts(m, 256, tree);
        EXPECT_EQ(parts.num_faces(), m.num_faces());
        std::mt19937 rng(17);
        std::uniform_real_distribution<double> u(-3.5, 3.5);
        Vec3 prev = whole.closest({0, 0, 0}).point;
        std::set<std::uint32_t> faces;
        for (int i = 0; i < 2000; ++i) {
            const Vec3 q{u(rng), u(rng), 0.6 * u(rng)};
            const SurfaceIndex::Hit a = whole.closest(q);
            for (const SurfaceIndex::Hit& b : {parts.closest(q), parts.closest(q, prev), parts.closest(q, a.point)}) {
                ASSERT_EQ(b.face, a.face) << i;
                ASSERT_EQ(b.point, a.point) << i;
                ASSERT_EQ(b.distance, a.distance) << i;
            }
            faces.insert(a.face);
            prev = a.point;
        }
        EXPECT_GT(faces.size(), 1000u);  // answers from all over the torus, hence from every part
        EXPECT_EQ(faces.count(100), 0u);
        EXPECT_EQ(faces.count(101), 0u);
    }
    // The integer grid of the tie test in 16 parts: above an interior vertex the faces around it,
    // in several parts, are equally close, and the first of them is the answer.
    const TriangleMesh g = integer_grid(8);
    const SurfaceIndex parts = surface_index_in_parts(g, 4, SurfaceIndex::Tree::Small);
    for (std::uint32_t v = 9; v < 55; ++v) {
        if (v % 8 == 0 || v % 8 == 7) continue;
        const std::uint32_t first = first_face_at(g, v);
        const Vec3 q = g.positions[v] + Vec3{0, 0, 1};
        EXPECT_EQ(parts.closest(q).face, first) << v;
        EXPECT_EQ(parts.closest(q, g.positions[0]).face, first) << v;
    }
}

// An index that follows a moving mesh gives a new index's answers after each refit: when the
// points move a little, when they move far, when a face loses its area (the tree is built anew
// without it) and when the arrays are reallocated. Another index refuses refit().
TEST(Measure, AFollowingIndexAnswersAsANewOneAfterItsPointsMove) {
    TriangleMesh m = shapes::torus(48, 24);
    const TriangleMesh start = m;
    SurfaceIndex moving = SurfaceIndex::following(m);
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-3.5, 3.5);
    for (int round = 0; round < 5; ++round) {
        for (std::size_t v = 0; v < m.positions.size(); ++v) {
            const Vec3& p = start.positions[v];
            const double wobble = 1 + 0.05 * std::sin(double(round + 1) * p.x + 3 * p.z);
            m.positions[v] = round == 3 ? 2.0 * p + Vec3{10, 0, 0} : wobble * p;  // round 3: far away
        }
        if (round == 4) {
            m.positions = std::vector<Vec3>(m.positions);  // other arrays
            m.positions[m.triangles[7][1]] = m.positions[m.triangles[7][0]];  // face 7 has no area now
        }
        moving.refit();
        const SurfaceIndex fresh(m);
        const Vec3 shift = round == 3 ? Vec3{10, 0, 0} : Vec3{};
        for (int i = 0; i < 500; ++i) {
            const Vec3 q = Vec3{u(rng), u(rng), 0.6 * u(rng)} + shift;
            const SurfaceIndex::Hit a = fresh.closest(q), b = moving.closest(q);
            ASSERT_EQ(b.face, a.face) << round << " " << i;
            ASSERT_EQ(b.point, a.point) << round << " " << i;
            if (i < 20) {
                EXPECT_NEAR(b.distance, brute_distance(m, q), 1e-12);
            }
            if (round == 4) {
                ASSERT_NE(b.face, 7u);
            }
        }
    }
    SurfaceIndex borrowed = SurfaceIndex::borrowing(m);
    try {
        borrowed.refit();
        FAIL() << "refit() of a borrowing index";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::InvalidArgument);
    }
}

TEST(Measure, SameSeedSameReportAndSymmetricCombination) {
    const TriangleMesh a = shapes::torus(16, 10), b = shapes::icosphere(2, 1.2);
    MeasureOptions o = small(30000);
    const DistanceReport r1 = measure_distance(a, b, o), r2 = measure_distance(a, b, o);
    EXPECT_EQ(r1.max, r2.max);
    EXPECT_EQ(r1.mean, r2.mean);
    EXPECT_EQ(r1.rms, r2.rms);
    o.threads = 1;
    EXPECT_EQ(measure_distance(a, b, o).mean, r1.mean) << "thread count changes nothing";
    EXPECT_EQ(r1.max, std::max(r1.a_to_b.max, r1.b_to_a.max));
    EXPECT_DOUBLE_EQ(r1.mean, 0.5 * (r1.a_to_b.mean + r1.b_to_a.mean));
    EXPECT_DOUBLE_EQ(r1.rms, std::sqrt(0.5 * (r1.a_to_b.rms * r1.a_to_b.rms + r1.b_to_a.rms * r1.b_to_a.rms)));
    o.seed = 2;
    EXPECT_NE(measure_distance(a, b, o).mean, r1.mean) << "another seed draws other samples";
}

TEST(Measure, RegionFiguresCoverOnlyTheRegion) {
    // Two parallel squares; the region is the left half of A's vertices (x < 0.5). Distances are
    // all d, so the region figures equal d, and an empty region gives zeros.
    const double d = 0.02;
    const TriangleMesh a = square(0), b = square(d);
    std::vector<char> left(a.num_vertices()), none(a.num_vertices(), 0);
    for (std::size_t i = 0; i < left.size(); ++i) left[i] = a.positions[i].x < 0.5;
    const DistanceReport r = measure_distance_in_region(a, b, left, small(20000));
    EXPECT_NEAR(r.mean, d, 1e-12);
    EXPECT_NEAR(r.max, d, 1e-12);
    EXPECT_GT(r.a_to_b.area_samples, 5000u);
    EXPECT_LT(r.a_to_b.area_samples, 15000u);
    const DistanceReport z = measure_distance_in_region(a, b, none, small(20000));
    EXPECT_EQ(z.a_to_b.area_samples, 0u);
    EXPECT_EQ(z.mean, 0.0);
}

TEST(Measure, ProgressRisesToOneAndCancelsWithoutChangingTheFigures) {
    const TriangleMesh a = shapes::torus(64, 32), b = shapes::torus(60, 30);
    MeasureOptions o;
    o.samples = 300000;  // about 10 chunks over both directions
    const DistanceReport plain = measure_distance(a, b, o);
    std::vector<double> seen;
    o.progress = [&](double f) { seen.push_back(f); return true; };
    const DistanceReport watched = measure_distance(a, b, o);
    EXPECT_EQ(watched.rms, plain.rms);
    EXPECT_EQ(watched.max, plain.max);
    ASSERT_GE(seen.size(), 10u);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_EQ(seen.front(), 0.0);  // the trees built (Embree's build reports 0 as it goes)
    EXPECT_GE(std::count_if(seen.begin(), seen.end(), [](double f) { return f > 0 && f < 1; }), 8);
    EXPECT_EQ(seen.back(), 1.0);
    o.progress = [](double f) { return f < 0.6; };  // stops in B's samples
    try {
        measure_distance(a, b, o);
        FAIL() << "not cancelled";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
    }
}

// The bounded measurement answers as the full one does, bit for bit, and stops early when the
// bound is broken: far beyond it, after the first chunk of samples.
TEST(Measure, WithinABoundAgreesWithTheFullMeasurementAndStopsEarlyBeyondIt) {
    const TriangleMesh a = shapes::torus(64, 32), b = shapes::torus(60, 30);
    const SurfaceIndex ia(a);
    MeasureOptions o;
    o.samples = 300000;  // about 5 chunks per direction
    const DistanceReport full = measure_distance(a, ia, b, o);
    const std::optional<DistanceReport> at = measure_distance_within(a, ia, b, o, full.max);
    ASSERT_TRUE(at.has_value());
    EXPECT_EQ(at->max, full.max);
    EXPECT_EQ(at->rms, full.rms);
    EXPECT_EQ(at->mean, full.mean);
    EXPECT_EQ(at->a_to_b.max, full.a_to_b.max);
    EXPECT_EQ(at->b_to_a.rms, full.b_to_a.rms);
    EXPECT_EQ(at->b_to_a.vertex_samples, full.b_to_a.vertex_samples);
    double seen = -1;
    ASSERT_TRUE(measure_distance_within(a, ia, b, o, full.max, &seen).has_value());
    EXPECT_EQ(seen, full.max) << "within the bound, the largest distance measured is the max";
    EXPECT_FALSE(measure_distance_within(a, ia, b, o, std::nextafter(full.max, 0.0)).has_value());
    // Stopped early, the largest distance measured is beyond the bound and at most the full max.
    EXPECT_FALSE(measure_distance_within(a, ia, b, o, 0.5 * full.max, &seen).has_value());
    EXPECT_GT(seen, 0.5 * full.max);
    EXPECT_LE(seen, full.max);
    // Progress counts the chunks measured: all of them within the bound, one beyond a bound of 0.
    std::size_t calls = 0;
    o.progress = [&](double f) { calls += f > 0; return true; };
    ASSERT_TRUE(measure_distance_within(a, ia, b, o, full.max).has_value());
    const std::size_t all = calls;
    EXPECT_GE(all, 10u);
    calls = 0;
    EXPECT_FALSE(measure_distance_within(a, ia, b, o, 0.0).has_value());
    EXPECT_EQ(calls, 0u) << "the first chunk breaks the bound before its progress call";
}

TEST(Measure, AnIndexBuildReportsOnTheCallingThreadAndStopsWhenAsked) {
    const TriangleMesh m = shapes::torus(512, 256);  // 131,072 faces: a build Embree reports on
    const std::thread::id caller = std::this_thread::get_id();
    std::size_t calls = 0, elsewhere = 0;
    const SurfaceIndex built(m, [&](double f) {
        ++calls;
        elsewhere += std::this_thread::get_id() != caller;
        return f >= 0 && f <= 1;
    });
    EXPECT_GT(calls, 0u);
    EXPECT_EQ(elsewhere, 0u);
    EXPECT_EQ(built.closest(m.positions[7]).distance, 0.0);
    try {
        const SurfaceIndex stopped(m, [](double) { return false; });
        FAIL() << "not cancelled";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
    }
    // The callback's own exception reaches the caller as it is (e.g. Python's KeyboardInterrupt).
    EXPECT_THROW(SurfaceIndex(m, [](double) -> bool { throw std::range_error("stop"); }), std::range_error);
}

TEST(Measure, JsonHasTheCommandLinesKeys) {
    const TriangleMesh a = shapes::icosphere(2);
    MeasureOptions o;
    o.samples = 1000;
    const DistanceReport r = measure_distance(a, a, o);
    const nlohmann::json plain = nlohmann::json::parse(measure_json(r));
    std::set<std::string> keys;
    for (const auto& [k, v] : plain.items()) keys.insert(k);
    EXPECT_EQ(keys, (std::set<std::string>{"diagonal", "a_to_b", "b_to_a", "symmetric"}));
    EXPECT_EQ(plain["a_to_b"]["area_samples"], 1000);
    EXPECT_EQ(plain["symmetric"]["rms_rel"], r.rms / r.diagonal);
    AttributeDeviation ad;
    ad.uv = true;
    ad.uv_figures.p90 = 0.01;
    const nlohmann::json with_uv = nlohmann::json::parse(measure_json(r, &ad, 512));
    EXPECT_EQ(with_uv["uv"]["p90"], 0.01);
    EXPECT_EQ(with_uv["uv_pixels"]["p90"], 0.01 * 512);
    EXPECT_FALSE(with_uv.contains("colour"));
}
