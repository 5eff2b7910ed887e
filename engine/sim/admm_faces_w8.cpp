// ADMM's face pass eight faces at a time (AVX-512F): half the instructions of four and twice the
// registers (no spills). The face pass's code (admm_faces_wide.inl) compiled for AVX-512 in this unit
// alone (engine/CMakeLists.txt: -mavx512f -ffp-contract=off: AVX-512 has fused multiply-adds, which would
// change the bits). All it defines but the entry point has internal linkage, so none of its AVX-512 code
// can stand in for a baseline function at link time; the dispatch (admm_face_pass.cpp) calls it only
// where the processor has AVX-512F. Reads and writes what admm_face_pass.cpp says, the same bits per face.
#include "engine/sim/admm_face_pass.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

#include <utility>

namespace plushie {
namespace {
namespace w8 {  // named: the baseline's face_range in plushie stays out of its lookups

using Vec = double __attribute__((vector_size(64)));  // one zmm register
constexpr int kWidth = 8;
#if defined(__clang__)
Vec wide_sqrt(Vec v) { return _mm512_sqrt_pd(v); }
Vec wide_max0(Vec v) { return _mm512_max_pd(v, _mm512_setzero_pd()); }
#else
// GCC's builtins with a defined pass-through (its intrinsics pass an uninitialized vector).
Vec wide_sqrt(Vec v) { return __builtin_ia32_sqrtpd512_mask(v, Vec{}, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION); }
Vec wide_max0(Vec v) { return __builtin_ia32_maxpd512_mask(v, Vec{}, Vec{}, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION); }
#endif

#include "engine/sim/admm_faces_wide.inl"

}  // namespace w8
}  // namespace

void face_range_w8(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force, FaceSums& acc) {
  w8::face_range<w8::Vec>(fd, begin, end, update_multipliers, with_force, acc);
}

}  // namespace plushie

#else  // no AVX-512 on this architecture: face_lanes_for never picks eight lanes
namespace plushie {
void face_range_w8(const FaceData&, int32_t, int32_t, bool, bool, FaceSums&) { __builtin_trap(); }
}  // namespace plushie
#endif
