// Points of a base whose positions no stage after the collapses may move (internal): the
// vertices on the input's attribute seams, whose texture coordinates and colours are read off the
// input where they are (docs/method.md#attributes). A sorted list of exact positions: the
// collapses keep these vertices where the input has them, so the position names the vertex
// through every copy and reindexing of the stages.
#pragma once
#include <algorithm>
#include <array>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

class HeldPoints {
public:
    HeldPoints() = default;
    explicit HeldPoints(const std::vector<Vec3>& points) {
        for (const Vec3& p : points) keys_.push_back(key(p));
        std::sort(keys_.begin(), keys_.end());
        keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
    }
    bool empty() const { return keys_.empty(); }
    bool holds(const Vec3& p) const { return !keys_.empty() && std::binary_search(keys_.begin(), keys_.end(), key(p)); }

private:
    static std::array<double, 3> key(const Vec3& p) { return {p.x + 0.0, p.y + 0.0, p.z + 0.0}; }  // −0 as 0
    std::vector<std::array<double, 3>> keys_;
};

}  // namespace pnsimp
