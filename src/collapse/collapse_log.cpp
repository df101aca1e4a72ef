// Replaying a prefix of an engine run (see collapse_log.h).
#include "collapse/collapse_log.h"

#include <utility>

namespace pnsimp {

TriangleMesh replay(const TriangleMesh& start, const CollapseLog& log, std::size_t k, const std::vector<EdgePair>* creases,
                    std::vector<EdgePair>* creases_out) {
    const std::size_t nv = start.num_vertices();
    std::vector<Vec3> pos = start.positions, nrm = start.normals;
    std::vector<std::uint32_t> into(nv);
    for (std::uint32_t v = 0; v < nv; ++v) into[v] = v;
    for (std::size_t i = 0; i < k && i < log.size(); ++i) {
        const CollapseRecord& r = log[i];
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
        // A crease collapses only along itself (CollapseMesh::removable), so the input's crease
        // edges whose ends did not merge are exactly the crease edges the engine had at step k.
        creases_out->clear();
        for (const EdgePair& e : *creases) {
            const std::uint32_t a = root(e[0]), b = root(e[1]);
            if (a != b && remap[a] != UINT32_MAX && remap[b] != UINT32_MAX) creases_out->push_back({remap[a], remap[b]});
        }
    }
    return out;
}

}  // namespace pnsimp
