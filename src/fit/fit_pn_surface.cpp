// Least-squares fit of the PN surface of a base mesh to the original (beyond the paper, docs/method.md#the-fit):
// Levenberg–Marquardt on point-to-plane residuals n_q·(b(a) − q) of grid points b(a) of the
// patches to their closest points q on the original (n_q: the original's face normal there),
// footpoints re-projected after every accepted step; and, the other direction of the distance,
// points of the original pulled toward their closest points on the tessellated PN surface, so
// that what the surface misses (a tip, a rim) is seen too (Hoppe et al. 1993 fit a mesh to
// points of the surface it approximates this way). Unknowns: two tangent-plane angles per free
// normal, three coordinates per free position; the normal equations are block-sparse (a face
// couples its three corners) and solved by CHOLMOD's supernodal Cholesky factorization
// (fit/sparse_cholesky.h).
#include <Eigen/Sparse>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <tuple>

#include "fit/pn_jacobian.h"
#include "fit/sparse_cholesky.h"
#include "fit/surface_check.h"
#include "mesh/topology.h"
#include "pnsimp/errors.h"
#include "fit/fit_pn_surface.h"
#include "pnsimp/pn_surface.h"
#include "tessellation/patch_grid.h"
#include "tessellation/pn_layout.h"
#include "util/huge_page_allocator.h"
#include "util/parallel_ranges.h"
#include "util/progress_check.h"

namespace pnsimp {
namespace {

constexpr int kMaxLocal = 15;  // 3 corners × (2 normal + 3 position) unknowns
const double kCosMaxTurn = std::cos(45.0 * 3.14159265358979323846 / 180.0);
// A face must stay within 75° of the input surface its samples project onto (or no further from
// it than where the fit found it), the engine's rule for collapses.
const double kCosMaxFromInput = std::cos(75.0 * 3.14159265358979323846 / 180.0);
// Levenberg–Marquardt damping after a rejected step (Marquardt's scaling: μ times JᵀJ's diagonal).
// Accepted steps shrink μ towards 1e-7, so ×10 alone retried nearly the same undamped step up to
// three times; a rejection jumps to at least μ = 1 (each unknown's step about half Gauss–Newton's).
constexpr double kMuAfterRejection = 1.0;

void tangent_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
    const Vec3 a = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    t1 = normalized(cross(n, a));
    t2 = cross(n, t1);
}

Vec3 face_normal(const TriangleMesh& m, const Triangle& t) {
    const auto& P = m.positions;
    return cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]);
}

class Fitter {
public:
    Fitter(TriangleMesh& base, const TriangleMesh& original, const SurfaceIndex& index, const FitOptions& o)
        : base_(base), original_(original), index_(index), o_(o), diagonal_(bounding_box(original.positions).diagonal()) {
        const std::size_t M = std::size_t(o.sample_factor);
        for (std::size_t j = 0; j <= M; ++j)
            for (std::size_t i = 0; i + j <= M; ++i) {
                const bool corner = (i == 0 && j == 0) || i == M || j == M;
                if (corner && !o.positions) continue;  // a corner does not depend on the normals
                const double u = double(i) / double(M), v = double(j) / double(M);
                grid_.push_back({1 - u - v, u, v});
            }
        const std::size_t nv = base.num_vertices();
        faces_of_ = vertex_faces(base.triangles, nv, /*skip_degenerate=*/true);
        // Boundary vertices: an edge used once.
        enumerate_edges(base.triangles, layout_);  // connectivity is fixed: edges once, relayout() refreshes the rest
        mark_boundary(layout_);
        if (o.positions && o.crease_positions) group_copies();
        // The normal prior: k_v |n_v − n0_v|², n0 the starting normal, k_v = β A_v ℓ_v² (A_v a
        // third of the area around v, ℓ_v² the mean squared length of its faces' sides).
        anchor_ = base.normals;
        start_normal_.resize(base.num_faces());
        for (std::size_t f = 0; f < base.num_faces(); ++f) start_normal_[f] = normalized(face_normal(base, base.triangles[f]));
        prior_.assign(nv, 0.0);
        std::vector<double> len2(nv, 0.0);
        std::vector<int> count(nv, 0);
        for (const Triangle& t : base.triangles) {
            if (is_degenerate(t)) continue;
            const double third = norm(face_normal(base, t)) / 6;
            for (std::size_t k = 0; k < 3; ++k) {
                const double l2 = squared_norm(base.positions[t[(k + 1) % 3]] - base.positions[t[k]]);
                for (std::size_t c : {k, (k + 1) % 3}) len2[t[c]] += l2, ++count[t[c]];
                prior_[t[k]] += third;
            }
        }
        for (std::size_t v = 0; v < nv; ++v)
            if (count[v]) prior_[v] *= o.normal_prior * len2[v] / count[v];
        choose_reverse_samples();
        const std::size_t R = std::size_t(std::min(o.check_factor, 8));  // the check's factor, bounded
        for (std::size_t j = 0; j <= R; ++j)  // in grid_point order
            for (std::size_t i = 0; i + j <= R; ++i)
                tess_param_.push_back({1 - double(i + j) / double(R), double(i) / double(R), double(j) / double(R)});
        tess_tri_ = grid_triangles(R);
    }

    FitReport run() {
        FitReport rep;
        relayout();
        if (o_.tail_weight > 0) {
            start_area_.resize(layout_.faces.size());
            for (std::size_t i = 0; i < start_area_.size(); ++i) start_area_[i] = face_area(i);
        }
        assign_unknowns(rep);
        if (unknowns_ == 0) return rep;
        double energy = evaluate();
        set_input_normals();
        if (o_.tail_weight > 0) {
            weigh_the_tail();
            energy = evaluate();
        }
        double mu = 1e-3;
        for (int it = 0; it < o_.iterations; ++it) {
            checkpoint();
            ++rep.steps;
            const TriangleMesh saved = base_;
            if (!step(mu, rep)) break;
            relayout();  // corner normals (and, with positions, creases) follow the update
            const double trial = evaluate();
            if (trial < energy) {
                ++rep.steps_accepted;
                const bool converged = energy - trial < 1e-4 * energy;
                energy = trial;
                mu = std::max(mu / 4, 1e-7);
                if (converged) break;
            } else {
                base_ = saved;
                relayout();
                evaluate();  // footpoints of the restored state
                mu = std::max(mu * 10, kMuAfterRejection);
            }
        }
        return rep;
    }

private:
    // A step takes seconds on a large base: its parallel loops run in slabs of kSlab faces (16×
    // that of points) and see a cancel between them.
    static constexpr std::size_t kSlab = 4096;
    void checkpoint() const { report_progress(o_.check.progress, 1.0, "fit"); }

    void relayout() { refresh_layout(base_, o_.crease_angle_deg, layout_); }

    // FitOptions::crease_positions: copies of one point (a crease split into sectors) move as
    // one, and are on the boundary only where the surface welded at them is. group_[v]: the
    // lowest-numbered vertex at v's position; its members are listed per group.
    void group_copies() {
        const std::size_t nv = base_.num_vertices();
        const auto& P = base_.positions;
        std::vector<std::uint32_t> order(nv);
        for (std::size_t v = 0; v < nv; ++v) order[v] = std::uint32_t(v);
        std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            const Vec3 &p = P[a], &q = P[b];
            return std::make_tuple(p.x, p.y, p.z, a) < std::make_tuple(q.x, q.y, q.z, b);
        });
        group_.assign(nv, 0);
        for (std::size_t k = 0; k < nv; ++k)
            group_[order[k]] = k > 0 && P[order[k]] == P[order[k - 1]] ? group_[order[k - 1]] : order[k];
        group_start_.assign(nv + 1, 0);
        for (std::size_t v = 0; v < nv; ++v) ++group_start_[group_[v] + 1];
        for (std::size_t v = 0; v < nv; ++v) group_start_[v + 1] += group_start_[v];
        group_members_.resize(nv);
        std::vector<std::size_t> fill(group_start_.begin(), group_start_.end() - 1);
        for (std::size_t v = 0; v < nv; ++v) group_members_[fill[group_[v]]++] = std::uint32_t(v);
        // The welded surface's boundary: the same rule on its faces, each copy named by its group.
        TriangleMesh welded;
        welded.triangles = base_.triangles;
        for (Triangle& t : welded.triangles)
            for (auto& v : t) v = group_[v];
        PNLayout edges;
        enumerate_edges(welded.triangles, edges);
        mark_boundary(edges);
        for (std::size_t v = 0; v < nv; ++v) boundary_[v] = boundary_[group_[v]];
    }

    // Boundary vertices: on an edge used other than twice.
    void mark_boundary(const PNLayout& L) {
        boundary_.assign(base_.num_vertices(), 0);
        for (std::size_t e = 0; e < L.edge_uses.size(); ++e)
            if (L.edge_uses[e] != 2) boundary_[L.edges[e] >> 32] = boundary_[std::uint32_t(L.edges[e])] = 1;
    }

    // Per base face, the mean of the input's face normals at its samples' footpoints, and how far
    // the face may lean from it (see kCosMaxFromInput).
    void set_input_normals() {
        const std::size_t S = grid_.size();
        input_normal_.assign(base_.num_faces(), Vec3{});
        min_cos_input_.assign(base_.num_faces(), -2.0);
        for (std::size_t i = 0; i < layout_.faces.size(); ++i) {
            Vec3 acc{};
            for (std::size_t s = 0; s < S; ++s) acc += foot_normal_[i * S + s];
            const std::uint32_t f = layout_.faces[i];
            input_normal_[f] = normalized(acc);
            if (squared_norm(input_normal_[f]) > 0)
                min_cos_input_[f] = std::min(kCosMaxFromInput, dot(start_normal_[f], input_normal_[f]));
        }
    }

    void assign_unknowns(FitReport& rep) {
        const std::size_t nv = base_.num_vertices();
        normal_col_.assign(nv, -1);
        position_col_.assign(nv, -1);
        std::vector<char> used(nv, 0);
        for (auto f : layout_.faces)
            for (auto v : base_.triangles[f]) used[v] = 1;
        // crease_positions: crease edges per point (a split crease's two edges counted once).
        std::vector<int> crease_edges(group_.empty() ? 0 : nv, 0);
        if (!group_.empty())
            for (std::size_t e = 0; e < layout_.edges.size(); ++e)
                if (layout_.crease[e] && (layout_.twin[e] == UINT32_MAX || e < layout_.twin[e])) {
                    ++crease_edges[group_[layout_.edges[e] >> 32]];
                    ++crease_edges[group_[std::uint32_t(layout_.edges[e])]];
                }
        int col = 0;
        for (std::size_t v = 0; v < nv; ++v) {
            if (!used[v]) continue;
            const bool crease = layout_.on_crease[v];
            if (!crease) {
                normal_col_[v] = col;
                col += 2;
                ++rep.free_normals;
            }
            if (!o_.positions || boundary_[v] || (o_.held && o_.held->holds(base_.positions[v]))) continue;
            if (group_.empty()) {  // crease vertices and copies stay
                if (crease) continue;
                position_col_[v] = col;
                col += 3;
                ++rep.free_positions;
                continue;
            }
            const std::uint32_t g = group_[v];
            if (crease_edges[g] != 0 && crease_edges[g] != 2) continue;  // a corner or a loose end
            if (position_col_[g] < 0) {  // the group's first member (g itself, unless unused)
                position_col_[g] = col;
                col += 3;
                ++rep.free_positions;
            }
            position_col_[v] = position_col_[g];
        }
        unknowns_ = col;
    }

    PNTriangle patch(std::size_t i) const {
        const Triangle& t = base_.triangles[layout_.faces[i]];
        const Vec3* cn = &layout_.corner_normal[3 * i];
        const auto& P = base_.positions;
        return PNTriangle::build(P[t[0]], P[t[1]], P[t[2]], cn[0], cn[1], cn[2], layout_.straight(i));
    }

    // The area that weighs a face's grid points. With the tail, the face's area at the start of
    // the run: the steps do not model how a face's area changes, and at the heavily weighted
    // worst points that change can outweigh the distances, so that every step raises the energy
    // (docs/method.md#the-hausdorff-pass).
    double weight_area(std::size_t i) const { return start_area_.empty() ? face_area(i) : start_area_[i]; }

    double face_area(std::size_t i) const { return 0.5 * norm(face_normal(base_, base_.triangles[layout_.faces[i]])); }

    // The direction in which the distance to the original grows at p: along p − foot, turned to
    // the side of the footpoint's face (its normal when the footpoint is inside the face; on an
    // edge or corner of the original, where faces tie, it does not depend on which face the
    // search named). The face's normal when p is on the surface.
    Vec3 foot_normal(const Vec3& p, const SurfaceIndex::Hit& h) const {
        const Vec3 n = normalized(face_normal(original_, original_.triangles[h.face]));
        const Vec3 d = p - h.point;
        if (!(h.distance > 1e-9 * diagonal_)) return n;
        const Vec3 u = d / h.distance;
        return dot(u, n) < 0 ? -u : u;
    }

    // Footpoints of every grid point and the area-weighted sum of squared distances.
    double evaluate() {
        const std::size_t nf = layout_.faces.size(), S = grid_.size();
        // Each grid point is searched near its footpoint of the last evaluation (the surface moved
        // little since), the first time near the footpoint of the grid point before it.
        const bool warm = foot_.size() == nf * S;
        foot_.resize(nf * S);
        foot_normal_.resize(nf * S);
        if (!tail_.empty()) forward_distance_.resize(nf * S);
        std::vector<double> face_energy(nf, 0.0);
        parallel_ranges_in_slabs(nf, o_.threads, 64, kSlab, [&] { checkpoint(); }, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const PNTriangle pn = patch(i);
                const double w = weight_area(i) / double(S);
                double sum = 0;
                for (std::size_t s = 0; s < S; ++s) {
                    const Vec3 p = pn.position(grid_[s][1], grid_[s][2]);
                    const std::size_t k = i * S + s;
                    const SurfaceIndex::Hit h = warm    ? index_.closest(p, foot_[k])
                                                : s > 0 ? index_.closest(p, foot_[k - 1])
                                                        : index_.closest(p);
                    foot_[k] = h.point;
                    foot_normal_[k] = foot_normal(p, h);
                    sum += w * forward_weight(k) * h.distance * h.distance;
                    if (!tail_.empty()) forward_distance_[k] = h.distance;
                }
                face_energy[i] = sum;
            }
        });
        double total = 0;
        for (double x : face_energy) total += x;  // in face order: independent of the thread count
        total += evaluate_reverse();
        for (std::size_t v = 0; v < base_.num_vertices(); ++v)
            if (normal_col_[v] >= 0) total += prior_[v] * squared_norm(base_.normals[v] - anchor_[v]);
        return total;
    }

    // One damped Gauss–Newton step from the current footpoints. Returns false if the system
    // could not be solved.
    bool step(double mu, FitReport& rep) {
        const std::size_t nf = layout_.faces.size(), S = grid_.size(), nv = base_.num_vertices();
        std::vector<Vec3> t1(nv), t2(nv);
        for (std::size_t v = 0; v < nv; ++v)
            if (normal_col_[v] >= 0) tangent_basis(base_.normals[v], t1[v], t2[v]);
        // Per face: its local unknowns' global columns and the dense block JᵀJ, Jᵀr.
        struct Block {
            int n = 0;
            std::array<int, kMaxLocal> col{};
            std::array<double, kMaxLocal * kMaxLocal> H{};
            std::array<double, kMaxLocal> g{};
        };
        // Blocks are computed on all threads a chunk at a time and summed in face order (the
        // result does not depend on the thread count); only the upper triangle is kept.
        std::vector<Eigen::Triplet<double>>& trip = triplets_;
        trip.clear();
        if (trip.capacity() == 0) {  // the first step: room for every face's upper triangle and the prior
            std::size_t bound = 2 * nv;
            for (std::size_t i = 0; i < nf; ++i) {
                std::size_t n = 0;
                for (std::uint32_t v : base_.triangles[layout_.faces[i]])
                    n += (normal_col_[v] >= 0 ? 2 : 0) + (position_col_[v] >= 0 ? 3 : 0);
                bound += n * (n + 1) / 2;
            }
            reserve_on_huge_pages(trip, bound);
        }
        Eigen::VectorXd g = Eigen::VectorXd::Zero(unknowns_);
        parallel_compute_serial_consume<Block>(
            nf, o_.threads,
            [&](std::size_t i) {
                Block B;
                const Triangle& t = base_.triangles[layout_.faces[i]];
                std::array<int, 3> nofs{-1, -1, -1}, pofs{-1, -1, -1};
                for (std::size_t k = 0; k < 3; ++k) {
                    if (normal_col_[t[k]] >= 0) {
                        nofs[k] = B.n;
                        B.col[std::size_t(B.n++)] = normal_col_[t[k]];
                        B.col[std::size_t(B.n++)] = normal_col_[t[k]] + 1;
                    }
                    if (position_col_[t[k]] >= 0) {
                        pofs[k] = B.n;
                        for (int c = 0; c < 3; ++c) B.col[std::size_t(B.n++)] = position_col_[t[k]] + c;
                    }
                }
                if (B.n == 0) return B;
                const PNTriangle pn = patch(i);
                const std::array<Vec3, 3> P = {base_.positions[t[0]], base_.positions[t[1]], base_.positions[t[2]]};
                const std::array<Vec3, 3> N = {layout_.corner_normal[3 * i], layout_.corner_normal[3 * i + 1],
                                               layout_.corner_normal[3 * i + 2]};
                const std::array<bool, 3> straight = layout_.straight(i);
                const double w = weight_area(i) / double(S);
                std::array<double, kMaxLocal> J{};
                const auto accumulate = [&](double weight, double r) {  // Jᵀr and JᵀJ of one residual
                    for (int x = 0; x < B.n; ++x) {
                        B.g[std::size_t(x)] += weight * r * J[std::size_t(x)];
                        for (int y = 0; y < B.n; ++y)
                            B.H[std::size_t(x * kMaxLocal + y)] += weight * J[std::size_t(x)] * J[std::size_t(y)];
                    }
                };
                for (std::size_t s = 0; s < S; ++s) {
                    const Vec3& nq = foot_normal_[i * S + s];
                    const double r = dot(nq, pn.position(grid_[s][1], grid_[s][2]) - foot_[i * S + s]);
                    const PNPointGradient gr = pn_point_gradient(P, N, straight, grid_[s], nq);
                    for (std::size_t k = 0; k < 3; ++k) {
                        if (nofs[k] >= 0) {
                            J[std::size_t(nofs[k])] = dot(gr.d_normal[k], t1[t[k]]);
                            J[std::size_t(nofs[k]) + 1] = dot(gr.d_normal[k], t2[t[k]]);
                        }
                        if (pofs[k] >= 0)
                            for (int c = 0; c < 3; ++c) J[std::size_t(pofs[k] + c)] = gr.d_position[k][c];
                    }
                    accumulate(w * forward_weight(i * S + s), r);
                }
                // Points of the original whose closest point lies on this face's patch: the
                // tessellated point there is Σ λ_c b(a_c) over its triangle's corners.
                const std::size_t q_end = rev_start_.empty() ? 0 : rev_start_[i + 1];
                for (std::size_t q = rev_start_.empty() ? 0 : rev_start_[i]; q < q_end; ++q) {
                    const std::uint32_t k = rev_order_[q];
                    const Vec3& n = rev_dir_[k];
                    const auto& tri = tess_tri_[rev_tri_[k] % tess_tri_.size()];
                    Vec3 p{};
                    J.fill(0.0);
                    for (std::size_t c = 0; c < 3; ++c) {
                        const double l = rev_lambda_[k][c];
                        p += l * tess_.positions[i * tess_param_.size() + tri[c]];
                        const PNPointGradient gr = pn_point_gradient(P, N, straight, tess_param_[tri[c]], n);
                        for (std::size_t m = 0; m < 3; ++m) {
                            if (nofs[m] >= 0) {
                                J[std::size_t(nofs[m])] += l * dot(gr.d_normal[m], t1[t[m]]);
                                J[std::size_t(nofs[m]) + 1] += l * dot(gr.d_normal[m], t2[t[m]]);
                            }
                            if (pofs[m] >= 0)
                                for (int d = 0; d < 3; ++d) J[std::size_t(pofs[m] + d)] += l * gr.d_position[m][d];
                        }
                    }
                    accumulate(rev_[k].w, dot(n, p - rev_[k].x));
                }
                return B;
            },
            [&](std::size_t, const Block& B) {
                for (int x = 0; x < B.n; ++x) {
                    g[B.col[std::size_t(x)]] += B.g[std::size_t(x)];
                    for (int y = 0; y < B.n; ++y)
                        if (B.col[std::size_t(x)] <= B.col[std::size_t(y)])
                            trip.emplace_back(B.col[std::size_t(x)], B.col[std::size_t(y)], B.H[std::size_t(x * kMaxLocal + y)]);
                }
            },
            [&] { checkpoint(); }, 4096);
        for (std::size_t v = 0; v < nv; ++v) {  // the normal prior
            const int c = normal_col_[v];
            if (c < 0) continue;
            const Vec3 d = base_.normals[v] - anchor_[v];
            g[c] += prior_[v] * dot(t1[v], d);
            g[c + 1] += prior_[v] * dot(t2[v], d);
            trip.emplace_back(c, c, prior_[v]);
            trip.emplace_back(c + 1, c + 1, prior_[v]);
        }
        Eigen::SparseMatrix<double> H(unknowns_, unknowns_);
        H.setFromTriplets(trip.begin(), trip.end());
        // Levenberg–Marquardt damping: relative to the diagonal, with a floor for unknowns that
        // no sample sees.
        double max_diag = 0;
        for (int c = 0; c < unknowns_; ++c) max_diag = std::max(max_diag, H.coeff(c, c));
        if (!(max_diag > 0)) return false;
        for (int c = 0; c < unknowns_; ++c) H.coeffRef(c, c) += mu * H.coeff(c, c) + 1e-9 * max_diag;
        // The pattern of H is the same at every step (the connectivity is fixed): SparseCholesky
        // computes its ordering and symbolic factorization once.
        Eigen::VectorXd delta;
        checkpoint();
        if (!solver_.factorize(std::move(H), [&] { checkpoint(); }) || !solver_.solve(-g, delta)) return false;
        apply(delta, t1, t2, rep);
        return true;
    }

    double forward_weight(std::size_t k) const { return tail_.empty() ? 1.0 : tail_[k]; }

    // The tail (FitOptions::tail_weight): with d_max the largest distance found in either
    // direction (grid points of the patches to the original, the original's vertices to the
    // surface tessellated at check_factor), a grid point at distance d weighs
    // 1 + W (d / d_max)⁴, and each vertex of the original with d > d_max / 2 joins the reverse
    // samples with W (d / d_max)⁴ times their mean weight: the fit then trades a little of its
    // sum of squares for the few points that make the Hausdorff distance.
    void weigh_the_tail() {
        const std::size_t n = foot_.size();
        forward_distance_.assign(n, 0.0);
        tail_.assign(n, 1.0);
        evaluate();  // fills forward_distance_ (the weights are still 1) and tess_ at check_factor
        std::vector<double> rev_d(original_.num_vertices(), 0.0);
        if (tess_index_) {  // evaluate() left it on tess_
            parallel_ranges_in_slabs(rev_d.size(), o_.threads, 256, 16 * kSlab, [&] { checkpoint(); }, [&](std::size_t b, std::size_t e) {
                for (std::size_t v = b; v < e; ++v) rev_d[v] = tess_index_->closest(original_.positions[v]).distance;
            });
        }
        double d_max = 0;
        for (double d : forward_distance_) d_max = std::max(d_max, d);
        for (double d : rev_d) d_max = std::max(d_max, d);
        if (!(d_max > 0)) {
            tail_.clear();
            return;
        }
        const double W = o_.tail_weight;
        for (std::size_t k = 0; k < n; ++k) tail_[k] = 1 + W * std::pow(forward_distance_[k] / d_max, 4);
        double mean_w = 0;
        for (const auto& r : rev_) mean_w += r.w;
        mean_w = rev_.empty() ? 0 : mean_w / double(rev_.size());
        if (!(mean_w > 0)) {  // no reverse samples: weigh the vertices as a face's share of the area
            double area = 0;
            for (std::size_t i = 0; i < layout_.faces.size(); ++i) area += face_area(i);
            mean_w = area / double(std::max<std::size_t>(1, 3 * layout_.faces.size()));
        }
        for (std::size_t v = 0; v < rev_d.size(); ++v)
            if (rev_d[v] > 0.5 * d_max) rev_.push_back({original_.positions[v], mean_w * W * std::pow(rev_d[v] / d_max, 4)});
    }

    // Points of the original: on each face the three points of the degree-2 quadrature
    // (2/3, 1/6, 1/6), each for a third of its area (squared distances to a smooth surface vary
    // about quadratically over a facet; its corners alone would pull the surface out to them);
    // at most reverse_samples per base face (every k-th face, weights scaled to the whole area).
    void choose_reverse_samples() {
        const std::size_t cap = std::size_t(o_.reverse_samples) * base_.num_faces();
        if (cap == 0) return;
        std::size_t with_area = 0;
        double total = 0;
        for (const Triangle& t : original_.triangles) {
            if (is_degenerate(t)) continue;
            const double a = norm(face_normal(original_, t)) / 2;
            with_area += a > 0;
            total += a;
        }
        const std::size_t stride = std::max<std::size_t>(1, (3 * with_area + cap - 1) / cap);
        double chosen = 0;
        std::size_t seen = 0;
        for (const Triangle& t : original_.triangles) {
            if (is_degenerate(t)) continue;
            const double a = norm(face_normal(original_, t)) / 2;
            if (!(a > 0) || seen++ % stride != 0) continue;
            const Vec3 &p0 = original_.positions[t[0]], &p1 = original_.positions[t[1]], &p2 = original_.positions[t[2]];
            for (int k = 0; k < 3; ++k) {
                const double w0 = k == 0 ? 2.0 / 3 : 1.0 / 6, w1 = k == 1 ? 2.0 / 3 : 1.0 / 6, w2 = k == 2 ? 2.0 / 3 : 1.0 / 6;
                rev_.push_back({w0 * p0 + w1 * p1 + w2 * p2, a / 3});
            }
            chosen += a;
        }
        for (auto& r : rev_) r.w *= total / chosen;
    }

    // The reverse term: the PN surface tessellated at check_factor (the surface the final check
    // and every error report measure), each reverse sample's closest point on it, the area-
    // weighted sum of squared distances. Records each sample's triangle, barycentric weights and
    // direction for step().
    double evaluate_reverse() {
        if (rev_.empty()) return 0;
        const std::size_t nf = layout_.faces.size(), G = tess_param_.size(), T = tess_tri_.size();
        TriangleMesh& tess = tess_;
        if (tess.triangles.size() != nf * T) {  // the connectivity is fixed: once
            tess.triangles.resize(nf * T);
            for (std::size_t i = 0; i < nf; ++i)
                for (std::size_t q = 0; q < T; ++q)
                    for (std::size_t c = 0; c < 3; ++c) tess.triangles[i * T + q][c] = std::uint32_t(i * G + tess_tri_[q][c]);
        }
        tess.positions.resize(nf * G);
        parallel_ranges(nf, o_.threads, 64, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const PNTriangle pn = patch(i);
                for (std::size_t g = 0; g < G; ++g) tess.positions[i * G + g] = pn.position(tess_param_[g][1], tess_param_[g][2]);
            }
        });
        // The tessellation's connectivity is fixed and its points move a little per step: its
        // tree is refitted rather than built again (the answers are the same).
        try {
            if (tess_index_) tess_index_->refit(o_.check.progress);
            else tess_index_.emplace(SurfaceIndex::following(tess, o_.check.progress));
        } catch (const Error& e) {  // no triangle with area: nothing to pull toward
            tess_index_.reset();
            if (e.kind() != ErrorKind::InvalidMesh) throw;  // a cancel stops the fit
            rev_start_.clear();
            return 0;
        }
        const SurfaceIndex* index = &*tess_index_;
        const bool warm = rev_tri_.size() == rev_.size();
        rev_tri_.resize(rev_.size());
        rev_lambda_.resize(rev_.size());
        rev_dir_.resize(rev_.size());
        std::vector<double> energy(rev_.size());
        parallel_ranges_in_slabs(rev_.size(), o_.threads, 256, 16 * kSlab, [&] { checkpoint(); }, [&](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) {
                const Vec3& x = rev_[k].x;
                SurfaceIndex::Hit h;
                if (warm) {  // the same barycentric point of the same triangle: on the new surface
                    const Triangle& t = tess.triangles[rev_tri_[k]];
                    const Vec3 near = rev_lambda_[k][0] * tess.positions[t[0]] + rev_lambda_[k][1] * tess.positions[t[1]] +
                                      rev_lambda_[k][2] * tess.positions[t[2]];
                    h = index->closest(x, near);
                } else {
                    h = index->closest(x);
                }
                const Triangle& t = tess.triangles[h.face];
                const Vec3 &a = tess.positions[t[0]], &b1 = tess.positions[t[1]], &c = tess.positions[t[2]];
                // Barycentric weights of the closest point (it lies on the triangle).
                const Vec3 e1 = b1 - a, e2 = c - a, d = h.point - a;
                const double d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2), det = d11 * d22 - d12 * d12;
                double l1 = det > 0 ? (d22 * dot(d, e1) - d12 * dot(d, e2)) / det : 0;
                double l2 = det > 0 ? (d11 * dot(d, e2) - d12 * dot(d, e1)) / det : 0;
                l1 = std::clamp(l1, 0.0, 1.0);
                l2 = std::clamp(l2, 0.0, 1.0 - l1);
                rev_tri_[k] = h.face;
                rev_lambda_[k] = {1 - l1 - l2, l1, l2};
                const Vec3 fn = normalized(cross(e1, e2));
                rev_dir_[k] = h.distance > 1e-9 * diagonal_ ? (h.point - x) / h.distance : fn;
                energy[k] = rev_[k].w * h.distance * h.distance;
            }
        });
        // Samples by face (in sample order within a face): the blocks of step() read them.
        rev_start_.assign(nf + 1, 0);
        for (auto f : rev_tri_) ++rev_start_[f / T + 1];
        for (std::size_t i = 0; i < nf; ++i) rev_start_[i + 1] += rev_start_[i];
        rev_order_.resize(rev_.size());
        std::vector<std::uint32_t> fill(rev_start_.begin(), rev_start_.end() - 1);
        for (std::size_t k = 0; k < rev_.size(); ++k) rev_order_[fill[rev_tri_[k] / T]++] = std::uint32_t(k);
        double total = 0;
        for (double x : energy) total += x;  // in sample order
        return total;
    }

    void apply(const Eigen::VectorXd& delta, const std::vector<Vec3>& t1, const std::vector<Vec3>& t2, FitReport& rep) {
        const std::size_t nv = base_.num_vertices();
        const std::vector<Vec3> old_p = base_.positions, old_n = base_.normals;
        for (std::size_t v = 0; v < nv; ++v) {
            if (normal_col_[v] >= 0) {
                double a = delta[normal_col_[v]], b = delta[normal_col_[v] + 1];
                const double len = std::hypot(a, b), cap = 0.35;  // at most ~20° per step
                if (len > cap) a *= cap / len, b *= cap / len;
                base_.normals[v] = normalized(old_n[v] + a * t1[v] + b * t2[v]);
            }
            if (position_col_[v] >= 0)
                base_.positions[v] = old_p[v] + Vec3{delta[position_col_[v]], delta[position_col_[v] + 1], delta[position_col_[v] + 2]};
        }
        // Undo updates that fold the base: a face turned by more than 45° from where the fit
        // found it or leaning more than 75° from the input under it (positions), or a vertex
        // normal pointing against one of its faces. Repeat until none is left (undoing a position
        // turns its faces back, so this ends at the old state at worst).
        for (bool changed = true; changed;) {
            changed = false;
            for (std::size_t v = 0; v < nv; ++v) {
                bool bad = false, against = false;
                Vec3 around{0, 0, 0};
                auto judge = [&] {
                    bad = against = false;
                    around = {0, 0, 0};
                    for (std::uint32_t k = faces_of_.begin(v); k < faces_of_.end(v) && !bad; ++k) {
                        const Triangle& t = base_.triangles[faces_of_.faces[k]];
                        const Vec3 now = face_normal(base_, t);
                        const std::uint32_t f = faces_of_.faces[k];
                        const Vec3 unit = normalized(now);
                        around = around + now;
                        if (!(dot(unit, start_normal_[f]) >= kCosMaxTurn)) bad = true;
                        else if (!(dot(unit, input_normal_[f]) >= min_cos_input_[f])) bad = true;
                        else if (normal_col_[v] >= 0 && !(dot(base_.normals[v], now) > 0)) against = true;
                    }
                };
                judge();
                if (!bad && against && o_.mend_normals) {
                    // FitOptions::mend_normals: the faces are fine, only the normal is not. Kept
                    // only if it mends it (otherwise as if not tried: no change, no loop).
                    const Vec3 was = base_.normals[v];
                    base_.normals[v] = normalized(around);
                    judge();
                    if (!bad && !against) {
                        ++rep.mended;
                        changed = true;
                        continue;
                    }
                    base_.normals[v] = was;
                    bad = false, against = true;
                }
                bad = bad || against;
                if (bad && (base_.positions[v] != old_p[v] || base_.normals[v] != old_n[v])) {
                    base_.positions[v] = old_p[v];
                    base_.normals[v] = old_n[v];
                    if (!group_.empty())  // its copies with it
                        for (std::size_t k = group_start_[group_[v]]; k < group_start_[group_[v] + 1]; ++k)
                            base_.positions[group_members_[k]] = old_p[group_members_[k]];
                    ++rep.reverted;
                    changed = true;
                }
            }
        }
    }

    TriangleMesh& base_;
    const TriangleMesh& original_;
    const SurfaceIndex& index_;
    const FitOptions& o_;
    double diagonal_;  // of the original
    SparseCholesky solver_;
    // H's entries as step() gathers them, kept between steps: the pattern, and so their number,
    // is the same at every step, and growing tens of MB afresh each time was mostly page faults.
    std::vector<Eigen::Triplet<double>> triplets_;
    std::vector<std::array<double, 3>> grid_;  // barycentric (corner 0, 1, 2) of the sample points
    VertexFaces faces_of_;  // the non-degenerate faces around each vertex
    std::vector<char> boundary_;
    std::vector<std::uint32_t> group_, group_members_;  // crease_positions: copies of a point (group_copies)
    std::vector<std::size_t> group_start_;
    std::vector<double> start_area_;  // with the tail: per face, its area at the start (weight_area)
    std::vector<Vec3> anchor_;        // starting vertex normals
    std::vector<Vec3> start_normal_;  // starting unit face normals
    std::vector<Vec3> input_normal_;  // per face: the input's mean normal under it (set_input_normals)
    std::vector<double> min_cos_input_;
    std::vector<double> prior_;   // k_v of the normal prior
    PNLayout layout_;
    std::vector<int> normal_col_, position_col_;
    int unknowns_ = 0;
    std::vector<Vec3> foot_, foot_normal_;
    std::vector<double> tail_, forward_distance_;  // per grid point: its weight and distance (tail only)
    // Reverse samples (points of the original) and, from the last evaluation, the tessellation
    // they were projected onto: its points per face (tess_param_ order), each sample's triangle
    // (face × tess_tri_.size() + local), barycentric weights and direction; samples by face.
    struct ReverseSample {
        Vec3 x;
        double w;
    };
    std::vector<ReverseSample> rev_;
    std::vector<std::array<double, 3>> tess_param_;
    std::vector<std::array<std::uint32_t, 3>> tess_tri_;
    TriangleMesh tess_;
    std::optional<SurfaceIndex> tess_index_;  // follows tess_ (declared after it: it goes first)
    std::vector<std::uint32_t> rev_tri_;
    std::vector<std::array<double, 3>> rev_lambda_;
    std::vector<Vec3> rev_dir_;
    std::vector<std::uint32_t> rev_start_, rev_order_;
};

}  // namespace

FitReport fit_pn_surface(TriangleMesh& base, const TriangleMesh& original, const SurfaceIndex& original_index,
                         const FitOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!base.has_normals()) throw Error(ErrorKind::InvalidArgument, "fit: the base mesh has no normals");
    if (o.iterations < 0 || o.sample_factor < 1 || o.sample_factor > 64 || o.check_factor < 1 || o.check_factor > 1024 ||
        o.reverse_samples < 0 || !(o.tail_weight >= 0) || !std::isfinite(o.tail_weight) ||
        !(o.tail_rms_rise >= 0) || !std::isfinite(o.tail_rms_rise) || !(o.tail_goal >= 0) || !std::isfinite(o.tail_goal) ||
        !(o.tail_goal_rms >= 0) || !std::isfinite(o.tail_goal_rms))
        throw Error(ErrorKind::InvalidArgument,
                    "fit: iterations ≥ 0, sample factor in [1, 64], check factor in [1, 1024], reverse samples ≥ 0, tail "
                    "weight, tail RMS rise, tail goal and its RMS finite and ≥ 0");
    FitReport rep;
    if (!o.fits(base.num_faces())) {
        rep.skipped = true;
        return rep;
    }
    const TriangleMesh before = base;
    const bool tail = o.tail_weight > 0;
    auto check = [&] { return pn_surface_error(base, original, original_index, o.check_factor, o.crease_angle_deg, o.check, o.threads); };
    const DistanceReport start = o.start ? *o.start : check();
    rep = Fitter(base, original, original_index, o).run();
    rep.rms_before = start.rms;
    rep.max_before = start.max;
    if (rep.steps_accepted) {
        const DistanceReport end = check();
        rep.rms_after = end.rms;
        rep.max_after = end.max;
    } else {
        rep.rms_after = rep.rms_before;
        rep.max_after = rep.max_before;
    }
    const bool reached = o.tail_goal > 0 && rep.max_after <= o.tail_goal && rep.rms_after <= o.tail_goal_rms;
    rep.kept = tail ? rep.max_after < rep.max_before && (rep.rms_after <= (1 + o.tail_rms_rise) * rep.rms_before || reached)
                    : rep.rms_after < rep.rms_before;
    if (!rep.kept) {
        base = before;
        rep.rms_after = rep.rms_before;
        rep.max_after = rep.max_before;
    }
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
}

FitReport fit_pn_surface(TriangleMesh& base, const TriangleMesh& original, const FitOptions& o) {
    return fit_pn_surface(base, original, SurfaceIndex::borrowing(original), o);
}

}  // namespace pnsimp
