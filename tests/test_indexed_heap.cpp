// The collapse queue: an indexed 4-ary heap checked against an ordered set under random
// inserts, updates (both directions), erasures and pops.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>

#include "collapse/indexed_heap.h"

namespace pnsimp {
namespace {

struct Item {
    double cost;
    std::uint32_t tie;
};
struct ItemAfter {
    bool operator()(const Item& x, const Item& y) const {
        return x.cost != y.cost ? x.cost > y.cost : x.tie > y.tie;
    }
};
using Heap = IndexedHeap<Item, ItemAfter>;

TEST(IndexedHeap, MatchesAnOrderedSetUnderRandomOperations) {
    constexpr std::uint32_t keys = 500;
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::uint32_t> key(0, keys - 1);
    std::uniform_int_distribution<int> cost(0, 40);  // few values: many ties, broken by key
    // The reference: (cost, key) pairs, and each key's current cost.
    std::set<std::pair<double, std::uint32_t>> ref;
    std::vector<double> current(keys, -1);
    std::vector<Heap::Node> start;
    for (std::uint32_t k = 0; k < keys; k += 3) {
        const double c = cost(rng);
        start.push_back({{c, k}, k});
        ref.insert({c, k});
        current[k] = c;
    }
    Heap heap(keys);
    heap.assign(std::move(start));
    std::size_t pops = 0;
    for (int step = 0; step < 20000; ++step) {
        const int op = int(rng() % 4);
        if (op <= 1) {  // insert or update
            const std::uint32_t k = key(rng);
            const double c = cost(rng);
            if (current[k] >= 0) ref.erase({current[k], k});
            ref.insert({c, k});
            current[k] = c;
            heap.set(k, {c, k});
        } else if (op == 2) {
            const std::uint32_t k = key(rng);
            if (current[k] >= 0) ref.erase({current[k], k});
            current[k] = -1;
            heap.erase(k);
        } else if (!ref.empty()) {
            const auto [k, item] = heap.pop();
            ASSERT_EQ(k, ref.begin()->second) << "step " << step;
            ASSERT_EQ(item.cost, ref.begin()->first);
            current[k] = -1;
            ref.erase(ref.begin());
            ++pops;
        }
        ASSERT_EQ(heap.size(), ref.size());
        const std::uint32_t probe = key(rng);
        ASSERT_EQ(heap.contains(probe), current[probe] >= 0);
    }
    // Drain: everything left comes out in order.
    while (!ref.empty()) {
        ASSERT_EQ(heap.pop().first, ref.begin()->second);
        ref.erase(ref.begin());
    }
    EXPECT_TRUE(heap.empty());
    EXPECT_GT(pops, 1000u);
}

}  // namespace
}  // namespace pnsimp
