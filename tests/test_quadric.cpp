// minimize_quadric (src/math/quadric.h): the plain solve where the quadric is well conditioned,
// the truncated one (Lindstrom 2000) where a direction is unconstrained, with closed-form answers;
// and the PN midpoint transfer (src/quadric/pn_quadrics.h) against the PN edge curve it stands for.
#include <gtest/gtest.h>

#include <random>

#include "quadric/quadric.h"
#include "quadric/pn_quadrics.h"

using namespace pnsimp;

namespace {

Quadric plane_through(const Vec3& n, const Vec3& p, double w = 1.0) {
    const Vec3 u = normalized(n);
    return Quadric::plane(u, -dot(u, p), w);
}

TEST(MinimizeQuadric, ThreePlanesMeetInTheirCommonPoint) {
    const Vec3 p{0.3, -0.2, 0.7};
    const Quadric q = plane_through({1, 0.2, 0}, p) + plane_through({0, 1, 0.3}, p) + plane_through({0.1, 0, 1}, p);
    const Vec3 v = minimize_quadric(q, {5, 5, 5});
    EXPECT_NEAR(v.x, p.x, 1e-12);
    EXPECT_NEAR(v.y, p.y, 1e-12);
    EXPECT_NEAR(v.z, p.z, 1e-12);
}

TEST(MinimizeQuadric, RandomWellConditionedQuadricsHaveAZeroGradient) {
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    for (int i = 0; i < 1000; ++i) {
        Quadric q;
        for (int k = 0; k < 6; ++k) q += plane_through({g(rng), g(rng), g(rng)}, {g(rng), g(rng), g(rng)}, 1 + k);
        const Vec3 v = minimize_quadric(q, {g(rng), g(rng), g(rng)});
        const Eigen::Vector3d grad = q.A() * Eigen::Vector3d(v.x, v.y, v.z) + q.b();
        EXPECT_LT(grad.norm(), 1e-9) << "quadric " << i;
    }
}

// Two planes leave a line free: the answer is the reference point's projection onto that line.
TEST(MinimizeQuadric, AnUnconstrainedDirectionKeepsTheReference) {
    const Quadric q = plane_through({1, 0, 0}, {0.5, 0, 0}) + plane_through({0, 1, 0}, {0, -0.25, 0});
    const Vec3 v = minimize_quadric(q, {3, 4, 0.125});
    EXPECT_NEAR(v.x, 0.5, 1e-12);
    EXPECT_NEAR(v.y, -0.25, 1e-12);
    EXPECT_DOUBLE_EQ(v.z, 0.125);
}

// A third plane of weight w: below the cutoff (1e-7 of the largest eigenvalue) it is ignored,
// above it the planes' common point is the answer (w ≥ 1e-6 takes the fast path, w ≤ 1e-8 the
// eigen-solver).
TEST(MinimizeQuadric, TheCutoffDecidesOnEachSideOfIt) {
    const Vec3 p{0.5, -0.25, 0.75};
    const Quadric two = plane_through({1, 0, 0}, p) + plane_through({0, 1, 0}, p);
    for (double w : {1e-9, 1e-8}) {  // truncated: z stays at the reference's
        const Vec3 v = minimize_quadric(two + plane_through({0, 0, 1}, p, w), {0, 0, 2});
        EXPECT_NEAR(v.z, 2.0, 1e-12) << "w " << w;
    }
    for (double w : {1e-6, 1e-5, 1e-3, 1.0}) {  // kept: the common point
        const Vec3 v = minimize_quadric(two + plane_through({0, 0, 1}, p, w), {0, 0, 2});
        EXPECT_NEAR(v.x, p.x, 1e-9) << "w " << w;
        EXPECT_NEAR(v.y, p.y, 1e-9) << "w " << w;
        EXPECT_NEAR(v.z, p.z, 1e-9) << "w " << w;
    }
}

TEST(MinimizeQuadric, AZeroQuadricReturnsTheReference) {
    const Vec3 v = minimize_quadric(Quadric{}, {1, 2, 3});
    EXPECT_EQ(v.x, 1);
    EXPECT_EQ(v.y, 2);
    EXPECT_EQ(v.z, 3);
}

}  // namespace

// Paper eq. 3: the transferred quadric, at any new vertex position v, measures the old
// quadric at the midpoint of the PN edge curve from v (normal n) to p (normal n_p): the cubic
// Bézier of Vlachos et al. 2001 with inner control points (2 P0 + P3 − ((P3 − P0)·n0) n0) / 3
// and its mirror, evaluated at t = ½ as (P0 + 3 P1 + 3 P2 + P3) / 8.
TEST(PnMidpointTransfer, MeasuresTheOldQuadricAtTheNewEdgeCurvesMidpoint) {
    std::mt19937 rng(11);
    std::normal_distribution<double> g;
    const auto unit = [&] { return normalized(Vec3{g(rng), g(rng), g(rng)}); };
    for (int i = 0; i < 200; ++i) {
        Quadric q;
        for (int k = 0; k < 4; ++k) q += plane_through(unit(), {g(rng), g(rng), g(rng)}, 0.5 + k);
        const Vec3 p{g(rng), g(rng), g(rng)}, np = unit(), n = unit();
        const Quadric t = pn_midpoint_transfer(q, p, np, n);
        for (int k = 0; k < 5; ++k) {
            const Vec3 v{g(rng), g(rng), g(rng)};
            const Vec3 P1 = (1.0 / 3.0) * (2.0 * v + p - dot(p - v, n) * n);
            const Vec3 P2 = (1.0 / 3.0) * (2.0 * p + v - dot(v - p, np) * np);
            const Vec3 mid = 0.125 * (v + 3.0 * P1 + 3.0 * P2 + p);
            const double expected = q.evaluate(mid);
            EXPECT_NEAR(t.evaluate(v), expected, 1e-11 * std::max(1.0, expected)) << "case " << i << ", point " << k;
        }
    }
}
