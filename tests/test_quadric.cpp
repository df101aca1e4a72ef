// minimize_quadric (src/math/quadric.h): the plain solve where the quadric is well conditioned,
// the truncated one (Lindstrom 2000) where a direction is unconstrained, with closed-form answers.
#include <gtest/gtest.h>

#include <random>

#include "math/quadric.h"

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
// above it the planes' common point is the answer — on both sides of the fast path's 1e-4 bound.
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
