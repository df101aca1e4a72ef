// Attributes through simplification: charts and seams of the input, and the transfer of its
// attributes onto a base (docs/method.md#attributes).
#include "attributes/attribute_transfer.h"

#include <algorithm>
#include <cmath>

#include "mesh/triangle_geometry.h"
#include "mesh/union_find.h"
#include "pnsimp/errors.h"
#include "mesh/vertex_attributes.h"
#include "util/parallel_ranges.h"

namespace pnsimp {
namespace {

std::array<double, 3> key_of(const Vec3& p) { return {p.x + 0.0, p.y + 0.0, p.z + 0.0}; }  // +0.0: −0 is 0

constexpr std::size_t kMaxWidth = 8;
using Values = std::array<double, kMaxWidth>;

}  // namespace

struct AttributeSource::Charts {
    std::unique_ptr<SurfaceIndex> all;
    std::vector<std::unique_ptr<SurfaceIndex>> index;  // per chart; null: no face with area
    std::vector<std::vector<std::uint32_t>> faces;     // per chart: its index's faces → source faces
};

AttributeSource::~AttributeSource() = default;
AttributeSource::AttributeSource(AttributeSource&&) noexcept = default;

AttributeSource::AttributeSource(const TriangleMesh& input) : charts_(std::make_unique<Charts>()) {
    source_.positions = input.positions;
    source_.triangles = input.triangles;
    source_.uvs = input.uvs;
    source_.uvs1 = input.uvs1;
    source_.colors = input.colors;
    source_.face_materials = input.face_materials;
    source_.face_groups = input.face_groups;
    source_.groups = input.groups;
    source_.materials = input.materials;
    source_.material_libraries = input.material_libraries;
    width_ = (source_.uvs.empty() ? 0 : 2) + (source_.uvs1.empty() ? 0 : 2) + (source_.colors.empty() ? 0 : 4);
    const std::size_t nv = source_.positions.size(), nf = source_.triangles.size();

    for (const Vec3& p : source_.positions) position_keys_.push_back(key_of(p));
    std::sort(position_keys_.begin(), position_keys_.end());
    position_keys_.erase(std::unique(position_keys_.begin(), position_keys_.end()), position_keys_.end());
    position_id_.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) position_id_[v] = position_id(source_.positions[v]);

    // Every side of every edge, keyed by its two positions: (low id, high id, face, vertex at low, at high).
    struct Side {
        std::uint32_t lo, hi, face, at_lo, at_hi;
    };
    std::vector<Side> sides;
    sides.reserve(3 * nf);
    for (std::uint32_t f = 0; f < nf; ++f) {
        const Triangle& t = source_.triangles[f];
        for (int k = 0; k < 3; ++k) {
            std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            if (position_id_[a] == position_id_[b]) continue;
            if (position_id_[a] > position_id_[b]) std::swap(a, b);
            sides.push_back({position_id_[a], position_id_[b], f, a, b});
        }
    }
    std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
        return std::tie(x.lo, x.hi, x.face) < std::tie(y.lo, y.hi, y.face);
    });
    // A face's label: its material and its group; a change of either is a seam.
    auto material = [&](std::uint32_t f) {
        return std::pair(source_.face_materials.empty() ? 0u : source_.face_materials[f], source_.face_groups.empty() ? 0u : source_.face_groups[f]);
    };
    UnionFind uf(nf);
    for (std::size_t i = 0; i < sides.size();) {
        std::size_t j = i + 1;
        while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
        bool seam = false;
        for (std::size_t k = i + 1; k < j; ++k)
            seam = seam || material(sides[k].face) != material(sides[i].face) ||
                   !same_attributes(source_, sides[k].at_lo, sides[i].at_lo) ||
                   !same_attributes(source_, sides[k].at_hi, sides[i].at_hi);
        if (seam) {
            seam_keys_.push_back({sides[i].lo, sides[i].hi});
        } else {
            for (std::size_t k = i + 1; k < j; ++k) uf.unite(sides[i].face, sides[k].face);
        }
        i = j;
    }
    seam_edges_ = seam_keys_.size();  // already sorted
    chart_.assign(nf, UINT32_MAX);
    std::vector<std::uint32_t> id_of_root(nf, UINT32_MAX);
    for (std::uint32_t f = 0; f < nf; ++f) {
        std::uint32_t& id = id_of_root[uf.find(f)];
        if (id == UINT32_MAX) {
            id = std::uint32_t(chart_faces_.size());
            chart_faces_.emplace_back();
        }
        chart_[f] = id;
        chart_faces_[id].push_back(f);
    }

    // Closest-point indices: all faces, and each chart on its own.
    charts_->all = std::make_unique<SurfaceIndex>(source_);
    charts_->index.resize(chart_faces_.size());
    charts_->faces.resize(chart_faces_.size());
    for (std::size_t c = 0; c < chart_faces_.size(); ++c) {
        if (chart_faces_.size() == 1) break;  // the whole mesh: the index above
        TriangleMesh part;
        std::vector<std::uint32_t> local(nv, UINT32_MAX);
        for (std::uint32_t f : chart_faces_[c]) {
            Triangle t = source_.triangles[f];
            for (auto& v : t) {
                if (local[v] == UINT32_MAX) {
                    local[v] = std::uint32_t(part.positions.size());
                    part.positions.push_back(source_.positions[v]);
                }
                v = local[v];
            }
            part.triangles.push_back(t);
            charts_->faces[c].push_back(f);
        }
        try {
            charts_->index[c] = std::make_unique<SurfaceIndex>(part);
        } catch (const Error&) {
            // No face with area: the chart is found through the index of all faces.
        }
    }
}

std::uint32_t AttributeSource::position_id(const Vec3& p) const {
    const auto k = key_of(p);
    const auto it = std::lower_bound(position_keys_.begin(), position_keys_.end(), k);
    return it != position_keys_.end() && *it == k ? std::uint32_t(it - position_keys_.begin()) : UINT32_MAX;
}

void AttributeSource::values(std::uint32_t v, double* out) const {
    std::size_t w = 0;
    if (!source_.uvs.empty()) out[w++] = source_.uvs[v][0], out[w++] = source_.uvs[v][1];
    if (!source_.uvs1.empty()) out[w++] = source_.uvs1[v][0], out[w++] = source_.uvs1[v][1];
    if (!source_.colors.empty())
        for (float x : source_.colors[v]) out[w++] = double(x);
}

std::vector<std::array<std::uint32_t, 2>> AttributeSource::seams_of(const TriangleMesh& welded) const {
    std::vector<std::array<std::uint32_t, 2>> out;
    if (seam_keys_.empty()) return out;
    std::vector<std::uint32_t> id(welded.positions.size());
    for (std::size_t v = 0; v < id.size(); ++v) id[v] = position_id(welded.positions[v]);
    std::vector<std::array<std::uint32_t, 2>> seen;
    for (const Triangle& t : welded.triangles)
        for (int k = 0; k < 3; ++k) {
            std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            if (a == b || id[a] == UINT32_MAX || id[b] == UINT32_MAX) continue;
            std::array<std::uint32_t, 2> key{std::min(id[a], id[b]), std::max(id[a], id[b])};
            if (std::binary_search(seam_keys_.begin(), seam_keys_.end(), key)) seen.push_back({std::min(a, b), std::max(a, b)});
        }
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    return seen;
}

std::vector<double> AttributeSource::corner_values(const TriangleMesh& welded) const {
    std::vector<double> out(3 * welded.triangles.size() * width_, 0.0);
    if (width_ == 0) return out;
    // Source faces by their sorted position ids; source vertices by position id.
    std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> faces;
    faces.reserve(source_.triangles.size());
    for (std::uint32_t f = 0; f < source_.triangles.size(); ++f) {
        std::array<std::uint32_t, 3> k{};
        for (int i = 0; i < 3; ++i) k[std::size_t(i)] = position_id_[source_.triangles[f][std::size_t(i)]];
        std::sort(k.begin(), k.end());
        faces.push_back({k, f});
    }
    std::sort(faces.begin(), faces.end());
    std::vector<std::uint32_t> first_vertex(position_keys_.size(), UINT32_MAX);
    for (std::uint32_t v = 0; v < position_id_.size(); ++v)
        if (first_vertex[position_id_[v]] == UINT32_MAX) first_vertex[position_id_[v]] = v;
    for (std::size_t f = 0; f < welded.triangles.size(); ++f) {
        std::array<std::uint32_t, 3> id{}, k{};
        for (int i = 0; i < 3; ++i) id[std::size_t(i)] = position_id(welded.positions[welded.triangles[f][std::size_t(i)]]);
        k = id;
        std::sort(k.begin(), k.end());
        const auto it = std::lower_bound(faces.begin(), faces.end(), std::make_pair(k, 0u));
        const bool found = it != faces.end() && it->first == k;
        for (int i = 0; i < 3; ++i) {
            std::uint32_t v = UINT32_MAX;
            if (found)
                for (auto s : source_.triangles[it->second])
                    if (position_id_[s] == id[std::size_t(i)]) v = s;
            if (v == UINT32_MAX && id[std::size_t(i)] != UINT32_MAX) v = first_vertex[id[std::size_t(i)]];
            if (v != UINT32_MAX) values(v, &out[(3 * f + std::size_t(i)) * width_]);
        }
    }
    return out;
}

std::size_t AttributeSource::transfer_to(TriangleMesh& base, int threads) const {
    const std::size_t nf = base.triangles.size();
    const double diag = bounding_box(source_.positions).diagonal();
    const double snap2 = (1e-12 * diag) * (1e-12 * diag);
    const bool mats = !source_.face_materials.empty();

    // The value at point x of source face s: barycentric, the corner's own where x is one.
    auto evaluate = [&](std::uint32_t s, const Vec3& x, Values& out) {
        const Triangle& t = source_.triangles[s];
        const Vec3 &a = source_.positions[t[0]], &b = source_.positions[t[1]], &c = source_.positions[t[2]];
        for (int k = 0; k < 3; ++k)
            if (squared_norm(x - source_.positions[t[std::size_t(k)]]) <= snap2) {
                values(t[std::size_t(k)], out.data());
                return;
            }
        const auto [wa, wb, wc] = clamped_barycentric(a, b, c, x);
        Values va{}, vb{}, vc{};
        values(t[0], va.data());
        values(t[1], vb.data());
        values(t[2], vc.data());
        for (std::size_t j = 0; j < width_; ++j) out[j] = wa * va[j] + wb * vb[j] + wc * vc[j];
    };
    // How much the attributes change across source face s (the largest change of a component).
    auto span = [&](std::uint32_t s) {
        Values v[3]{};
        for (int k = 0; k < 3; ++k) values(source_.triangles[s][std::size_t(k)], v[k].data());
        double m = 0;
        for (std::size_t j = 0; j < width_; ++j)
            m = std::max({m, std::abs(v[0][j] - v[1][j]), std::abs(v[1][j] - v[2][j]), std::abs(v[0][j] - v[2][j])});
        return m;
    };
    // The closest point to q on a chart, its face a source face.
    auto chart_hit = [&](std::uint32_t chart, const Vec3& q) {
        const SurfaceIndex* idx = chart_faces_.size() > 1 ? charts_->index[chart].get() : nullptr;
        if (!idx) return charts_->all->closest(q);
        SurfaceIndex::Hit h = idx->closest(q);
        h.face = charts_->faces[chart][h.face];
        return h;
    };

    std::vector<std::uint32_t> face_chart(nf), face_material(nf), face_group(nf);
    const bool groups = !source_.face_groups.empty();
    std::vector<Values> corner(3 * nf);
    std::vector<double> corner_tol(3 * nf);
    parallel_ranges(nf, threads, 64, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t f = lo; f < hi; ++f) {
            const Triangle& t = base.triangles[f];
            const Vec3 centroid = (base.positions[t[0]] + base.positions[t[1]] + base.positions[t[2]]) / 3.0;
            const std::uint32_t s0 = charts_->all->closest(centroid).face;
            face_chart[f] = chart_[s0];
            face_material[f] = mats ? source_.face_materials[s0] : 0;
            face_group[f] = groups ? source_.face_groups[s0] : 0;
            for (int k = 0; k < 3; ++k) {
                const Vec3& p = base.positions[t[std::size_t(k)]];
                // Two answers: at the vertex's own closest point (exact inside a chart), and on the
                // face found from a point inside this face (the right side of a seam the chart
                // meets itself across, as a cylinder's does). Where they differ by more than the
                // attributes change across a face, the vertex is on such a seam: the side's wins.
                const SurfaceIndex::Hit h1 = chart_hit(face_chart[f], p);
                Values a1{}, a2{};
                evaluate(h1.face, h1.point, a1);
                const std::uint32_t s2 = chart_hit(face_chart[f], p + 0.1 * (centroid - p)).face;
                const Triangle& st = source_.triangles[s2];
                evaluate(s2, closest_on_triangle(p, source_.positions[st[0]], source_.positions[st[1]], source_.positions[st[2]]), a2);
                const double tol = span(s2);
                double d = 0;
                for (std::size_t j = 0; j < width_; ++j) d = std::max(d, std::abs(a1[j] - a2[j]));
                corner[3 * f + std::size_t(k)] = d <= tol ? a1 : a2;
                corner_tol[3 * f + std::size_t(k)] = tol;
            }
        }
    });

    // Corners around each vertex joined across the edges they share, where the chart, the
    // material and the values agree; each group beyond the first becomes a copy of the vertex.
    const std::size_t nv = base.positions.size();
    std::vector<std::uint32_t> start(nv + 1, 0), corners(3 * nf);
    for (const Triangle& t : base.triangles)
        for (auto v : t) ++start[v + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::uint32_t f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k) corners[fill[base.triangles[f][std::size_t(k)]]++] = 3 * f + std::uint32_t(k);
    }
    if (!source_.uvs.empty()) base.uvs.assign(nv, Vec2{});
    if (!source_.uvs1.empty()) base.uvs1.assign(nv, Vec2{});
    if (!source_.colors.empty()) base.colors.assign(nv, Rgba{});
    auto assign = [&](std::uint32_t v, const Values& a) {
        std::size_t w = 0;
        if (!base.uvs.empty()) base.uvs[v] = {a[w], a[w + 1]}, w += 2;
        if (!base.uvs1.empty()) base.uvs1[v] = {a[w], a[w + 1]}, w += 2;
        if (!base.colors.empty()) {
            for (int j = 0; j < 4; ++j) base.colors[v][std::size_t(j)] = float(a[w + std::size_t(j)]);
        }
    };
    std::size_t copies = 0;
    std::vector<std::uint32_t> parent;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> spokes;
    for (std::uint32_t v = 0; v < nv; ++v) {
        const std::uint32_t b = start[v], n = start[v + 1] - b;
        if (n == 0) continue;
        parent.resize(n);
        for (std::uint32_t i = 0; i < n; ++i) parent[i] = i;
        auto find = [&](std::uint32_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        spokes.clear();
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t c = corners[b + i], f = c / 3, k = c % 3;
            spokes.push_back({base.triangles[f][(k + 1) % 3], i});
            spokes.push_back({base.triangles[f][(k + 2) % 3], i});
        }
        std::sort(spokes.begin(), spokes.end());
        for (std::size_t s = 1; s < spokes.size(); ++s) {
            if (spokes[s].first != spokes[s - 1].first) continue;
            const std::uint32_t i = spokes[s].second, j = spokes[s - 1].second;
            const std::uint32_t ci = corners[b + i], cj = corners[b + j];
            if (face_chart[ci / 3] != face_chart[cj / 3] || face_material[ci / 3] != face_material[cj / 3] ||
                face_group[ci / 3] != face_group[cj / 3])
                continue;
            const double tol = std::max(corner_tol[ci], corner_tol[cj]);
            double d = 0;
            for (std::size_t w = 0; w < width_; ++w) d = std::max(d, std::abs(corner[ci][w] - corner[cj][w]));
            if (d <= tol) {
                const std::uint32_t ri = find(i), rj = find(j);
                parent[std::max(ri, rj)] = std::min(ri, rj);  // the group's first corner is its root
            }
        }
        // The group of the first corner keeps v; every other group gets a copy.
        std::vector<std::uint32_t> vertex_of(n, UINT32_MAX);
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t r = find(i);
            if (vertex_of[r] == UINT32_MAX) {
                vertex_of[r] = r == find(0) ? v : append_vertex_copy(base, v);
                if (vertex_of[r] != v) ++copies;
                assign(vertex_of[r], corner[corners[b + r]]);
            }
            const std::uint32_t c = corners[b + i];
            base.triangles[c / 3][c % 3] = vertex_of[r];
        }
    }
    if (mats) base.face_materials = std::move(face_material);
    base.materials = source_.materials;
    if (groups) base.face_groups = std::move(face_group);
    base.groups = source_.groups;
    base.material_libraries = source_.material_libraries;
    return copies;
}

}  // namespace pnsimp
