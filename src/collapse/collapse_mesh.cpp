// The collapse engine's mesh: adjacency, crease flags and the topology edit of one collapse.
#include "collapse/collapse_mesh.h"

#include <algorithm>

#include "mesh/creases.h"
#include "mesh/topology.h"
#include "util/progress_check.h"

namespace pnsimp {
namespace {

template <class T>
void erase_value(std::vector<T>& v, const T& x) {
    v.erase(std::remove(v.begin(), v.end(), x), v.end());
}

}  // namespace

CollapseMesh::CollapseMesh(const TriangleMesh& mesh, std::vector<Vec3> normals, const CreaseRules& creases,
                           const std::function<bool(double)>& progress, int threads)
    : pos(mesh.positions.begin(), mesh.positions.end()), normal(normals.begin(), normals.end()) {
    const auto step_done = [&] { report_progress(progress, 0.0, "simplification"); };
    const std::size_t nv = mesh.positions.size();
    tri.assign(mesh.triangles.begin(), mesh.triangles.end());
    faces_ = tri.size();
    face_alive.assign(faces_, 1);
    // Lists sized exactly (not grown by doubling): the adjacency is the engine's largest part.
    {
        const VertexFaces vf = pnsimp::vertex_faces(mesh.triangles, nv, /*skip_degenerate=*/false);
        vertex_faces.assign(nv, {});
        for (std::size_t v = 0; v < nv; ++v)
            vertex_faces[v].assign(vf.faces.begin() + vf.begin(v), vf.faces.begin() + vf.end(v));
    }
    vertex_alive.assign(nv, 0);
    for (std::size_t v = 0; v < nv; ++v) vertex_alive[v] = !vertex_faces[v].empty();
    vertices_ = std::size_t(std::count(vertex_alive.begin(), vertex_alive.end(), 1));
    step_done();

    // Undirected edges with their face counts; an edge's id is its index in (lo, hi) order.
    const MeshEdges E = mesh_edges(mesh.triangles);
    step_done();
    num_edges_ = E.num_edges();
    neighbors.assign(nv, {});
    {
        std::vector<std::uint32_t> count(nv, 0);
        for (std::uint64_t k : E.edges) ++count[MeshEdges::lo(k)], ++count[MeshEdges::hi(k)];
        for (std::size_t v = 0; v < nv; ++v) neighbors[v].reserve(count[v]);
    }
    {
        const std::vector<char> nm = non_manifold_vertex_flags(mesh, threads);
        locked.assign(nm.begin(), nm.end());
    }
    step_done();
    boundary.assign(nv, 0);
    for (std::uint32_t e = 0; e < num_edges_; ++e) {
        const std::uint32_t a = MeshEdges::lo(E.edges[e]), b = MeshEdges::hi(E.edges[e]);
        neighbors[a].push_back({b, e});
        neighbors[b].push_back({a, e});
        if (E.edge_uses[e] == 1) boundary[a] = boundary[b] = 1;
        if (E.edge_uses[e] > 2) locked[a] = locked[b] = 1;  // non-manifold edge
    }
    step_done();
    // Creases (docs/method.md#creases): the dihedral rule on the input, short lines pruned; and
    // the attribute seams (docs/method.md#attributes), which constrain collapses as creases do
    // but split no normal.
    crease_degree.assign(nv, 0);
    creases_on_ = creases.angle_deg > 0 || !creases.seams.empty();
    crease_edge.assign(num_edges_, 0);
    if (creases.angle_deg > 0) {
        std::vector<char> flags = dihedral_creases(mesh.positions, mesh.triangles, E, creases.angle_deg);
        prune_crease_lines(mesh.positions, E, flags, {creases.min_edges, creases.min_length, creases.max_mean_turn_deg});
        for (std::uint32_t e = 0; e < num_edges_; ++e) crease_edge[e] = flags[e] ? kCrease : 0;
        step_done();
    }
    for (const EdgePair& s : creases.seams) {
        const std::uint32_t e = edge_id(s[0], s[1]);
        if (e != UINT32_MAX) crease_edge[e] = char(crease_edge[e] | kSeam);
    }
    if (creases_on_) {
        for (std::uint32_t v = 0; v < nv; ++v) update_crease_degree(v);
        for (std::uint32_t a = 0; a < nv; ++a)
            for (const Neighbor& n : neighbors[a])
                if (a < n.v && (crease_edge[n.edge] & kCrease)) input_creases_.push_back({a, n.v});
    }
    mark.assign(nv, 0);
    region_normal.assign(nv, Vec3{});
    for (const Triangle& t : tri) {
        const Vec3 c = cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]);  // 2·area·n
        for (auto v : t) region_normal[v] += c;
    }
}

std::size_t CollapseMesh::locked_vertices() const { return std::size_t(std::count(locked.begin(), locked.end(), 1)); }

void CollapseMesh::update_crease_degree(std::uint32_t v) {
    unsigned d = 0;
    for (const Neighbor& n : neighbors[v]) d += crease_edge[n.edge] ? 1u : 0u;
    crease_degree[v] = std::uint8_t(std::min(d, 255u));
}

Vec3 CollapseMesh::merged_normal(std::uint32_t a, std::uint32_t b) const {
    const Vec3 s = normal[a] + normal[b];
    if (plain_merge(s)) return normalized(s);
    Vec3 acc{};
    for (auto v : {a, b})
        for (auto f : vertex_faces[v]) {
            const Triangle& t = tri[f];
            acc += cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]);
        }
    const Vec3 n = normalized(acc);
    return squared_norm(n) > 0 ? n : normal[a];
}

const std::vector<CollapseMesh::MergedEdge>& CollapseMesh::collapse(std::uint32_t keep, std::uint32_t gone,
                                                                    const Vec3& position, const Vec3& new_normal) {
    merged_.clear();
    // Faces on the edge disappear (collected first: erasing edits keep's own list). The scratch
    // lists are members so that a collapse allocates nothing once they have grown.
    dying_.clear();
    for (auto f : vertex_faces[keep]) {
        const Triangle& t = tri[f];
        if (t[0] == gone || t[1] == gone || t[2] == gone) dying_.push_back(f);
    }
    for (auto f : dying_) {
        face_alive[f] = 0;
        --faces_;
        for (auto v : tri[f]) erase_value(vertex_faces[v], f);
    }
    // The rest of gone's faces move to keep.
    for (auto f : vertex_faces[gone]) {
        for (auto& v : tri[f])
            if (v == gone) v = keep;
        vertex_faces[keep].push_back(f);
    }
    std::vector<std::uint32_t>().swap(vertex_faces[gone]);  // freed: the lists that grow reuse it
    // Edges: (gone, p) becomes (keep, p); where (keep, p) exists, it absorbs (gone, p).
    auto& nk = neighbors[keep];
    nk.erase(std::remove_if(nk.begin(), nk.end(), [&](const Neighbor& n) { return n.v == gone; }), nk.end());
    for (const Neighbor& ng : neighbors[gone]) {
        if (ng.v == keep) continue;
        auto& np = neighbors[ng.v];
        np.erase(std::remove_if(np.begin(), np.end(), [&](const Neighbor& n) { return n.v == gone; }), np.end());
        const std::uint32_t existing = edge_id(keep, ng.v);
        if (existing != UINT32_MAX) {
            merged_.push_back({existing, ng.edge});
            crease_edge[existing] = char(crease_edge[existing] | crease_edge[ng.edge]);
        } else {
            nk.push_back({ng.v, ng.edge});
            np.push_back({keep, ng.edge});
        }
    }
    std::vector<Neighbor>().swap(neighbors[gone]);
    vertex_alive[gone] = 0;
    --vertices_;
    region_normal[keep] += region_normal[gone];
    pos[keep] = position;
    if (!normal.empty()) normal[keep] = new_normal;
    boundary[keep] = boundary[keep] || boundary[gone];
    if (creases_on_) {
        update_crease_degree(keep);
        for (const Neighbor& n : neighbors[keep]) update_crease_degree(n.v);
    }
    return merged_;
}

std::vector<EdgePair> CollapseMesh::extract_creases() const {
    std::vector<EdgePair> out;
    if (!creases_on_) return out;
    std::vector<std::uint32_t> remap(pos.size(), UINT32_MAX);
    std::uint32_t next = 0;
    for (std::size_t v = 0; v < pos.size(); ++v)
        if (vertex_alive[v]) remap[v] = next++;
    for (std::uint32_t a = 0; a < pos.size(); ++a)
        if (vertex_alive[a])
            for (const Neighbor& n : neighbors[a])
                if (a < n.v && (crease_edge[n.edge] & kCrease)) out.push_back({remap[a], remap[n.v]});
    return out;
}

TriangleMesh CollapseMesh::extract() const {
    TriangleMesh out;
    std::vector<std::uint32_t> remap(pos.size(), UINT32_MAX);
    for (std::size_t v = 0; v < pos.size(); ++v)
        if (vertex_alive[v]) {
            remap[v] = std::uint32_t(out.positions.size());
            out.positions.push_back(pos[v]);
            if (!normal.empty()) out.normals.push_back(normal[v]);
        }
    for (std::size_t f = 0; f < tri.size(); ++f)
        if (face_alive[f]) out.triangles.push_back({remap[tri[f][0]], remap[tri[f][1]], remap[tri[f][2]]});
    return out;
}

}  // namespace pnsimp
