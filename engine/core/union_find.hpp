#pragma once
// Union-find (disjoint sets) over 0..n-1, path halving: the pieces a pattern, a cut or a mesh falls into.
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace plushie {

struct UnionFind {
  std::vector<int32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void join(int32_t a, int32_t b) { parent[find(a)] = find(b); }
};

}  // namespace plushie
