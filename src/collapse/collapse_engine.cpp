// The edge-collapse engine (SPEC §5). One queue entry per edge, updated in place when its cost
// changes; ties broken on the vertex indices, so the same input always gives the same output.
#include "collapse/collapse_engine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "mesh/creases.h"
#include "mesh/topology.h"
#include "pnsimp/errors.h"
#include "quadric/pn_quadrics.h"
#include "util/parallel_ranges.h"

namespace pnsimp {
namespace {

template <class T>
void erase_value(std::vector<T>& v, const T& x) {
    v.erase(std::remove(v.begin(), v.end(), x), v.end());
}

}  // namespace

CollapseEngine::CollapseEngine(const TriangleMesh& mesh, std::vector<Vec3> normals, std::vector<double> weights,
                               const SimplifyOptions& options, SimplifyStats& stats)
    : opt_(options),
      mix_(resolved_lambda(options)),
      stats_(stats),
      pos_(mesh.positions.begin(), mesh.positions.end()),
      normal_(normals.begin(), normals.end()),
      weight_(weights.begin(), weights.end()),
      cos_max_change_(std::cos(options.max_normal_change_deg * std::numbers::pi / 180.0)),
      cos_max_region_(options.metric == Metric::PN ? 0.25 : 0.0) {
    if (options.metric == Metric::PN && normal_.size() != pos_.size())
        throw Error(ErrorKind::InvalidArgument, "collapse engine: the PN metric needs one normal per vertex");
    build_adjacency(mesh);
    build_quadrics();
}

void CollapseEngine::build_adjacency(const TriangleMesh& mesh) {
    const std::size_t nv = mesh.positions.size();
    tri_.assign(mesh.triangles.begin(), mesh.triangles.end());
    faces_ = tri_.size();
    face_alive_.assign(faces_, 1);
    // Lists sized exactly (not grown by doubling): the adjacency is the engine's largest part.
    {
        const VertexFaces vf = vertex_faces(mesh.triangles, nv, /*skip_degenerate=*/false);
        vertex_faces_.assign(nv, {});
        for (std::size_t v = 0; v < nv; ++v)
            vertex_faces_[v].assign(vf.faces.begin() + vf.begin(v), vf.faces.begin() + vf.end(v));
    }
    vertex_alive_.assign(nv, 0);
    for (std::size_t v = 0; v < nv; ++v) vertex_alive_[v] = !vertex_faces_[v].empty();
    vertices_ = std::size_t(std::count(vertex_alive_.begin(), vertex_alive_.end(), 1));

    // Undirected edges with their face counts; an edge's id is its index in (lo, hi) order.
    const MeshEdges E = mesh_edges(mesh.triangles);
    const auto edges = std::uint32_t(E.num_edges());
    neighbors_.assign(nv, {});
    {
        std::vector<std::uint32_t> count(nv, 0);
        for (std::uint64_t k : E.edges) ++count[MeshEdges::lo(k)], ++count[MeshEdges::hi(k)];
        for (std::size_t v = 0; v < nv; ++v) neighbors_[v].reserve(count[v]);
    }
    {
        const std::vector<char> nm = non_manifold_vertex_flags(mesh);
        locked_.assign(nm.begin(), nm.end());
    }
    boundary_.assign(nv, 0);
    for (std::uint32_t e = 0; e < edges; ++e) {
        const std::uint32_t a = MeshEdges::lo(E.edges[e]), b = MeshEdges::hi(E.edges[e]);
        neighbors_[a].push_back({b, e});
        neighbors_[b].push_back({a, e});
        if (E.edge_uses[e] == 1) boundary_[a] = boundary_[b] = 1;
        if (E.edge_uses[e] > 2) locked_[a] = locked_[b] = 1;
    }
    stats_.locked_vertices = std::size_t(std::count(locked_.begin(), locked_.end(), 1));
    // Creases (docs/method.md#creases): the dihedral rule on the input, then short lines pruned.
    crease_degree_.assign(nv, 0);
    if (opt_.crease_angle_deg > 0) {
        const std::vector<char> dihedral = dihedral_creases(mesh.positions, mesh.triangles, E, opt_.crease_angle_deg);
        crease_edge_.assign(dihedral.begin(), dihedral.end());
        for (std::uint32_t v = 0; v < nv; ++v) update_crease_degree(v);
        prune_short_creases();
        for (std::uint32_t a = 0; a < nv; ++a)
            for (const Neighbor& n : neighbors_[a])
                if (a < n.v && crease_edge_[n.edge]) input_creases_.push_back({a, n.v});
        stats_.crease_edges = input_creases_.size();
    } else {
        crease_edge_.assign(edges, 0);
    }
    edge_quadric_.assign(opt_.metric == Metric::PN ? edges : 0, Quadric{});
    mark_.assign(nv, 0);
    heap_ = IndexedHeap<Entry, EntryAfter>(edges);
    region_normal_.assign(nv, Vec3{});
    for (const Triangle& t : tri_) {
        const Vec3 c = cross(pos_[t[1]] - pos_[t[0]], pos_[t[2]] - pos_[t[0]]);  // 2·area·n
        for (auto v : t) region_normal_[v] += c;
    }
}

std::uint32_t CollapseEngine::edge_id(std::uint32_t a, std::uint32_t b) const {
    for (const Neighbor& n : neighbors_[a])
        if (n.v == b) return n.edge;
    return UINT32_MAX;
}

void CollapseEngine::build_quadrics() {
    vertex_quadric_.assign(pos_.size(), Quadric{});
    const bool pn = opt_.metric == Metric::PN;
    const double boundary_weight = resolved_boundary_weight(opt_);
    // The per-face quadrics are independent (computed on all threads); they are summed in face
    // order, so the result is the serial one bit for bit.
    struct FaceQuadrics {
        std::array<Quadric, 4> K;
        bool used = false;
    };
    parallel_compute_serial_consume<FaceQuadrics>(
        faces_, opt_.threads,
        [&](std::size_t f) {
            FaceQuadrics q;
            const Triangle& t = tri_[f];
            const Vec3 &p0 = pos_[t[0]], &p1 = pos_[t[1]], &p2 = pos_[t[2]];
            if (pn) {
                q.K = pn_subtriangle_quadrics(p0, p1, p2, normal_[t[0]], normal_[t[1]], normal_[t[2]]);
                q.used = true;
            } else {
                // Garland & Heckbert: plane of the face, weighted by its area.
                const double area = 0.5 * norm(cross(p1 - p0, p2 - p0));
                if (area > 0) {
                    q.K[0] = Quadric::triangle(p0, p1, p2, area);
                    q.used = true;
                }
            }
            return q;
        },
        [&](std::size_t f, const FaceQuadrics& q) {
            if (!q.used) return;
            const Triangle& t = tri_[f];
            if (!pn) {
                for (auto v : t) vertex_quadric_[v] += q.K[0];
                return;
            }
            // SPEC §3: Q_v(i) += K(corner sub-triangle at i); Q_m(i,j) += K(A_i) + K(A_j) + K(C).
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)];
                vertex_quadric_[i] += q.K[std::size_t(k)];
                Quadric& e = edge_quadric_[edge_id(i, j)];
                e += q.K[std::size_t(k)];
                e += q.K[std::size_t((k + 1) % 3)];
                e += q.K[3];
            }
        });
    // Boundary-preserving planes (Garland & Heckbert 1997 §6.1): through each open edge,
    // perpendicular to its face. Weighted like a face plane of the edge's squared length (QEM)
    // or like one sub-triangle plane (PN, whose planes are unweighted), times boundary_weight.
    for (std::size_t f = 0; f < faces_; ++f) {
        const Triangle& t = tri_[f];
        const Vec3 fn = normalized(cross(pos_[t[1]] - pos_[t[0]], pos_[t[2]] - pos_[t[0]]));
        if (squared_norm(fn) == 0) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)];
            if (!boundary_[i] || !boundary_[j]) continue;
            int uses = 0;
            for (auto g : vertex_faces_[i]) {
                const Triangle& u = tri_[g];
                if (u[0] == j || u[1] == j || u[2] == j) ++uses;
            }
            if (uses != 1) continue;
            const Vec3 e = pos_[j] - pos_[i];
            const Vec3 n = normalized(cross(e, fn));
            const double w = boundary_weight * (pn ? 1.0 : squared_norm(e));
            const Quadric q = Quadric::plane(n, -dot(n, pos_[i]), w);
            vertex_quadric_[i] += q;
            vertex_quadric_[j] += q;
        }
    }
}

void CollapseEngine::prune_short_creases() {
    // A crease line (a chain of crease edges between ends and corners) of fewer than
    // crease_min_edges input edges is taken for noise of the tessellation, not a feature: a
    // scan's sharp folds, a fillet's badly shaped triangles; one shorter than
    // crease_min_base_edges edges of the base at its target is a feature the base cannot draw.
    // Pruning it can join the lines it met into longer ones, so this repeats until every line
    // left is long enough.
    const std::size_t min_edges = opt_.crease_min_edges;
    // The length a line needs at the target's resolution: crease_min_base_edges edges of a base
    // of equilateral triangles of the input's area at the target face count.
    double min_length = 0;
    {
        // The input's face count as simplify() counts it (degenerate faces included).
        const ResolvedTargets goal = resolved_targets(opt_, faces_ + stats_.degenerate_input_faces);
        const double target = goal.faces ? double(goal.faces) : 2.0 * double(goal.vertices);
        if (target > 0 && opt_.crease_min_base_edges > 0) {
            double area = 0;
            for (const Triangle& t : tri_) area += 0.5 * norm(cross(pos_[t[1]] - pos_[t[0]], pos_[t[2]] - pos_[t[0]]));
            min_length = opt_.crease_min_base_edges * std::sqrt(4 * area / (std::sqrt(3.0) * target));
        }
    }
    if (min_edges < 2 && min_length == 0) return;
    const auto nv = std::uint32_t(pos_.size());
    std::vector<std::uint32_t> chain;
    for (bool changed = true; changed;) {
        changed = false;
        std::vector<char> seen(crease_edge_.size(), 0);
        for (std::uint32_t a = 0; a < nv; ++a)
            for (const Neighbor& n0 : neighbors_[a]) {
                if (!crease_edge_[n0.edge] || seen[n0.edge]) continue;
                // The chain through n0: walk both ways through vertices with two crease edges.
                chain.assign(1, n0.edge);
                seen[n0.edge] = 1;
                double length = norm(pos_[a] - pos_[n0.v]);
                for (auto [prev, cur] : {std::pair{a, n0.v}, std::pair{n0.v, a}}) {
                    while (crease_degree_[cur] == 2) {
                        const Neighbor* next = nullptr;
                        for (const Neighbor& m : neighbors_[cur])
                            if (crease_edge_[m.edge] && m.v != prev) next = &m;
                        if (!next || seen[next->edge]) break;
                        seen[next->edge] = 1;
                        chain.push_back(next->edge);
                        length += norm(pos_[next->v] - pos_[cur]);
                        prev = cur;
                        cur = next->v;
                    }
                }
                if (chain.size() >= min_edges && length >= min_length) continue;
                for (auto e : chain) crease_edge_[e] = 0;
                changed = true;
            }
        if (changed)
            for (std::uint32_t v = 0; v < nv; ++v) update_crease_degree(v);
    }
}

void CollapseEngine::update_crease_degree(std::uint32_t v) {
    unsigned d = 0;
    for (const Neighbor& n : neighbors_[v]) d += crease_edge_[n.edge] ? 1u : 0u;
    crease_degree_[v] = std::uint8_t(std::min(d, 255u));
}

bool CollapseEngine::is_crease(std::uint32_t a, std::uint32_t b) const {
    // No neighbour search on the hot path when creases are off (the default).
    return opt_.crease_angle_deg > 0 && crease_edge_[edge_id(a, b)] != 0;
}

bool CollapseEngine::removable(std::uint32_t v, bool along_crease) const {
    if (locked_[v]) return false;
    const unsigned d = crease_degree_[v];
    // A vertex inside a crease line slides along it; the loose end of a line (d = 1) may retreat
    // along it, at the cost its quadric puts on that, so that a crease that fades out, or an
    // isolated sharp edge of a badly shaped tessellation, does not pin its ends for good; corners
    // (≥ 3 creases) stay.
    return d == 0 || ((d == 1 || d == 2) && along_crease);
}

bool CollapseEngine::pinned(std::uint32_t v) const {
    // PN: boundary vertices stay where they are (its edge-end term would pull them off the line).
    return locked_[v] || crease_degree_[v] > 0 || (opt_.metric == Metric::PN && boundary_[v]);
}

Vec3 CollapseEngine::merged_normal(std::uint32_t a, std::uint32_t b) const {
    // SPEC §3: n = normalize(n1 + n2); near zero, the area-weighted normal of the faces around.
    const Vec3 s = normal_[a] + normal_[b];
    if (plain_merge(s)) return normalized(s);
    Vec3 acc{};
    for (auto v : {a, b})
        for (auto f : vertex_faces_[v]) {
            const Triangle& t = tri_[f];
            acc += cross(pos_[t[1]] - pos_[t[0]], pos_[t[2]] - pos_[t[0]]);
        }
    const Vec3 n = normalized(acc);
    return squared_norm(n) > 0 ? n : normal_[a];
}

Quadric CollapseEngine::midpoint_terms(std::uint32_t a, std::uint32_t b, const Vec3& normal) const {
    // SPEC §3, paper eq. 3: Q_w = Σ_p M_pᵀ Q_m(p) M_p over the edges (a, p) and (b, p), p ≠ a, b.
    Quadric qw;
    for (auto v : {a, b}) {
        const std::uint32_t other = v == a ? b : a;
        for (const Neighbor& n : neighbors_[v])
            if (n.v != other) qw += pn_midpoint_transfer(edge_quadric_[n.edge], pos_[n.v], normal_[n.v], normal);
    }
    return qw;
}

namespace {
constexpr double kNotCached = std::numeric_limits<double>::quiet_NaN();
double trace(const Quadric& q) { return q.a00 + q.a11 + q.a22; }
}  // namespace

// The midpoint cache (#7: reuse of the per-edge terms a collapse did not touch). After collapsing
// (keep, gone), an edge (a, b) with neither end keep nor gone has the same merged normal, and of
// the terms of its Q_w only those of keep and gone (neighbours of a or b) changed: their
// position, normal and edge quadric. So those leave its cached sum before the collapse and
// keep's enters it after; the edges at keep are summed again.
void CollapseEngine::uncache_terms_of(std::uint32_t keep, std::uint32_t gone) {
    ++mark_round_;
    ring_.clear();
    mark_[keep] = mark_[gone] = mark_round_;
    for (auto v : {keep, gone})
        for (const Neighbor& n : neighbors_[v])
            if (mark_[n.v] != mark_round_) {
                mark_[n.v] = mark_round_;
                ring_.push_back(n.v);
            }
    for (auto a : ring_)
        for (const Neighbor& e : neighbors_[a]) {
            if (e.v == keep || e.v == gone) continue;
            Quadric& q = midpoint_cache_[e.edge];
            if (std::isnan(q.c)) continue;
            const double before = trace(q);
            const Vec3 n = merged_normal(a, e.v);  // its plain branch: sums are cached only then
            for (const Neighbor& p : neighbors_[a])
                if (p.v == keep || p.v == gone)
                    q += -1.0 * pn_midpoint_transfer(edge_quadric_[p.edge], pos_[p.v], normal_[p.v], n);
            // The terms are positive semi-definite: a sum that lost nearly all its weight would be
            // mostly rounding now, and is summed again instead.
            if (!(trace(q) > 1e-3 * before)) q.c = kNotCached;
        }
}

void CollapseEngine::cache_terms_of(std::uint32_t keep) {
    for (const Neighbor& e : neighbors_[keep]) midpoint_cache_[e.edge].c = kNotCached;
    for (auto a : ring_) {  // each is a neighbour of keep now
        const Quadric& ak = edge_quadric_[edge_id(a, keep)];
        for (const Neighbor& e : neighbors_[a]) {
            if (e.v == keep) continue;
            Quadric& q = midpoint_cache_[e.edge];
            if (!std::isnan(q.c)) q += pn_midpoint_transfer(ak, pos_[keep], normal_[keep], merged_normal(a, e.v));
        }
    }
}

CollapseEngine::CacheCheck CollapseEngine::check_midpoint_cache() const {
    CacheCheck r;
    if (midpoint_cache_.empty()) return r;
    for (std::uint32_t a = 0; a < neighbors_.size(); ++a)
        for (const Neighbor& e : neighbors_[a]) {
            const Quadric& c = midpoint_cache_[e.edge];
            if (a > e.v || std::isnan(c.c)) continue;
            ++r.cached;
            const Quadric s = midpoint_terms(a, e.v, merged_normal(a, e.v));
            const double d[10] = {c.a00 - s.a00, c.a01 - s.a01, c.a02 - s.a02, c.a11 - s.a11, c.a12 - s.a12,
                                  c.a22 - s.a22, c.b0 - s.b0,   c.b1 - s.b1,   c.b2 - s.b2,   c.c - s.c};
            double worst = 0;
            for (double x : d) worst = std::max(worst, std::abs(x));
            r.max_relative_error = std::max(r.max_relative_error, worst / std::max(trace(s), 1e-300));
        }
    return r;
}

Quadric CollapseEngine::collapse_quadric(std::uint32_t a, std::uint32_t b, const Vec3& normal, std::uint32_t edge) const {
    if (opt_.metric == Metric::QEM) return vertex_quadric_[a] + vertex_quadric_[b];
    // SPEC §3, paper eq. 1–5: Q = λ1 Q_v + λ2 Q_w + λ3 Q_e, with
    // Q_w = Σ_p M_pᵀ Q_old(p) M_p, summed edge by edge (M_p is linear in Q_old).
    const auto& L = mix_.lambda;
    const bool cache = edge != UINT32_MAX && !midpoint_cache_.empty();
    Quadric qw;
    if (cache && !std::isnan(midpoint_cache_[edge].c)) {
        qw = midpoint_cache_[edge];
    } else {
        qw = midpoint_terms(a, b, normal);
        // Cached only with the plain merged normal: the fallback's depends on the faces around.
        if (cache && plain_merge(normal_[a] + normal_[b])) midpoint_cache_[edge] = qw;
    }
    if (mix_.normalized) {
        // Each term over the trace of its 3×3 part — for Q_v the weighted number of its planes,
        // for Q_w that of the planes as transferred by M_p, 6 for Q_e's two end points — so each
        // is a mean squared distance per constrained direction and the mix no longer drifts with
        // how many planes a term holds (SPEC §7: Q_e dominates early, the plane terms later, at a
        // pace set by the input's density).
        const Quadric qv = vertex_quadric_[a] + vertex_quadric_[b];
        const double tv = qv.a00 + qv.a11 + qv.a22, tw = qw.a00 + qw.a11 + qw.a22;
        Quadric q = (L[2] / 6.0) * pn_edge_end_quadric(pos_[a], pos_[b]);
        if (tv > 0) q += (L[0] / tv) * qv;
        if (tw > 0) q += (L[1] / tw) * qw;
        return q;
    }
    Quadric q = L[0] * (vertex_quadric_[a] + vertex_quadric_[b]);
    q += L[1] * qw;
    q += L[2] * pn_edge_end_quadric(pos_[a], pos_[b]);
    return q;
}

double CollapseEngine::cost_at(std::uint32_t a, std::uint32_t b, const Vec3& position) const {
    const Vec3 n = opt_.metric == Metric::PN ? merged_normal(a, b) : Vec3{};
    return collapse_quadric(a, b, n).evaluate(position);
}

CollapseEngine::Candidate CollapseEngine::evaluate(std::uint32_t a, std::uint32_t b, std::uint32_t edge) const {
    Candidate c;
    c.normal = opt_.metric == Metric::PN ? merged_normal(a, b) : normal_.empty() ? Vec3{} : normal_[a];
    const Quadric q = collapse_quadric(a, b, c.normal, edge);
    const bool crease = is_crease(a, b);
    const bool ra = removable(a, crease), rb = removable(b, crease);
    if (!ra && !rb) {  // vetoed in check(); a cost is still needed for the queue
        c.position = pos_[a];
    } else if (ra && rb && !pinned(a) && !pinned(b)) {
        c.position = minimize_quadric(q, 0.5 * (pos_[a] + pos_[b]));
    } else {
        // Half-edge collapse onto a pinned end: the one that must stay, or the cheaper one.
        const bool a_ok = rb && (pinned(a) || !ra);  // a may stay
        const bool b_ok = ra && (pinned(b) || !rb);
        c.keep_a = a_ok && (!b_ok || q.evaluate(pos_[a]) <= q.evaluate(pos_[b]));
        c.position = c.keep_a ? pos_[a] : pos_[b];
    }
    c.cost = std::max(0.0, q.evaluate(c.position));
    if (!weight_.empty()) c.cost *= weight_[a] + weight_[b];  // SPEC §4
    return c;
}

CollapseEngine::Veto CollapseEngine::check(std::uint32_t a, std::uint32_t b, const Candidate& c) const {
    {
        const bool crease = is_crease(a, b);
        if (!removable(a, crease) && !removable(b, crease)) return Veto::Locked;
    }
    // Faces on the edge and their opposite vertices.
    std::uint32_t opposite[2];
    int shared = 0;
    for (auto f : vertex_faces_[a]) {
        const Triangle& t = tri_[f];
        if (t[0] != b && t[1] != b && t[2] != b) continue;
        if (shared == 2) return Veto::Link;  // non-manifold edge
        for (auto v : t)
            if (v != a && v != b) opposite[shared] = v;
        ++shared;
    }
    if (shared == 0) return Veto::Link;
    if (shared == 2 && boundary_[a] && boundary_[b]) return Veto::Boundary;  // would pinch
    // Link condition: the common neighbours of a and b are exactly the opposite vertices.
    int common = 0;
    for (const Neighbor& na : neighbors_[a]) {
        if (na.v == b) continue;
        for (const Neighbor& nb : neighbors_[b])
            if (nb.v == na.v) {
                if (na.v != opposite[0] && (shared < 2 || na.v != opposite[1])) return Veto::Link;
                ++common;
            }
    }
    if (common != shared) return Veto::Link;
    const std::size_t degree = neighbors_[a].size() + neighbors_[b].size() - 2 - std::size_t(common);
    const bool on_boundary = boundary_[a] || boundary_[b];
    if (degree < (on_boundary ? 2u : 3u)) return Veto::Link;
    // Normal change of every surviving face around the new vertex.
    for (auto v : {a, b})
        for (auto f : vertex_faces_[v]) {
            const Triangle& t = tri_[f];
            int ends = 0;
            for (auto w : t) ends += (w == a || w == b);
            if (ends == 2) continue;  // removed by the collapse
            Vec3 p[3];
            for (int k = 0; k < 3; ++k) p[k] = (t[std::size_t(k)] == v) ? c.position : pos_[t[std::size_t(k)]];
            const Vec3 before = cross(pos_[t[1]] - pos_[t[0]], pos_[t[2]] - pos_[t[0]]);
            const Vec3 after = cross(p[1] - p[0], p[2] - p[0]);
            const double la = norm(after);
            const double scale = squared_norm(p[1] - p[0]) + squared_norm(p[2] - p[0]) + squared_norm(p[2] - p[1]);
            if (!(la > 1e-10 * scale)) return Veto::Flip;  // sliver or zero area
            const double lb = norm(before);
            if (lb > 0 && dot(before, after) < cos_max_change_ * la * lb) return Veto::Flip;
            // Against the input: the face must face the same side as the input surface its three
            // vertices stand for, or repeated small turns could flip it in the end. QEM asks only
            // that (within 90°): at a CAD part's thin walls and corners the region normals average
            // perpendicular faces, and a tighter cone refused exact collapses there until none was
            // left. PN keeps a 75° cone: its patches bend by the angle between face and vertex
            // normals, which the placement takes from that region.
            Vec3 ref{};
            for (auto w : t) ref += (w == a || w == b) ? region_normal_[a] + region_normal_[b] : region_normal_[w];
            if (dot(ref, after) <= cos_max_region_ * norm(ref) * la) return Veto::Flip;
            // PN: the vertex normal must stay on the outer side of its faces, or the patch folds.
            if (opt_.metric == Metric::PN && dot(c.normal, after) <= 0) return Veto::Flip;
        }
    return Veto::None;
}

void CollapseEngine::collapse(std::uint32_t keep, std::uint32_t gone, const Candidate& c) {
    // Faces on the edge disappear (collected first: erasing edits keep's own list). The scratch
    // list is a member so that a collapse allocates nothing once it has grown.
    if (!midpoint_cache_.empty()) uncache_terms_of(keep, gone);
    dying_.clear();
    for (auto f : vertex_faces_[keep]) {
        const Triangle& t = tri_[f];
        if (t[0] == gone || t[1] == gone || t[2] == gone) dying_.push_back(f);
    }
    for (auto f : dying_) {
        face_alive_[f] = 0;
        --faces_;
        for (auto v : tri_[f]) erase_value(vertex_faces_[v], f);
    }
    // The rest of gone's faces move to keep.
    for (auto f : vertex_faces_[gone]) {
        for (auto& v : tri_[f])
            if (v == gone) v = keep;
        vertex_faces_[keep].push_back(f);
    }
    std::vector<std::uint32_t>().swap(vertex_faces_[gone]);  // freed: the lists that grow reuse it
    // Edges: (gone, p) becomes (keep, p); where (keep, p) exists, its quadric absorbs it.
    // The edge (keep, gone) itself left the queue when run() popped it.
    auto& nk = neighbors_[keep];
    nk.erase(std::remove_if(nk.begin(), nk.end(), [&](const Neighbor& n) { return n.v == gone; }), nk.end());
    for (const Neighbor& ng : neighbors_[gone]) {
        if (ng.v == keep) continue;
        auto& np = neighbors_[ng.v];
        np.erase(std::remove_if(np.begin(), np.end(), [&](const Neighbor& n) { return n.v == gone; }), np.end());
        const std::uint32_t existing = edge_id(keep, ng.v);
        if (existing != UINT32_MAX) {
            heap_.erase(ng.edge);  // merged into `existing`
            if (!edge_quadric_.empty()) edge_quadric_[existing] += edge_quadric_[ng.edge];  // SPEC §3, after the collapse
            crease_edge_[existing] = crease_edge_[existing] || crease_edge_[ng.edge];
        } else {
            nk.push_back({ng.v, ng.edge});
            np.push_back({keep, ng.edge});
        }
    }
    std::vector<Neighbor>().swap(neighbors_[gone]);
    vertex_alive_[gone] = 0;
    --vertices_;
    vertex_quadric_[keep] += vertex_quadric_[gone];
    region_normal_[keep] += region_normal_[gone];
    pos_[keep] = c.position;
    if (!normal_.empty()) normal_[keep] = c.normal;
    if (!weight_.empty()) {
        double& w = weight_[keep];
        const double g = weight_[gone];
        switch (opt_.inheritance) {
            case WeightInheritance::Max: w = std::max(w, g); break;
            case WeightInheritance::Sum: w = w + g; break;
            case WeightInheritance::Mean: w = 0.5 * (w + g); break;
        }
    }
    boundary_[keep] = boundary_[keep] || boundary_[gone];
    if (!midpoint_cache_.empty()) cache_terms_of(keep);
    if (opt_.crease_angle_deg > 0) {
        update_crease_degree(keep);
        for (const Neighbor& n : neighbors_[keep]) update_crease_degree(n.v);
    }
}

void CollapseEngine::push_edges_of(const std::vector<std::uint32_t>& vs) {
    ++mark_round_;
    for (auto v : vs) mark_[v] = mark_round_;
    // The costs first, then the queue updates in the same order: a queue entry is a cache miss
    // on a large mesh, so each is fetched while the costs after it are computed.
    pushes_.clear();
    for (auto v : vs)
        for (const Neighbor& n : neighbors_[v]) {
            if (mark_[n.v] == mark_round_ && n.v < v) continue;  // pushed from the other end
            heap_.prefetch_position(n.edge);
            pushes_.push_back({{0.0, std::min(v, n.v), std::max(v, n.v)}, n.edge});
        }
    for (std::size_t i = 0; i < pushes_.size(); ++i) {
        if (i + 1 < pushes_.size()) heap_.prefetch_entry(pushes_[i + 1].key);
        Entry& e = pushes_[i].e;
        e.cost = evaluate(e.a, e.b, pushes_[i].key).cost;
    }
    for (const auto& p : pushes_) heap_.set(p.key, p.e);
}

void CollapseEngine::run(std::size_t face_target, std::size_t vertex_target) {
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    if (opt_.metric == Metric::PN && cache_midpoint_terms_) {
        Quadric none;
        none.c = kNotCached;
        midpoint_cache_.assign(edge_quadric_.size(), none);
    }
    // Initial costs, in parallel (each edge independent), then one heap.
    std::vector<IndexedHeap<Entry, EntryAfter>::Node> items;
    items.reserve(heap_.keys());
    for (std::uint32_t a = 0; a < neighbors_.size(); ++a)
        for (const Neighbor& n : neighbors_[a])
            if (a < n.v) items.push_back({{0.0, a, n.v}, n.edge});
    parallel_ranges(items.size(), opt_.threads, 1024, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) items[i].e.cost = evaluate(items[i].e.a, items[i].e.b, items[i].key).cost;
    });
    heap_.assign(std::move(items));
    stats_.time_queue = std::chrono::duration<double>(Clock::now() - t0).count();

    t0 = Clock::now();
    const std::size_t start_faces = faces_;
    const std::size_t total = start_faces > face_target ? start_faces - face_target : 1;
    std::size_t next_report = 0;
    std::vector<std::uint32_t> touched;
    stats_.stop = StopReason::NoLegalCollapse;
    while (true) {
        if (faces_ <= face_target || vertices_ <= vertex_target) {
            stats_.stop = StopReason::Target;
            break;
        }
        if (heap_.empty()) break;
        // The cheapest edge leaves the queue; if vetoed, it returns only when a collapse next
        // to it changes its cost.
        const auto [edge, e] = heap_.pop();
        const Candidate c = evaluate(e.a, e.b, edge);
        switch (check(e.a, e.b, c)) {
            case Veto::None: break;
            case Veto::Link: ++stats_.rejected_link; continue;
            case Veto::Boundary: ++stats_.rejected_boundary; continue;
            case Veto::Flip: ++stats_.rejected_flip; continue;
            case Veto::Locked: ++stats_.rejected_locked; continue;
        }
        std::uint32_t keep = e.a, gone = e.b;
        if (!c.keep_a) std::swap(keep, gone);
        collapse(keep, gone, c);
        if (record_log_) log_.push_back({keep, gone, c.position, c.normal});
        ++stats_.collapses;
        stats_.max_cost = std::max(stats_.max_cost, c.cost);
        // Costs that changed: QEM, the edges at the new vertex; PN, also every edge of its
        // neighbours (their midpoint terms and normals involve the new vertex).
        touched.assign(1, keep);
        if (opt_.metric == Metric::PN)
            for (const Neighbor& n : neighbors_[keep]) touched.push_back(n.v);
        push_edges_of(touched);
        if (opt_.progress) {
            const std::size_t done = start_faces - faces_;
            if (done >= next_report) {
                next_report = done + std::max<std::size_t>(1, total / 100);
                if (!opt_.progress(std::min(1.0, double(done) / double(total))))
                    throw Error(ErrorKind::Cancelled, "simplification cancelled");
            }
        }
    }
    stats_.time_collapse = std::chrono::duration<double>(Clock::now() - t0).count();
}

TriangleMesh CollapseEngine::replay(const TriangleMesh& start, const std::vector<Record>& log, std::size_t k,
                                   const std::vector<EdgePair>* creases, std::vector<EdgePair>* creases_out) {
    const std::size_t nv = start.num_vertices();
    std::vector<Vec3> pos = start.positions, nrm = start.normals;
    std::vector<std::uint32_t> into(nv);
    for (std::uint32_t v = 0; v < nv; ++v) into[v] = v;
    for (std::size_t i = 0; i < k && i < log.size(); ++i) {
        const Record& r = log[i];
        into[r.gone] = r.keep;
        pos[r.keep] = r.position;
        if (!nrm.empty()) nrm[r.keep] = r.normal;
    }
    auto root = [&](std::uint32_t v) {
        std::uint32_t r = v;
        while (into[r] != r) r = into[r];
        while (into[v] != r) v = std::exchange(into[v], r);
        return r;
    };
    std::vector<char> used(nv, 0);
    for (const Triangle& t : start.triangles)
        for (auto v : t) used[v] = 1;
    TriangleMesh out;
    std::vector<std::uint32_t> remap(nv, UINT32_MAX);
    for (std::uint32_t v = 0; v < nv; ++v)
        if (used[v] && root(v) == v) {
            remap[v] = std::uint32_t(out.positions.size());
            out.positions.push_back(pos[v]);
            if (!nrm.empty()) out.normals.push_back(nrm[v]);
        }
    for (const Triangle& t : start.triangles) {
        const Triangle m = {root(t[0]), root(t[1]), root(t[2])};
        if (m[0] != m[1] && m[1] != m[2] && m[0] != m[2]) out.triangles.push_back({remap[m[0]], remap[m[1]], remap[m[2]]});
    }
    if (creases && creases_out) {
        // A crease collapses only along itself (removable()), so the input's crease edges whose
        // ends did not merge are exactly the crease edges the engine had at step k.
        creases_out->clear();
        for (const EdgePair& e : *creases) {
            const std::uint32_t a = root(e[0]), b = root(e[1]);
            if (a != b && remap[a] != UINT32_MAX && remap[b] != UINT32_MAX) creases_out->push_back({remap[a], remap[b]});
        }
    }
    return out;
}

std::vector<CollapseEngine::EdgePair> CollapseEngine::extract_creases() const {
    std::vector<EdgePair> out;
    if (opt_.crease_angle_deg <= 0) return out;
    std::vector<std::uint32_t> remap(pos_.size(), UINT32_MAX);
    std::uint32_t next = 0;
    for (std::size_t v = 0; v < pos_.size(); ++v)
        if (vertex_alive_[v]) remap[v] = next++;
    for (std::uint32_t a = 0; a < pos_.size(); ++a)
        if (vertex_alive_[a])
            for (const Neighbor& n : neighbors_[a])
                if (a < n.v && crease_edge_[n.edge]) out.push_back({remap[a], remap[n.v]});
    return out;
}

TriangleMesh CollapseEngine::extract() const {
    TriangleMesh out;
    std::vector<std::uint32_t> remap(pos_.size(), UINT32_MAX);
    for (std::size_t v = 0; v < pos_.size(); ++v)
        if (vertex_alive_[v]) {
            remap[v] = std::uint32_t(out.positions.size());
            out.positions.push_back(pos_[v]);
            if (!normal_.empty()) out.normals.push_back(normal_[v]);
        }
    for (std::size_t f = 0; f < tri_.size(); ++f)
        if (face_alive_[f]) out.triangles.push_back({remap[tri_[f][0]], remap[tri_[f][1]], remap[tri_[f][2]]});
    return out;
}

}  // namespace pnsimp
