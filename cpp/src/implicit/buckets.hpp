#pragma once
// Items produced in parallel, each for one bucket (a plane or a layer of a grid), laid out
// bucket by bucket without a sort and without a serial pass over the items: each producer
// keeps its own list of (bucket, item) pairs; `gather` counts them per list and bucket, and
// every list copies its items to the offsets those counts give (a counting sort, parallel over
// the lists). Within a bucket, items keep the order of the lists, then their order in a list.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <utility>
#include <vector>

namespace lisse::implicit {

template <class V>
struct Buckets {
  std::vector<int64_t> start;  // bucket b holds items [start[b], start[b + 1])
  std::vector<V> items;

  struct Span {
    const V *b, *e;
    const V* begin() const { return b; }
    const V* end() const { return e; }
  };
  Span operator[](int64_t bucket) const {
    return {items.data() + start[bucket], items.data() + start[bucket + 1]};
  }
};

/// The items of `lists` (pairs (bucket, item), buckets in [0, nb)) by bucket; empties the lists.
template <class V>
Buckets<V> gather(std::vector<std::vector<std::pair<int32_t, V>>>& lists, int64_t nb) {
  const size_t L = lists.size();
  const size_t B = static_cast<size_t>(nb);
  std::vector<int64_t> at(L * B, 0);  // per list and bucket: the count, then the first slot
  tbb::parallel_for(size_t(0), L, [&](size_t l) {
    for (const auto& kv : lists[l]) ++at[l * B + static_cast<size_t>(kv.first)];
  });
  Buckets<V> out;
  out.start.assign(B + 1, 0);
  int64_t total = 0;
  for (size_t b = 0; b < B; ++b) {
    out.start[b] = total;
    for (size_t l = 0; l < L; ++l) {
      const int64_t c = at[l * B + b];
      at[l * B + b] = total;
      total += c;
    }
  }
  out.start[B] = total;
  out.items.resize(static_cast<size_t>(total));
  tbb::parallel_for(size_t(0), L, [&](size_t l) {
    int64_t* slot = &at[l * B];
    for (const auto& kv : lists[l]) out.items[slot[kv.first]++] = kv.second;
    std::vector<std::pair<int32_t, V>>().swap(lists[l]);
  });
  return out;
}

}  // namespace lisse::implicit
