// The per-vertex arrays of a TriangleMesh handled as one record (internal): positions, normals
// and attributes copy, append and compact together, so that no step that edits vertices can
// leave an attribute behind or out of step.
#pragma once
#include <cstdint>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// Appends a copy of vertex v (position, normal, attributes); returns its index.
inline std::uint32_t append_vertex_copy(TriangleMesh& m, std::uint32_t v) {
    const auto n = std::uint32_t(m.positions.size());
    m.positions.push_back(m.positions[v]);
    if (!m.normals.empty()) m.normals.push_back(m.normals[v]);
    if (!m.uvs.empty()) m.uvs.push_back(m.uvs[v]);
    if (!m.uvs1.empty()) m.uvs1.push_back(m.uvs1[v]);
    if (!m.colors.empty()) m.colors.push_back(m.colors[v]);
    return n;
}

/// Vertex `from`'s record written over vertex `to` (compaction: to ≤ from).
inline void move_vertex(TriangleMesh& m, std::size_t from, std::size_t to) {
    m.positions[to] = m.positions[from];
    if (!m.normals.empty()) m.normals[to] = m.normals[from];
    if (!m.uvs.empty()) m.uvs[to] = m.uvs[from];
    if (!m.uvs1.empty()) m.uvs1[to] = m.uvs1[from];
    if (!m.colors.empty()) m.colors[to] = m.colors[from];
}

inline void resize_vertices(TriangleMesh& m, std::size_t n) {
    m.positions.resize(n);
    if (!m.normals.empty()) m.normals.resize(n);
    if (!m.uvs.empty()) m.uvs.resize(n);
    if (!m.uvs1.empty()) m.uvs1.resize(n);
    if (!m.colors.empty()) m.colors.resize(n);
}

/// Whether vertices a and b carry the same attributes (normals aside): welding them loses nothing.
inline bool same_attributes(const TriangleMesh& m, std::uint32_t a, std::uint32_t b) {
    return (m.uvs.empty() || m.uvs[a] == m.uvs[b]) && (m.uvs1.empty() || m.uvs1[a] == m.uvs1[b]) &&
           (m.colors.empty() || m.colors[a] == m.colors[b]);
}

/// Keeps the faces f with keep[f] (and their materials and groups), in order.
inline void keep_faces(TriangleMesh& m, const std::vector<char>& keep) {
    std::size_t w = 0;
    const bool mats = !m.face_materials.empty(), groups = !m.face_groups.empty();
    for (std::size_t f = 0; f < m.triangles.size(); ++f)
        if (keep[f]) {
            m.triangles[w] = m.triangles[f];
            if (mats) m.face_materials[w] = m.face_materials[f];
            if (groups) m.face_groups[w] = m.face_groups[f];
            ++w;
        }
    m.triangles.resize(w);
    if (mats) m.face_materials.resize(w);
    if (groups) m.face_groups.resize(w);
}

}  // namespace pnsimp
