// ADMM's face pass: the dispatch over the widths, and the baseline's two lanes (SSE2).
//
// Reads:  FaceData's tri, x, area, b (and z, u); writes per face its own slots of z, u (6 values each),
//         rhs_out and force_out (9 each: each corner's share of the x-update's right-hand side and of the
//         force imbalance).
// Why the result does not depend on the thread count nor on the width: every face writes only its own
//         slots; the sums go through par::deterministic_reduce over a fixed split; every operation acts
//         lane by lane as on a double, and this unit and the wide ones are compiled without fused
//         multiply-adds (engine/CMakeLists.txt), so a face gets the same bits alone or in 2, 4 or 8 lanes.
#include "engine/sim/admm_face_pass.hpp"

#include "engine/core/parallel.hpp"

namespace plushie {

namespace {

// The face pass does enough per face (a projection, a cross product) for two threads to pay from a few
// thousand faces; the engine's lighter kernels keep kFaceGrain.
constexpr int32_t kAdmmFaceGrain = 2048;

bool wide_lanes_built() {
#if defined(__x86_64__)
  return true;
#else
  return false;
#endif
}

}  // namespace

int face_lanes_for(int limit) {
  if (!wide_lanes_built()) return 2;
#if defined(__x86_64__)
  __builtin_cpu_init();  // tests ask while static objects are constructed, maybe before libgcc's own init
  if (limit >= 8 && __builtin_cpu_supports("avx512f")) return 8;
  if (limit >= 4 && __builtin_cpu_supports("avx2")) return 4;
#endif
  return 2;
}

FaceSums face_pass(const FaceData& fd, int32_t nf, int lanes, bool update_multipliers, bool with_force) {
  return par::deterministic_reduce(
      0, nf, kAdmmFaceGrain, FaceSums{},
      [&](const par::Range& r, FaceSums acc) {
        if (lanes == 8) face_range_w8(fd, r.begin(), r.end(), update_multipliers, with_force, acc);
        else if (lanes == 4) face_range_w4(fd, r.begin(), r.end(), update_multipliers, with_force, acc);
        else face_range<Vec2>(fd, r.begin(), r.end(), update_multipliers, with_force, acc);
        return acc;
      },
      [](FaceSums a, FaceSums s) {
        a.primal += s.primal;
        a.area += s.area;
        return a;
      });
}

}  // namespace plushie
