// Curved PN triangles (docs/method.md#pn-triangles) and their four-way split.
#include <gtest/gtest.h>

#include <random>
#include <utility>

#include "pnsimp/pn_surface.h"

using namespace pnsimp;

namespace {

void expect_near(const Vec3& a, const Vec3& b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

Vec3 random_unit(std::mt19937& g) {
    std::normal_distribution<double> n;
    return normalized({n(g), n(g), n(g)});
}

// Corners (0,0,0), (3,0,0), (0,3,0); normals (0,0,1), (0.6,0,0.8), (0,0.6,0.8). Worked by hand:
// b210 = (1,0,0), b120 = (2.36,0,0.48), b021 = (2.36,1,0.48), b012 = (1,2.36,0.48),
// b102 = (0,2.36,0.48), b201 = (0,1,0); E = (1.12,1.12,0.32), V = (1,1,0), b111 = (1.18,1.18,0.48);
// centre b(1/3,1/3) = (1.12,1.12,0.32); m12 = (1.635,0,0.18).
const Vec3 P1{0, 0, 0}, P2{3, 0, 0}, P3{0, 3, 0};
const Vec3 N1{0, 0, 1}, N2{0.6, 0, 0.8}, N3{0, 0.6, 0.8};

}  // namespace

TEST(PNTriangle, HandWorkedControlPointsAndCentre) {
    const PNTriangle t = PNTriangle::build(P1, P2, P3, N1, N2, N3);
    expect_near(t.b210, {1, 0, 0}, 1e-14);
    expect_near(t.b120, {2.36, 0, 0.48}, 1e-14);
    expect_near(t.b021, {2.36, 1, 0.48}, 1e-14);
    expect_near(t.b012, {1, 2.36, 0.48}, 1e-14);
    expect_near(t.b102, {0, 2.36, 0.48}, 1e-14);
    expect_near(t.b201, {0, 1, 0}, 1e-14);
    expect_near(t.b111, {1.18, 1.18, 0.48}, 1e-14);
    expect_near(t.position(1.0 / 3, 1.0 / 3), {1.12, 1.12, 0.32}, 1e-14);
    expect_near(pn_edge_midpoint(P1, P2, N1, N2), {1.635, 0, 0.18}, 1e-14);
    expect_near(t.position(0.5, 0), {1.635, 0, 0.18}, 1e-14);
}

TEST(PNTriangle, InterpolatesCornersAndNormals) {
    std::mt19937 g(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 100; ++trial) {
        const Vec3 p[3] = {{u(g), u(g), u(g)}, {u(g), u(g), u(g)}, {u(g), u(g), u(g)}};
        const Vec3 n[3] = {random_unit(g), random_unit(g), random_unit(g)};
        const PNTriangle t = PNTriangle::build(p[0], p[1], p[2], n[0], n[1], n[2]);
        expect_near(t.position(0, 0), p[0], 1e-15);
        expect_near(t.position(1, 0), p[1], 1e-15);
        expect_near(t.position(0, 1), p[2], 1e-15);
        expect_near(t.normal(0, 0), n[0], 1e-15);
        expect_near(t.normal(1, 0), n[1], 1e-15);
        expect_near(t.normal(0, 1), n[2], 1e-15);
    }
}

TEST(PNTriangle, BoundaryCurveDependsOnlyOnItsEdge) {
    std::mt19937 g(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 50; ++trial) {
        const Vec3 a{u(g), u(g), u(g)}, b{u(g), u(g), u(g)}, c{u(g), u(g), u(g)}, d{u(g), u(g), u(g)};
        const Vec3 na = random_unit(g), nb = random_unit(g), nc = random_unit(g), nd = random_unit(g);
        // Triangles (a, b, c) and (b, a, d) share edge a–b, traversed in opposite directions.
        const PNTriangle t1 = PNTriangle::build(a, b, c, na, nb, nc);
        const PNTriangle t2 = PNTriangle::build(b, a, d, nb, na, nd);
        for (int k = 0; k <= 32; ++k) {
            const double s = k / 32.0;
            expect_near(t1.position(s, 0), t2.position(1 - s, 0), 1e-14);
            expect_near(t1.normal(s, 0), t2.normal(1 - s, 0), 1e-14);
            expect_near(t1.position(s, 0), pn_edge_point(a, b, na, nb, s), 1e-14);
        }
    }
}

TEST(PNTriangle, FlatTriangleWithFaceNormalsStaysPlanar) {
    std::mt19937 g(3);
    std::uniform_real_distribution<double> u(-10, 10);
    for (int trial = 0; trial < 50; ++trial) {
        const Vec3 p1{u(g), u(g), u(g)}, p2{u(g), u(g), u(g)}, p3{u(g), u(g), u(g)};
        const Vec3 n = normalized(cross(p2 - p1, p3 - p1));
        const double size = std::max({norm(p2 - p1), norm(p3 - p1), norm(p3 - p2)});
        const PNTriangle t = PNTriangle::build(p1, p2, p3, n, n, n);
        for (int i = 0; i <= 10; ++i)
            for (int j = 0; i + j <= 10; ++j) {
                const Vec3 q = t.position(i / 10.0, j / 10.0);
                EXPECT_LT(std::abs(dot(q - p1, n)), 1e-12 * size);
                EXPECT_NEAR(dot(t.normal(i / 10.0, j / 10.0), n), 1.0, 1e-12);
            }
    }
}

TEST(PNTriangle, MidpointFormulaEqualsDeCasteljau) {
    std::mt19937 g(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 100; ++trial) {
        const Vec3 pi{u(g), u(g), u(g)}, pj{u(g), u(g), u(g)};
        const Vec3 ni = random_unit(g), nj = random_unit(g);
        // de Casteljau at t = 1/2 on (Pi, b_i, b_j, Pj), written out level by level.
        const Vec3 bi = (2.0 * pi + pj - dot(pj - pi, ni) * ni) / 3.0;
        const Vec3 bj = (2.0 * pj + pi - dot(pi - pj, nj) * nj) / 3.0;
        const Vec3 l1a = 0.5 * (pi + bi), l1b = 0.5 * (bi + bj), l1c = 0.5 * (bj + pj);
        const Vec3 l2a = 0.5 * (l1a + l1b), l2b = 0.5 * (l1b + l1c);
        const Vec3 casteljau = 0.5 * (l2a + l2b);
        expect_near(pn_edge_midpoint(pi, pj, ni, nj), casteljau, 1e-14);
    }
}

TEST(PNTriangle, FourWaySplitUsesBoundaryMidpoints) {
    const auto s = pn_four_way_split(P1, P2, P3, N1, N2, N3);
    const Vec3 m12 = pn_edge_midpoint(P1, P2, N1, N2), m23 = pn_edge_midpoint(P2, P3, N2, N3),
               m31 = pn_edge_midpoint(P3, P1, N3, N1);
    EXPECT_EQ(s[0][0], P1);
    EXPECT_EQ(s[0][1], m12);
    EXPECT_EQ(s[0][2], m31);
    EXPECT_EQ(s[1][0], P2);
    EXPECT_EQ(s[1][1], m23);
    EXPECT_EQ(s[1][2], m12);
    EXPECT_EQ(s[2][0], P3);
    EXPECT_EQ(s[2][1], m31);
    EXPECT_EQ(s[2][2], m23);
    EXPECT_EQ(s[3][0], m12);
    EXPECT_EQ(s[3][1], m23);
    EXPECT_EQ(s[3][2], m31);
    // The split keeps the orientation of the parent: every sub-triangle normal has z > 0 here.
    for (const auto& t : s) EXPECT_GT(cross(t[1] - t[0], t[2] - t[0]).z, 0);
}

// The precomputed weights: the cubic ones are the Bernstein basis (they sum to (w + u + v)³ = 1);
// the normal patch's are Vlachos's, without the 2 of the mixed terms (the sum is normalized), so
// they sum to (w + u + v)² − (wu + uv + wv). At a corner only that corner's weight is non-zero.
TEST(PnTriangleWeights, AreBernsteinBases) {
    for (const auto& [u, v] : {std::pair{0.2, 0.3}, {0.125, 0.625}, {0.7, 0.1}}) {
        const auto k = PNTriangle::Weights::at(u, v);
        double c = 0, q = 0;
        for (double x : k.cubic) c += x;
        for (double x : k.quadratic) q += x;
        EXPECT_NEAR(c, 1.0, 1e-15);
        const double w = 1 - u - v;
        EXPECT_NEAR(q + w * u + u * v + w * v, 1.0, 1e-15);
        EXPECT_DOUBLE_EQ(k.cubic[9], 6 * (1 - u - v) * u * v);
    }
    const auto corner = PNTriangle::Weights::at(1, 0);  // P2
    for (int i = 0; i < 10; ++i) EXPECT_EQ(corner.cubic[i], i == 1 ? 1.0 : 0.0) << i;
    for (int i = 0; i < 6; ++i) EXPECT_EQ(corner.quadratic[i], i == 1 ? 1.0 : 0.0) << i;
}
