#include "engine/surgery/cross_section.hpp"

#include <algorithm>
#include <stdexcept>

namespace plushie {

UnrolledLoop unroll_loop(const SweepLoop& loop) {
  if (!loop.closed || loop.crossings.size() < 3) throw std::invalid_argument("unroll_loop: not a closed loop of 3 or more crossings");
  UnrolledLoop u;
  for (size_t k = 0; k < loop.crossings.size(); ++k) {
    u.outline.emplace_back(loop.crossings[k].along, loop.crossings[k].depth);
    u.crossing.push_back(static_cast<int32_t>(k));
  }
  if (signed_area(u.outline) < 0) {
    std::reverse(u.outline.begin(), u.outline.end());
    std::reverse(u.crossing.begin(), u.crossing.end());
  }
  return u;
}

Polyline2 with_edge_lengths(const Polyline2& closed, const std::vector<double>& lengths) {
  const size_t n = closed.size();
  if (lengths.size() != n || n < 3) throw std::invalid_argument("with_edge_lengths: one length per edge");
  double total = 0.0;
  for (double l : lengths) {
    if (!(l > 0)) throw std::invalid_argument("with_edge_lengths: a length that is not positive");
    total += l;
  }
  std::vector<double> fractions(n, 0.0);
  for (size_t i = 1; i < n; ++i) fractions[i] = fractions[i - 1] + lengths[i - 1] / total;
  Polyline2 out = redistribute_closed(closed, fractions);
  Eigen::Vector2d c(0, 0);
  for (const auto& p : out) c += p;
  c /= static_cast<double>(n);
  const double scale = total / perimeter(out);
  for (auto& p : out) p = c + scale * (p - c);
  return out;
}

}  // namespace plushie
