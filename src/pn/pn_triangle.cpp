// Curved PN triangles: Vlachos, Peters, Boyd, Mitchell, "Curved PN Triangles", I3D 2001.
// Formulas in docs/method.md#pn-triangles; the four-way split in docs/method.md#the-four-way-split.
#include "pnsimp/pn_surface.h"

namespace pnsimp {
namespace {

// docs/method.md#pn-triangles: v_ij = 2 (Pj − Pi)·(Ni + Nj) / |Pj − Pi|², and the mid-edge normal
// normalize(Ni + Nj − v_ij (Pj − Pi)). A zero-length edge gives normalize(Ni + Nj).
Vec3 mid_normal(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj) {
    const Vec3 d = pj - pi;
    const double l2 = squared_norm(d);
    const double v = l2 > 0 ? 2.0 * dot(d, ni + nj) / l2 : 0.0;
    return normalized(ni + nj - v * d);
}

}  // namespace

Vec3 pn_edge_control(const Vec3& pi, const Vec3& pj, const Vec3& ni) {
    const double w = dot(pj - pi, ni);  // w_ij = (Pj − Pi)·Ni
    return (2.0 * pi + pj - w * ni) / 3.0;
}

Vec3 pn_edge_midpoint(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj) {
    // docs/method.md#pn-triangles: m_ij = (Pi + Pj)/2 − [((Pj − Pi)·Ni) Ni + ((Pi − Pj)·Nj) Nj] / 8
    return 0.5 * (pi + pj) - (dot(pj - pi, ni) * ni + dot(pi - pj, nj) * nj) / 8.0;
}

Vec3 pn_edge_point(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj, double t) {
    return PNEdge::build(pi, pj, ni, nj, false).position(t);
}

PNEdge PNEdge::build(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj, bool straight) {
    PNEdge e;
    e.p0 = pi;
    e.p1 = pj;
    e.b0 = straight ? (2.0 * pi + pj) / 3.0 : pn_edge_control(pi, pj, ni);
    e.b1 = straight ? (2.0 * pj + pi) / 3.0 : pn_edge_control(pj, pi, nj);
    e.n0 = ni;
    e.n1 = nj;
    e.nm = mid_normal(pi, pj, ni, nj);
    return e;
}

PNTriangle PNTriangle::build(const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& n1, const Vec3& n2,
                             const Vec3& n3) {
    return build(p1, p2, p3, n1, n2, n3, {false, false, false});
}

PNTriangle PNTriangle::build(const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& n1, const Vec3& n2,
                             const Vec3& n3, const std::array<bool, 3>& straight) {
    PNTriangle t;
    t.b300 = p1;
    t.b030 = p2;
    t.b003 = p3;
    // The crease rule (docs/method.md#creases): a straight edge's inner control points sit at 1/3 and 2/3 of it.
    auto control = [](bool flat, const Vec3& pi, const Vec3& pj, const Vec3& ni) {
        return flat ? (2.0 * pi + pj) / 3.0 : pn_edge_control(pi, pj, ni);
    };
    t.b210 = control(straight[0], p1, p2, n1);
    t.b120 = control(straight[0], p2, p1, n2);
    t.b021 = control(straight[1], p2, p3, n2);
    t.b012 = control(straight[1], p3, p2, n3);
    t.b102 = control(straight[2], p3, p1, n3);
    t.b201 = control(straight[2], p1, p3, n1);
    const Vec3 e = (t.b210 + t.b120 + t.b021 + t.b012 + t.b102 + t.b201) / 6.0;
    const Vec3 v = (p1 + p2 + p3) / 3.0;
    t.b111 = e + (e - v) / 2.0;  // docs/method.md#pn-triangles: b111 = E + (E − V)/2
    t.n200 = n1;
    t.n020 = n2;
    t.n002 = n3;
    t.n110 = mid_normal(p1, p2, n1, n2);
    t.n011 = mid_normal(p2, p3, n2, n3);
    t.n101 = mid_normal(p3, p1, n3, n1);
    return t;
}

std::array<SubTriangle, 4> pn_four_way_split(const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& n1,
                                             const Vec3& n2, const Vec3& n3) {
    const Vec3 m12 = pn_edge_midpoint(p1, p2, n1, n2);
    const Vec3 m23 = pn_edge_midpoint(p2, p3, n2, n3);
    const Vec3 m31 = pn_edge_midpoint(p3, p1, n3, n1);
    return {SubTriangle{p1, m12, m31}, SubTriangle{p2, m23, m12}, SubTriangle{p3, m31, m23},
            SubTriangle{m12, m23, m31}};
}

}  // namespace pnsimp
