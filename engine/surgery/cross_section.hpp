#pragma once
// The flat piece that closes a cut (paper, section 3.2 "Cut"): the loop where a stroke swept along the
// view cuts the model, unrolled. The swept surface is a generalized cylinder (the stroke times the view
// direction), so it is developable: a point on it at arc length s along the stroke and depth d unrolls to
// (s, d) with every length along the surface kept, and the loop's crossings unrolled are the cross
// section's true shape. Seen from the side the cut removes (the cap's outside), (s, d) is a right-handed
// frame, so the outline comes out counter-clockwise as every patch's does.
#include <cstdint>
#include <vector>

#include "engine/geom/polyline.hpp"
#include "engine/query/sweep_cut.hpp"

namespace plushie {

struct UnrolledLoop {
  Polyline2 outline;              // (s, d) cm, counter-clockwise
  std::vector<int32_t> crossing;  // outline[k] is loop.crossings[crossing[k]]
};

// A closed loop's crossings unrolled (std::invalid_argument for an open loop or fewer than 3 crossings).
UnrolledLoop unroll_loop(const SweepLoop& loop);

// The closed outline moved along itself so that its edge i (from point i to i + 1) is about lengths[i]
// long, its shape kept: the points placed at the lengths' arc-length fractions along it, then scaled
// about its centroid so that its perimeter is their sum. A cap sewn to a body's cut edges takes their
// pattern lengths so, and each seam's two sides come out of equal length.
Polyline2 with_edge_lengths(const Polyline2& closed, const std::vector<double>& lengths);

}  // namespace plushie
