// ADMM's face pass four faces at a time (AVX2, without FMA): the face pass's code (admm_faces_wide.inl)
// compiled for AVX2 in this unit alone (engine/CMakeLists.txt: -mavx2 -ffp-contract=off). All it defines
// but the entry point has internal linkage, so none of its AVX2 code can stand in for a baseline
// function at link time; the dispatch (admm_face_pass.cpp) calls it only where the processor has AVX2.
// Reads and writes what admm_face_pass.cpp says, with the same bits per face.
#include "engine/sim/admm_face_pass.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

#include <utility>

namespace plushie {
namespace {
namespace w4 {  // named: the baseline's face_range in plushie stays out of its lookups

constexpr int kWidth = 4;
using Vec = double __attribute__((vector_size(8 * kWidth)));
Vec wide_sqrt(Vec v) { return _mm256_sqrt_pd(v); }
Vec wide_max0(Vec v) { return _mm256_max_pd(v, _mm256_setzero_pd()); }

#include "engine/sim/admm_faces_wide.inl"

}  // namespace w4
}  // namespace

void face_range_w4(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force, FaceSums& acc) {
  w4::face_range<w4::Vec>(fd, begin, end, update_multipliers, with_force, acc);
}

}  // namespace plushie

#else  // no AVX2 on this architecture: face_lanes_for never picks four lanes
namespace plushie {
void face_range_w4(const FaceData&, int32_t, int32_t, bool, bool, FaceSums&) { __builtin_trap(); }
}  // namespace plushie
#endif
