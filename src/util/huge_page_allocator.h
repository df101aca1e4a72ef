// An allocator for the simplifier's large per-vertex, per-face and per-edge arrays (internal):
// blocks of 1 MiB and more are 2 MiB-aligned (rounded up to whole huge pages) and marked for transparent huge pages
// (madvise(MADV_HUGEPAGE)), so the kernel maps them 2 MiB at a time instead of faulting in every
// 4 KiB page on first touch: page faults had been a fifth of the time of setting up the collapse
// engine (docs/performance.md). Smaller blocks and other systems get plain malloc. Memory is
// released with free() either way. A std::vector's fresh storage gets the same advice before its
// first touch (reserve_on_huge_pages), for the arrays of a TriangleMesh.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pnsimp {

/// Marks the whole 2 MiB pages inside [p, p + bytes) for transparent huge pages (advice only):
/// for storage nothing has touched yet (a TriangleMesh's arrays come from std::allocator).
inline void advise_huge_pages(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) / huge * huge;
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / huge * huge;
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)p, (void)bytes;
#endif
}

template <class T>
struct HugePageAllocator {
    using value_type = T;
    static constexpr std::size_t huge_page = std::size_t(2) << 20;
    static constexpr std::size_t threshold = std::size_t(1) << 20;

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

    T* allocate(std::size_t n) {
        if (n > (std::size_t(PTRDIFF_MAX) - huge_page) / sizeof(T)) throw std::bad_alloc();
        const std::size_t bytes = n * sizeof(T);
        void* p = nullptr;
        if (bytes >= threshold) {
            const std::size_t rounded = (bytes + huge_page - 1) / huge_page * huge_page;
            p = std::aligned_alloc(huge_page, rounded);
            if (p) advise_huge_pages(p, rounded);
        } else {
            p = std::malloc(bytes ? bytes : 1);
        }
        if (!p) throw std::bad_alloc();
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t) noexcept { std::free(p); }

    template <class U>
    bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
};

/// std::vector on huge pages when large.
template <class T>
using BigVector = std::vector<T, HugePageAllocator<T>>;

/// v.reserve(n); storage it allocates for a large vector (a std::vector, whose allocator gives
/// 4 KiB pages) is advised onto huge pages before anything touches it (a BigVector's storage is
/// advised already: once more costs one system call).
template <class Vector>
void reserve_on_huge_pages(Vector& v, std::size_t n) {
    if (n <= v.capacity()) return;
    v.reserve(n);
    using T = typename Vector::value_type;
    const std::size_t fresh = (v.capacity() - v.size()) * sizeof(T);
    if (fresh >= HugePageAllocator<T>::threshold) advise_huge_pages(v.data() + v.size(), fresh);
}

/// v.resize(n), its fresh storage on huge pages (reserve_on_huge_pages): for arrays a reader then
/// fills element by element.
template <class Vector>
void resize_on_huge_pages(Vector& v, std::size_t n) {
    reserve_on_huge_pages(v, n);
    v.resize(n);
}

/// v.resize(n, value) for a large vector, with between() (which may throw) after every `slab` new
/// elements: initialising gigabytes takes seconds, most of it the kernel faulting in fresh pages,
/// so fresh storage is reserved once on huge pages (reserve_on_huge_pages). A vector already large
/// enough (a buffer reused) is resized at once. A throw from between() leaves v valid, at some
/// size between its old one and n.
template <class Vector, class Between>
void resize_in_slabs(Vector& v, std::size_t n, std::size_t slab, Between&& between,
                     const typename Vector::value_type& value = {}) {
    if (n <= v.size()) {
        v.resize(n, value);
        return;
    }
    reserve_on_huge_pages(v, n);
    while (v.size() < n) {
        v.resize(std::min(n, v.size() + slab), value);
        between();
    }
}

/// v = n copies of value, written 64 MB at a time with between() (a cancel point) after each.
template <class T, class Between>
void assign_in_slabs(BigVector<T>& v, std::size_t n, const T& value, Between&& between) {
    v.clear();
    resize_in_slabs(v, n, std::max<std::size_t>(1, (std::size_t(64) << 20) / sizeof(T)), between, value);
}

}  // namespace pnsimp
