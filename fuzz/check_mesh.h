// What every mesh pnsimp hands back must satisfy; a fuzz target traps if it does not.
#pragma once
#include <cmath>
#include <cstdlib>

#include "pnsimp/mesh.h"

namespace pnsimp::fuzz {

inline void require(bool ok) {
    if (!ok) __builtin_trap();
}

/// Indices in range, finite coordinates and normals, one normal per vertex if any.
/// `no_degenerate`: no face repeats a vertex.
inline void check_mesh(const TriangleMesh& m, bool no_degenerate) {
    const std::size_t nv = m.positions.size();
    for (const Vec3& p : m.positions) require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    require(m.normals.empty() || m.normals.size() == nv);
    for (const Vec3& n : m.normals) require(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    for (const Triangle& t : m.triangles) {
        require(t[0] < nv && t[1] < nv && t[2] < nv);
        if (no_degenerate) require(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }
    // Attributes: none, or one per vertex (or face), finite, materials and groups in range.
    require(m.uvs.empty() || m.uvs.size() == nv);
    require(m.uvs1.empty() || m.uvs1.size() == nv);
    require(m.colors.empty() || m.colors.size() == nv);
    for (const Vec2& t : m.uvs) require(std::isfinite(t[0]) && std::isfinite(t[1]));
    require(m.face_materials.empty() || m.face_materials.size() == m.triangles.size());
    for (auto k : m.face_materials) require(k < m.materials.size());
    require(m.face_groups.empty() || m.face_groups.size() == m.triangles.size());
    for (auto k : m.face_groups) require(k < m.groups.size());
}

}  // namespace pnsimp::fuzz
