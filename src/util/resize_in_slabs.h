// Growing a large output buffer with cancel points: value-initialising gigabytes (and the page
// faults that come with it) takes seconds, so a vector is reserved once and then grown a slab at
// a time, with between() (which may throw) after each slab.
#pragma once
#include <algorithm>
#include <cstddef>

namespace pnsimp {

/// v.resize(n), with between() called after every `slab` new elements. A vector that is already
/// large enough (a buffer reused) is resized at once. A throw from between() leaves v valid, at
/// some size between its old one and n.
template <class Vector, class Between>
void resize_in_slabs(Vector& v, std::size_t n, std::size_t slab, Between&& between) {
    if (n <= v.size()) {
        v.resize(n);
        return;
    }
    v.reserve(n);
    while (v.size() < n) {
        v.resize(std::min(n, v.size() + slab));
        between();
    }
}

}  // namespace pnsimp
