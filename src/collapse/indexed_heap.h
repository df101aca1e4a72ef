// A 4-ary min-heap (half the depth of a binary one: fewer cache misses per sift) with one entry per key and its position per key (internal), so that an
// entry can be updated or removed in place (decrease/increase-key) instead of being pushed
// again and left behind stale. `After(x, y)` is true when x comes out after y; it must be a
// total order over the live entries for the pop order to be fully determined.
#pragma once
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace pnsimp {

template <class Entry, class After>
class IndexedHeap {
public:
    static constexpr std::uint32_t npos = UINT32_MAX;

    struct Node {
        Entry e;
        std::uint32_t key;
    };

    explicit IndexedHeap(std::size_t keys = 0) : where_(keys, npos) {}

    bool empty() const { return nodes_.empty(); }
    std::size_t size() const { return nodes_.size(); }
    std::size_t keys() const { return where_.size(); }
    bool contains(std::uint32_t key) const { return where_[key] != npos; }

    /// All entries at once (keys distinct, none present yet), heapified in O(n).
    void assign(std::vector<Node>&& nodes) {
        nodes_ = std::move(nodes);
        for (std::size_t i = 0; i < nodes_.size(); ++i) where_[nodes_[i].key] = std::uint32_t(i);
        for (std::size_t i = (nodes_.size() + arity - 2) / arity; i-- > 0;) sift_down(i);
    }

    /// Inserts `key` with entry e, or replaces its entry.
    void set(std::uint32_t key, const Entry& e) {
        std::uint32_t i = where_[key];
        if (i == npos) {
            i = std::uint32_t(nodes_.size());
            nodes_.push_back({e, key});
            where_[key] = i;
            sift_up(i);
            return;
        }
        const bool earlier = after_(nodes_[i].e, e);
        nodes_[i].e = e;
        if (earlier) sift_up(i);
        else sift_down(i);
    }

    /// Hints that key's entry is about to be set (set() then mostly waits on memory): the first
    /// call fetches its position, the second, once that has arrived, its entry.
    void prefetch_position(std::uint32_t key) const { __builtin_prefetch(&where_[key]); }
    void prefetch_entry(std::uint32_t key) const {
        const std::uint32_t i = where_[key];
        if (i != npos) __builtin_prefetch(&nodes_[i]);
    }

    /// Removes key's entry if it has one.
    void erase(std::uint32_t key) {
        const std::uint32_t i = where_[key];
        if (i == npos) return;
        where_[key] = npos;
        const std::uint32_t last = std::uint32_t(nodes_.size() - 1);
        if (i != last) {
            nodes_[i] = nodes_[last];
            where_[nodes_[i].key] = i;
            nodes_.pop_back();
            if (i > 0 && after_(nodes_[(i - 1) / arity].e, nodes_[i].e)) sift_up(i);
            else sift_down(i);
        } else {
            nodes_.pop_back();
        }
    }

    /// Removes and returns the first entry (the heap must not be empty).
    std::pair<std::uint32_t, Entry> pop() {
        const Node top = nodes_.front();
        erase(top.key);
        return {top.key, top.e};
    }

private:
    static constexpr std::size_t arity = 4;

    void sift_up(std::uint32_t i) {
        const Node x = nodes_[i];
        while (i > 0) {
            const std::uint32_t parent = (i - 1) / arity;
            if (!after_(nodes_[parent].e, x.e)) break;
            place(i, nodes_[parent]);
            i = parent;
        }
        place(i, x);
    }
    void sift_down(std::size_t i) {
        const std::size_t n = nodes_.size();
        const Node x = nodes_[i];
        while (true) {
            const std::size_t first = arity * i + 1;
            if (first >= n) break;
            std::size_t child = first;
            const std::size_t end = std::min(first + arity, n);
            for (std::size_t k = first + 1; k < end; ++k)
                if (after_(nodes_[child].e, nodes_[k].e)) child = k;
            if (!after_(x.e, nodes_[child].e)) break;
            place(i, nodes_[child]);
            i = child;
        }
        place(i, x);
    }
    void place(std::size_t i, const Node& node) {
        nodes_[i] = node;
        where_[node.key] = std::uint32_t(i);
    }

    std::vector<Node> nodes_;
    std::vector<std::uint32_t> where_;
    [[no_unique_address]] After after_{};
};

}  // namespace pnsimp
